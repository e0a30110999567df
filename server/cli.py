"""The `bartop` command line: serve, run, tasks, bench, token (DESIGN.md "Server")."""

from __future__ import annotations

import argparse
import faulthandler
import json
import os
import signal
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pydantic import ValidationError

EXIT_OK, EXIT_TASK_FAILED, EXIT_BAD_INPUT, EXIT_ERROR = 0, 1, 2, 3
SEED_LIMIT = 2**63  # robot.SEED_LIMIT; not imported so `bartop --help` stays fast


def _seed(text: str) -> int:
    """argparse type for --seed: an integer in [0, 2**63) (DESIGN.md "Robot and world")."""
    try:
        value = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected an integer in [0, 2**63), got {text!r}"
        ) from None
    if not 0 <= value < SEED_LIMIT:
        raise argparse.ArgumentTypeError(f"expected an integer in [0, 2**63), got {value}")
    return value


def _serve(args: argparse.Namespace) -> int:
    import uvicorn

    from .app import create_app
    from .auth import Authenticator
    from .settings import Settings
    from .store import Store

    skip = ("command", "func")
    overrides = {k: v for k, v in vars(args).items() if k not in skip and v is not None}
    try:
        settings = Settings(**overrides)
    except ValidationError as exc:
        print(f"bartop serve: invalid settings:\n{exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    token = settings.token
    if token is None:  # a fresh operator token each start, so the printed URL just works
        store = Store(settings.data_dir)
        token = Authenticator(store).issue("operator")
        store.close()
    app = create_app(settings)
    # `kill -USR1 <pid>` prints every thread's stack to stderr: how a hung server is diagnosed.
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    print(f"bartop console: http://{settings.host}:{settings.port}/?token={token}", flush=True)
    # Open websockets (the console's events and 3-D relay) get 3 s to close on SIGTERM; without
    # a bound uvicorn waits for them forever.
    uvicorn.run(
        app,
        host=settings.host,
        port=settings.port,
        log_level="warning",
        timeout_graceful_shutdown=3,
    )
    return EXIT_OK


def _replay(args: argparse.Namespace) -> int:
    import uvicorn

    from .replay import RecordingError, create_replay_app
    from .settings import Settings

    skip = ("command", "func", "file")
    overrides = {k: v for k, v in vars(args).items() if k not in skip and v is not None}
    try:
        settings = Settings(**overrides)
        app = create_replay_app(args.file, settings)
    except ValidationError as exc:
        print(f"bartop replay: invalid settings:\n{exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except RecordingError as exc:
        print(f"bartop replay: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    url = f"http://{settings.host}:{settings.port}/?token={app.state.token}"
    print(f"bartop replay of {args.file}: {url}", flush=True)
    uvicorn.run(
        app,
        host=settings.host,
        port=settings.port,
        log_level="warning",
        timeout_graceful_shutdown=3,
    )
    return EXIT_OK


def _parse_param(text: str) -> tuple[str, Any]:
    if "=" not in text:
        raise ValueError(f"--param expects k=v, got {text!r}")
    key, raw = text.split("=", 1)
    try:
        return key, json.loads(raw)  # numbers, lists, booleans as JSON
    except json.JSONDecodeError:
        return key, raw  # anything else is a string


def _run(args: argparse.Namespace) -> int:
    from robot import RobotError
    from tasks import CATALOG, TaskError, run_task

    try:
        params = dict(_parse_param(p) for p in args.param)
        task = CATALOG.get(args.task)
        task.parse(params)
    except (ValueError, TaskError) as exc:
        msg = str(exc) if not isinstance(exc, ValidationError) else _validation(exc)
        print(f"bartop run: {msg}", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        outcome = run_task(
            args.task,
            params,
            seed=args.seed,
            realism=args.realism,
            scene=args.scene,
            max_sim_s=args.max_sim_s,
        )
    except (RobotError, TaskError) as exc:  # a bad scene or seed; a task the scene can't run
        print(f"bartop run: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if args.json:
        print(json.dumps(outcome.to_dict()))
    else:
        status = "succeeded" if outcome.success else f"failed ({outcome.failure_reason})"
        print(outcome.tree_text)
        print(f"{args.task} {status} in {outcome.timings['total']['sim_s']:.2f} s simulated")
    if outcome.error is not None:  # a bug, not a robot result: say so on stderr too
        e = outcome.error
        print(f"bartop run: ERROR {e['type']}: {e['message']} (in {e['path']})", file=sys.stderr)
        return EXIT_ERROR
    return EXIT_OK if outcome.success else EXIT_TASK_FAILED


def _validation(exc: ValidationError) -> str:
    return "; ".join(f"{'.'.join(map(str, e['loc']))}: {e['msg']}" for e in exc.errors())


def _tasks(args: argparse.Namespace) -> int:
    from tasks import CATALOG

    if args.json:
        print(
            json.dumps(
                [
                    {
                        "name": t.name,
                        "title": t.title,
                        "description": t.description,
                        "params_schema": t.params_schema(),
                    }
                    for t in CATALOG
                ]
            )
        )
    else:
        for t in CATALOG:
            print(f"{t.name:16s} {t.description}")
    return EXIT_OK


def _token(args: argparse.Namespace) -> int:
    from .auth import Authenticator
    from .store import Store

    store = Store(Path(args.data_dir))
    token = Authenticator(store).issue(args.role)
    store.close()
    print(f"new {args.role} token for data dir {args.data_dir}:")
    print(token)
    return EXIT_OK


def _bench(args: argparse.Namespace) -> int:
    from .campaign import CampaignAborted, CampaignError, parse_objects, run_campaign
    from .campaign_manip import parse_tasks, run_manip_campaign

    if args.campaign == "apple":
        return _bench_apple(args)
    try:
        if args.campaign == "manip":
            summary = run_manip_campaign(
                parse_tasks(args.tasks),
                args.trials,
                args.seed,
                args.workers,
                Path(args.out),
                backend=args.backend,
                realism=args.realism,
                address=args.address,
            )
        else:
            summary = run_campaign(
                parse_objects(args.objects),
                args.trials,
                args.seed,
                args.workers,
                args.approach,
                Path(args.out),
                backend=args.backend,
                realism=args.realism,
                address=args.address,
                localize=args.localize,
                record_trials=args.record,
            )
    except CampaignError as exc:
        print(f"bartop bench: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except CampaignAborted as exc:
        print(json.dumps(exc.summary["total"]))
        print(f"bartop bench: {exc}", file=sys.stderr)
        return EXIT_ERROR
    total = summary["total"]
    print(json.dumps(total))
    if total["errors"]:
        print(
            f"bartop bench: {total['errors']} trial(s) raised an error, not counted in the "
            f"success rate; see summary.json 'errors' and table.md in {args.out}",
            file=sys.stderr,
        )
        if not total["trials"]:  # every trial raised: nothing about the robot was measured
            return EXIT_ERROR
    return EXIT_OK


def _bench_apple(args: argparse.Namespace) -> int:
    """`bartop bench apple`: APPLE Table I (server/campaign_apple.py)."""
    from .campaign import CampaignAborted, CampaignError
    from .campaign_apple import parse_arrangements, parse_flow, parse_products, run_apple_campaign
    from .campaign_palletize import run_palletize_campaign

    try:
        if parse_flow(args.flow) == "palletize":
            summary = run_palletize_campaign(
                args.items,
                args.trials,
                args.seed,
                args.workers,
                Path(args.out),
                realism=args.realism,
                backend=args.backend,
                address=args.address,
            )
        else:
            summary = run_apple_campaign(
                parse_products(args.products),
                parse_arrangements(args.arrangements),
                args.trials,
                args.seed,
                args.workers,
                Path(args.out),
                realism=args.realism,
            )
    except CampaignError as exc:
        print(f"bartop bench: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except CampaignAborted as exc:
        print(json.dumps(exc.summary["total"]))
        print(f"bartop bench: {exc}", file=sys.stderr)
        return EXIT_ERROR
    total = summary["total"]
    print(json.dumps(total))
    if total["errors"]:
        print(
            f"bartop bench: {total['errors']} trial(s) raised an error, not counted in the "
            f"success rate; see summary.json 'errors' and table.md in {args.out}",
            file=sys.stderr,
        )
        if not total["trials"]:
            return EXIT_ERROR
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bartop", description="bartop operator console")
    sub = parser.add_subparsers(dest="command", required=True)

    serve = sub.add_parser("serve", help="run the simulated robot, the job queue and the API")
    serve.add_argument("--host")
    serve.add_argument("--port", type=int)
    serve.add_argument("--viser-port", dest="viser_port", type=int)
    serve.add_argument("--scene")
    serve.add_argument("--seed", type=_seed)
    serve.add_argument("--realism", choices=["realistic", "ideal"])
    serve.add_argument("--rtf", type=float)
    serve.add_argument("--pacing", choices=["realtime", "fast"])
    serve.add_argument("--data-dir", dest="data_dir")
    serve.add_argument(
        "--watchdog-s",
        dest="watchdog_s",
        type=float,
        help="wall budget of one tree tick before a protective stop (default 0.2 realtime, "
        "5 fast; 0: off)",
    )
    serve.add_argument(
        "--recordings-cap-mb",
        dest="recordings_cap_mb",
        type=int,
        help="the job recordings' share of the data dir [MB], oldest deleted first (default 2000)",
    )
    serve.add_argument(
        "--no-record",
        dest="record",
        action="store_const",
        const=False,
        help="do not record jobs to <data-dir>/jobs/<id>.mcap",
    )
    serve.set_defaults(func=_serve)

    replay = sub.add_parser("replay", help="serve one recording (MCAP) in the console, read-only")
    replay.add_argument("file", help="a job's recording, e.g. data/jobs/12.mcap")
    replay.add_argument("--host")
    replay.add_argument("--port", type=int)
    replay.add_argument("--viser-port", dest="viser_port", type=int)
    replay.add_argument(
        "--no-3d", dest="console", action="store_const", const=False, help="no 3-D view"
    )
    replay.set_defaults(func=_replay)

    run = sub.add_parser("run", help="run one task headless in fast mode")
    run.add_argument("task")
    run.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="K=V",
        help="a task parameter; V is parsed as JSON when it can be",
    )
    run.add_argument("--seed", type=_seed, default=0)
    run.add_argument("--scene", default="bench")
    run.add_argument("--realism", choices=["realistic", "ideal"], default="realistic")
    run.add_argument("--max-sim-s", dest="max_sim_s", type=float, default=120.0)
    run.add_argument("--json", action="store_true", help="print one JSON object")
    run.set_defaults(func=_run)

    tasks = sub.add_parser("tasks", help="list the task catalog")
    tasks.add_argument("--json", action="store_true")
    tasks.set_defaults(func=_tasks)

    bench = sub.add_parser("bench", help="run a campaign (DESIGN.md Campaigns and scale)")
    bench.add_argument("campaign", choices=["grasp", "manip", "apple"])
    bench.add_argument("--objects", default="all", help="grasp: all, or a comma list of objects")
    bench.add_argument(
        "--tasks",
        default="all",
        help="manip: all (the catalogued Table I manipulation tasks), or a comma list of them",
    )
    bench.add_argument("--trials", type=int, default=25)
    bench.add_argument("--seed", type=_seed, default=0)
    bench.add_argument("--workers", type=int, default=2)
    bench.add_argument("--approach", choices=["planned", "reactive"], default="planned")
    bench.add_argument("--backend", choices=["process", "ray"], default="process")
    bench.add_argument("--address", default=None, help="Ray cluster address (backend ray)")
    bench.add_argument("--realism", choices=["realistic", "ideal"], default="realistic")
    bench.add_argument("--localize", choices=["perception", "ground_truth"], default="perception")
    bench.add_argument("--out", default="bench_out")
    bench.add_argument(
        "--record",
        action="store_true",
        help="record each trial to <out>/recordings/<object>_<trial>.mcap",
    )
    # bench apple (APPLE Table I): products x arrangements; --objects/--approach do not apply.
    bench.add_argument("--products", default="all", help="apple: all, or beer,coke,bull")
    bench.add_argument("--arrangements", default="all", help="apple: all, or rect,random")
    # bench apple --flow palletize: the Fig. 7 commissioning run with --items items.
    bench.add_argument("--flow", default="grasp", help="apple: grasp (Table I) or palletize")
    bench.add_argument("--items", type=int, default=2, help="apple --flow palletize: 1..12")
    bench.set_defaults(func=_bench)

    token = sub.add_parser("token", help="print a new API token for a data dir")
    token.add_argument("--role", choices=["operator", "viewer"], required=True)
    token.add_argument(
        "--data-dir", dest="data_dir", default=os.environ.get("BARTOP_DATA_DIR", "data")
    )
    token.set_defaults(func=_token)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse exits 2 on bad input already; keep its code
        return int(exc.code or 0)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
