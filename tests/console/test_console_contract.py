"""The static client can't drift from the server: every request and event type it uses exists
in the OpenAPI schema and the Event model."""

from __future__ import annotations

import re
import tempfile
import typing
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from starlette.testclient import WebSocketDenialResponse

from server import Settings, create_app
from server.models import Event

STATIC = Path(__file__).resolve().parents[2] / "static"
API_JS, EVENTS_JS, MAIN_JS = STATIC / "api.js", STATIC / "events.js", STATIC / "main.js"


def _client_paths() -> set[str]:
    """The API block of api.js: literal paths and `(id) => \\`...\\`` templates as OpenAPI paths."""
    block = API_JS.read_text().split("export const API = {", 1)[1].split("};", 1)[0]
    paths = set(re.findall(r'"(/api/[^"]*)"', block))
    for args, template in re.findall(r"\(([^)]*)\) => `([^`]*)`", block):
        names = [a.strip() for a in args.split(",")]
        spec_names = {"id": "job_id", "node": "node_id", "name": "name", "action": "action"}
        for n in names:
            template = template.replace("${" + n + "}", "{" + spec_names[n] + "}")
        paths.add(template)
    return paths


def _schema_paths() -> set[str]:
    app = create_app(Settings(data_dir=Path(tempfile.mkdtemp()), console=False))
    return set(app.openapi()["paths"])


def test_every_request_the_client_makes_is_in_the_openapi_schema() -> None:
    schema = _schema_paths()
    client = _client_paths()
    assert len(client) >= 16
    job_actions = {"pause", "resume", "cancel", "retry"}
    missing = []
    for p in client:
        if p == "/api/events":
            continue  # the websocket is not an OpenAPI path; checked below
        if "{action}" in p:
            expected = {
                p.replace("{action}", a)
                for a in (job_actions if "/nodes/" not in p else {"retry", "skip"})
            }
            missing += sorted(expected - schema)
        elif p not in schema:
            missing.append(p)
    assert not missing, f"api.js calls routes the server doesn't document: {missing}"


def test_every_event_type_the_client_handles_is_one_the_server_sends() -> None:
    listed = re.search(r"export const EVENT_TYPES = \[([^\]]*)\]", EVENTS_JS.read_text())
    assert listed is not None
    client_types = set(re.findall(r'"([a-z_]+)"', listed.group(1)))
    cases = set(re.findall(r'case "([a-z_]+)":', MAIN_JS.read_text()))
    server_types = set(typing.get_args(Event.model_fields["type"].annotation))
    assert cases <= client_types, "a case is missing from EVENT_TYPES"
    assert client_types == server_types, client_types ^ server_types


def test_the_websockets_the_client_opens_exist() -> None:
    """A missing websocket route would close without the 401 denial ours send."""
    app = create_app(
        Settings(data_dir=Path(tempfile.mkdtemp()), console=False, allowed_hosts=["testserver"])
    )
    with TestClient(app) as client:
        for path in ("/api/events", "/viser/"):
            with pytest.raises(WebSocketDenialResponse) as denied, client.websocket_connect(path):
                pass
            assert denied.value.status_code == 401, path
