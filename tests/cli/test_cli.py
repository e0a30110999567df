"""The `bartop` command line: run --json output and exit codes, tasks, token."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from server.cli import main
from server.store import Store


def _bartop(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "server.cli", *args], capture_output=True, text=True, timeout=120
    )


def test_run_json_prints_the_documented_object(capsys) -> None:
    code = main(
        [
            "run",
            "move_to_pose",
            "--param",
            "position=[0.5, 0.1, 0.95]",
            "--realism",
            "ideal",
            "--seed",
            "3",
            "--json",
        ]
    )
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    keys = {"task", "params", "seed", "success", "failure_reason", "result", "timings", "error"}
    assert set(out) == keys
    assert out["success"] is True and out["seed"] == 3 and out["failure_reason"] is None
    assert out["error"] is None
    assert set(out["timings"]) == {"perception", "planning", "motion", "grasp", "total"}
    assert all(set(v) == {"sim_s", "wall_s"} for v in out["timings"].values())
    assert out["result"]["pos_err_mm"] < 5.0


def test_run_exit_codes(capsys) -> None:
    # 1: the task ran and failed (an unreachable pose).
    assert main(["run", "move_to_pose", "--param", "position=[1.9, 0, 0.9]", "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["success"] is False and out["failure_reason"] == "unreachable"
    # 2: bad input, with a message naming what was expected.
    assert main(["run", "fly"]) == 2
    assert "known: home, move_joints" in capsys.readouterr().err
    assert main(["run", "move_joints", "--param", "q=[0, 0]"]) == 2
    assert "q" in capsys.readouterr().err
    assert main(["run", "home", "--param", "oops"]) == 2
    assert main(["run", "home", "--seed", "-1"]) == 2


def test_tasks_lists_the_catalog() -> None:
    r = _bartop("tasks", "--json")
    names = [t["name"] for t in json.loads(r.stdout)]
    assert r.returncode == 0 and names[:4] == ["home", "move_joints", "move_to_pose", "look_at"]


def test_token_prints_a_token_the_data_dir_accepts(tmp_path: Path) -> None:
    r = _bartop("token", "--role", "viewer", "--data-dir", str(tmp_path))
    assert r.returncode == 0
    token = r.stdout.strip().splitlines()[-1]
    store = Store(tmp_path)
    assert store.token_role(token) == "viewer"
    assert store.token_role(token + "x") is None
    store.close()
    assert _bartop("token", "--role", "admin", "--data-dir", str(tmp_path)).returncode == 2
