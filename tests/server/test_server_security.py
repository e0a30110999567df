"""Operator security: tokens and roles, websocket auth and Origin, Host check, body cap."""

from __future__ import annotations

import pytest
from starlette.testclient import WebSocketDenialResponse

from .conftest import Api

SAMPLE_PATH = {"job_id": "1", "node_id": "0", "name": "tof"}


def _mutating_paths(api: Api) -> list[str]:
    """Every POST route the OpenAPI schema documents, with sample path parameters."""
    spec = api.client.get("/openapi.json").json()
    paths: list[str] = []
    for template, ops in spec["paths"].items():
        if "post" not in ops:
            continue
        expanded = [template]
        for param in ops["post"].get("parameters", []):
            if param["in"] != "path":
                continue
            key = "{" + param["name"] + "}"
            expanded = [p.replace(key, SAMPLE_PATH[param["name"]]) for p in expanded]
        paths.extend(expanded)
    assert len(paths) >= 12, paths
    return paths


def test_no_token_is_401_and_viewer_is_403_on_every_mutating_route(api: Api) -> None:
    for path in _mutating_paths(api):
        r = api.client.post(path, json={})
        assert r.status_code == 401, path
        assert r.headers.get("www-authenticate") == "Bearer"
        r = api.client.post(path, json={}, headers={"Authorization": "Bearer wrong"})
        assert r.status_code == 401, path
        r = api.client.post(path, json={}, headers=api.viewer)
        assert r.status_code == 403, path
    # Reads need a token too (camera images are sensitive); health does not.
    assert api.client.get("/api/robot").status_code == 401
    assert api.client.get("/api/robot", headers=api.viewer).status_code == 200
    assert api.client.get("/api/health").status_code == 200


def test_websocket_needs_a_token_and_our_origin(api: Api) -> None:
    with (
        pytest.raises(WebSocketDenialResponse) as denied,
        api.client.websocket_connect("/api/events"),
    ):
        pass
    assert denied.value.status_code == 401
    with (
        pytest.raises(WebSocketDenialResponse) as denied,
        api.client.websocket_connect(
            "/api/events", headers={**api.op, "Origin": "http://evil.example"}
        ),
    ):
        pass
    assert denied.value.status_code == 403
    with api.client.websocket_connect(
        "/api/events", headers={**api.viewer, "Origin": "http://127.0.0.1:8000"}
    ) as ws:
        assert ws.receive_json()["type"] in {"estop", "state", "tree"}


def test_cookie_login_sets_httponly_samesite_cookie(api: Api) -> None:
    api.client.cookies.clear()
    r = api.client.get("/?token=nope", follow_redirects=False)
    assert r.status_code == 303 and "set-cookie" not in r.headers
    token = api.op["Authorization"].split()[1]
    r = api.client.get(f"/?token={token}", follow_redirects=False)
    cookie = r.headers["set-cookie"].lower()
    assert r.status_code == 303 and r.headers["location"] == "/"
    assert "httponly" in cookie and "samesite=strict" in cookie and "secure" not in cookie
    assert api.client.get("/api/robot").status_code == 200  # the cookie now authenticates
    with api.client.websocket_connect("/api/events") as ws:
        assert ws.receive_json()["type"]
    api.client.cookies.clear()


def test_foreign_host_and_cross_site_posts_are_refused(api: Api) -> None:
    r = api.client.get("/api/health", headers={"Host": "evil.example"})
    assert r.status_code == 400
    r = api.client.post("/api/robot/estop", headers={**api.op, "Origin": "http://evil.example"})
    assert r.status_code == 403
    assert api.client.get("/api/health").json()["estop"] is False


def test_body_over_one_mebibyte_is_413_and_changes_nothing(api: Api) -> None:
    big = b'{"task": "home", "params": {"pad": "' + b"x" * (2 << 20) + b'"}}'
    r = api.client.post(
        "/api/jobs", content=big, headers={**api.op, "content-type": "application/json"}
    )
    assert r.status_code == 413

    def chunks():
        for _ in range(40):
            yield b"x" * 65536

    r = api.client.post(
        "/api/jobs", content=chunks(), headers={**api.op, "content-type": "application/json"}
    )
    assert r.status_code == 413
    assert api.client.get("/api/jobs", headers=api.op).json() == []


def test_audit_log_records_operator_actions(api: Api) -> None:
    api.submit("home")
    api.post("/api/robot/estop")
    api.post("/api/robot/release")
    log = api.client.get("/api/audit", headers=api.op).json()
    assert [e["action"] for e in log[:3]] == ["release", "estop", "submit"]
    assert all(e["role"] == "operator" for e in log)
    assert api.client.get("/api/audit", headers=api.viewer).status_code == 403
