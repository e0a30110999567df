"""The `bartop` command line: `bartop serve` starts the runtime and the API."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from pydantic import ValidationError


def _serve(args: argparse.Namespace) -> int:
    import uvicorn

    from .app import create_app
    from .settings import Settings

    overrides = {
        k: v for k, v in vars(args).items() if k not in ("command", "func") and v is not None
    }
    try:
        settings = Settings(**overrides)
    except ValidationError as exc:
        print(f"bartop serve: invalid settings:\n{exc}", file=sys.stderr)
        return 2
    app = create_app(settings)
    print(f"bartop console: http://{settings.host}:{settings.port}/", flush=True)
    uvicorn.run(app, host=settings.host, port=settings.port, log_level="warning")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bartop", description="bartop operator console")
    sub = parser.add_subparsers(dest="command", required=True)
    serve = sub.add_parser("serve", help="run the simulated robot and the API server")
    serve.add_argument("--host")
    serve.add_argument("--port", type=int)
    serve.add_argument("--viser-port", dest="viser_port", type=int)
    serve.add_argument("--scene")
    serve.add_argument("--seed", type=int)
    serve.add_argument("--realism", choices=["realistic", "ideal"])
    serve.add_argument("--rtf", type=float)
    serve.add_argument("--pacing", choices=["realtime", "fast"])
    serve.add_argument("--data-dir", dest="data_dir")
    serve.set_defaults(func=_serve)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
