"""Task `staple` and `bartop bench manip`: an ideal trial succeeds end to end, a realistic one
runs to a judged outcome, a one-trial campaign writes its four outputs, bad input is refused."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from pydantic import ValidationError

from robot import BENCH, MANIP, World
from server import Settings, create_app
from server.campaign_manip import (
    MANIP_COLUMNS,
    MANIP_TASKS,
    catalogued_tasks,
    parse_tasks,
    run_manip_campaign,
)
from server.cli import main
from tasks import CATALOG, TaskError, execute_in_world

# The documented failure reasons (tasks/staple.py) a realistic trial may end with.
STAPLE_REASONS = {
    "not_found",
    "unreachable",
    "planning_failed",
    "collision",
    "no_contact",
    "no_stop",
    "misplaced",
    "not_pressed",
    "pushed_off",
    "not_released",
    "timeout",
}
ANNOUNCED = ["Search for the stapler", "Caution, moving arm", "Stapling", "Releasing the stapler"]


def _announcements(tree_text: str) -> list[str]:
    return [m for m in ANNOUNCED if m in tree_text]


def test_ideal_staple_succeeds_end_to_end() -> None:
    world = World("manip", seed=3, realism="ideal", use_gl=False)
    out = execute_in_world(world, "staple", {}, max_sim_s=60.0)
    assert out.success, (out.failure_reason, out.result.get("failure_detail"))
    r = out.result
    assert r["staples_driven"] == 1 == world.fixture_state("stapler")["staples_driven"]
    assert r["max_closing_force_N"] >= 40.0 and r["offset_from_sheets_mm"] < 20.0
    assert r["pad_error_mm"] < 10.0 and r["palm_to_pad_mm"] < 20.0
    assert 10.0 < r["stroke_mm"] < 25.0  # the arm's 16 mm stroke, felt through the palm
    assert world.fixture_state("stapler")["armed"]  # sprung back open
    for phase in ("perception", "planning", "motion", "grasp"):
        assert out.timings[phase]["sim_s"] + out.timings[phase]["wall_s"] > 0.0, phase
    assert _announcements(out.tree_text) == ANNOUNCED


def test_realistic_staple_runs_to_a_judged_outcome() -> None:
    world = World("manip", seed=11, realism="realistic", use_gl=False)
    out = execute_in_world(world, "staple", {}, max_sim_s=60.0)
    assert out.error is None, out.error
    if not out.success:
        assert out.failure_reason in STAPLE_REASONS, out.failure_reason
        assert out.result["failure_detail"]
    assert "staples_driven" in out.result or out.failure_reason in STAPLE_REASONS
    if "pad_error_mm" in out.result:  # localised through depth noise and calibration error
        assert out.result["pad_error_mm"] < 20.0


def test_a_press_too_light_for_a_staple_is_judged_not_pressed() -> None:
    """30 N on the pad closes the stapler with ~20 N: the arm bottoms out, no staple."""
    world = World("manip", seed=3, realism="ideal", use_gl=False)
    out = execute_in_world(
        world, "staple", {"press_force_N": 30.0, "localize": "ground_truth"}, max_sim_s=60.0
    )
    assert not out.success and out.failure_reason == "not_pressed", out.result
    assert "no staple" in out.result["failure_detail"]
    st = world.fixture_state("stapler")
    assert st["staples_driven"] == 0 and 10.0 < st["max_closing_force_N"] < 40.0
    assert out.result["stroke_mm"] > 10.0  # it did press the arm down


def test_a_one_trial_bench_manip_writes_its_four_outputs(tmp_path: Path, capsys) -> None:
    """One trial of every catalogued manipulation task (`--tasks all`), then a resume."""
    args = ["bench", "manip", "--tasks", "all", "--trials", "1", "--seed", "4", "--workers", "2",
            "--realism", "ideal", "--out", str(tmp_path)]  # fmt: skip
    assert main(args) == 0
    total = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    tasks = catalogued_tasks()  # every catalogued Table I task, in the paper's order
    assert total["trials"] == len(tasks) and total["errors"] == 0
    for name in ("results.csv", "summary.json", "table.md", "chart.png"):
        assert (tmp_path / name).stat().st_size > 0, name
    with open(tmp_path / "results.csv") as f:
        rows = list(csv.DictReader(f))
    assert all(list(row) == list(MANIP_COLUMNS) for row in rows)
    assert sorted(r["task"] for r in rows) == sorted(tasks)
    assert {"staple", "flashlight_on", "hang_up_phone", "open_door"} <= set(tasks)
    # Every trial is judged (no raised error); the robust tasks succeed on this ideal seed. The
    # part-2 tasks (unlock_door, drill_hole) have their own ideal end-to-end tests; here one
    # seed's trial of each must reach one of its documented outcomes.
    robust = {"staple", "flashlight_on", "hang_up_phone", "open_door"}
    for row in rows:
        assert row["failure_reason"] != "error", (row["task"], row["failure_detail"])
        if row["task"] in robust:
            assert row["success"] == "1", (row["task"], row["failure_detail"])
    summary = json.loads((tmp_path / "summary.json").read_text())
    rates = {t: s["rate"] for t, s in summary["tasks"].items()}
    assert set(rates) == set(tasks) and all(rates[t] == 1.0 for t in robust)
    table = (tmp_path / "table.md").read_text()
    assert "| Success Rate (paper) | 95% | 91% | 88% | 95% | 90% | 89% |" in table
    assert "| Success Rate (bartop) | " in table
    # Resuming the same campaign runs nothing again.
    assert main(args) == 0
    assert f"resuming: {len(tasks)}/{len(tasks)}" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--tasks", "teapot"], "unknown task 'teapot'; ARM-S Table I manipulation tasks: staple"),
        (["--tasks", "staple", "--trials", "0"], "--trials and --workers must be >= 1"),
        (["--tasks", ","], "no task named"),
    ],
)
def test_bench_manip_bad_input_exits_2_and_writes_nothing(
    tmp_path: Path, capsys, args: list[str], message: str
) -> None:
    out = tmp_path / "out"
    assert main(["bench", "manip", *args, "--out", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_campaign_functions_refuse_bad_input_before_writing(tmp_path: Path) -> None:
    from server.campaign import CampaignError

    # every catalogued Table I manipulation task, in the paper's order
    assert parse_tasks("all") == catalogued_tasks()
    mine = ["staple", "flashlight_on", "open_door", "hang_up_phone"]
    assert [t for t in parse_tasks("all") if t in mine] == mine
    assert set(catalogued_tasks()) == set(MANIP_TASKS)  # all six ARM-S Table I rows
    with pytest.raises(CampaignError, match="unknown realism"):
        run_manip_campaign(["staple"], 1, 0, 1, tmp_path / "o", realism="noisy")
    assert not (tmp_path / "o").exists()


def test_staple_needs_the_manip_scene(tmp_path: Path, capsys) -> None:
    with pytest.raises(TaskError, match="needs the fixture stapler, which scene 'bench' lacks: "
                       "run it on scene 'manip'"):  # fmt: skip
        CATALOG.check_scene("staple", BENCH)
    CATALOG.check_scene("staple", MANIP)  # no error
    with pytest.raises(ValidationError):
        CATALOG.get("staple").parse({"press_force_N": 200.0})
    with pytest.raises(ValidationError):
        CATALOG.get("staple").parse({"press_force_N": True})
    assert main(["run", "staple", "--scene", "bench"]) == 2
    assert "run it on scene 'manip'" in capsys.readouterr().err
    settings = Settings(
        realism="ideal",
        pacing="fast",
        console=False,
        data_dir=tmp_path / "data",
        token="t0ken",
        allowed_hosts=["testserver"],
    )
    with TestClient(create_app(settings)) as client:
        op = {"Authorization": "Bearer t0ken"}
        r = client.post("/api/jobs", json={"task": "staple", "params": {}}, headers=op)
        assert r.status_code == 422 and "run it on scene 'manip'" in r.json()["detail"]
        assert client.get("/api/jobs", headers=op).json() == []  # nothing queued
