"""Property-based fuzzing of the OpenAPI schema, in-process against the ASGI app: no 500s, no
undocumented status codes or bodies, no invalid input accepted."""

from __future__ import annotations

import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
import schemathesis
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, settings

from server import create_app

from .conftest import OPERATOR_TOKEN, make_settings

_DATA = Path(tempfile.mkdtemp(prefix="bartop-schemathesis-"))
APP = create_app(make_settings(_DATA, allowed_hosts=["testserver", "localhost", "127.0.0.1"]))
schema = schemathesis.openapi.from_asgi("/openapi.json", APP)


@pytest.fixture(scope="module", autouse=True)
def _running_app() -> Iterator[None]:
    with TestClient(APP):  # runs the lifespan: the runtime the routes need
        yield


@schema.parametrize()
@settings(
    max_examples=15,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
def test_api_conforms_to_its_schema(case: schemathesis.Case) -> None:
    # Left out, as they test something else than this test's three promises (no server
    # errors, no undocumented status or body, no invalid input accepted):
    # - the Allow-header checks: Starlette's 405 lists only the first matching route's methods
    #   (GET and POST /api/jobs are two routes);
    # - positive_data_acceptance: strict models refuse 454.0 for an integer that JSON Schema
    #   calls valid, and a reused Idempotency-Key with another body is a documented 422.
    case.call_and_validate(
        headers={"Authorization": f"Bearer {OPERATOR_TOKEN}"},
        excluded_checks=[
            schemathesis.checks.unsupported_method,
            schemathesis.checks.allow_header_conformance,
            schemathesis.checks.positive_data_acceptance,
        ],
    )
