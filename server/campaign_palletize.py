"""`bartop bench apple --flow palletize`: APPLE's commissioning run (Fig. 7), end to end.

Each trial is `pick_and_palletize` with `--items` items in a fresh `warehouse` hall world
(the pallets' poses drawn from the trial's seed). Trials are stored in SQLite (`trials.db` in
the output folder) as they finish, so a re-run resumes; the pluggable runner of
server/campaign.py runs them. Outputs: results.csv (one row per trial: the flow's phase times
t_drive, t_dock, t_sense, t_pick per item (mean), t_deliver, the run time, items placed),
summary.json (trials, completed, errors apart, the failure reasons, mean times) and table.md
(APPLE's 2-3 min per run beside ours). No chart: APPLE gives no completion rate to set ours
beside. Times are simulated seconds (fast mode stops the clock while planning and perception
compute; `t_run_s` adds that compute back, as `bench apple` does for t^p).
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from robot import derive_seed

from .campaign import (
    ERROR,
    CampaignAborted,
    CampaignError,
    Recorder,
    TrialSchema,
    TrialStore,
    error_lines,
    run_trials,
    summarize,
    task_trial,
    write_results_csv,
)

FLOW = "palletize"
SCENE = "warehouse"
TASK = "pick_and_palletize"
MAX_ITEMS = 12  # tasks.skills.MAX_ITEMS (server checks it before importing the task library)
TRIAL_MAX_SIM_S = 600.0
# APPLE IV: "Run-times for the procedure illustrated in Fig. 7 were approximately 2-3
# minutes, depending on driving distance, of which roughly 1 minute was spent on object
# detection and manipulation" (hundreds of runs at Hannover Messe; no rate given).
APPLE_RUN_S = (120.0, 180.0)
APPLE_MANIPULATION_S = 60.0

COLUMNS = (
    "flow",
    "trial",
    "seed",
    "items",
    "success",
    "failure_reason",
    "t_drive_s",
    "t_dock_s",
    "t_sense_s",
    "t_pick_s",
    "t_deliver_s",
    "t_run_s",
    "wall_s",
    "items_placed",
    "pallet_in_target",
    "failure_detail",
    "error_type",
    "error_message",
    "error_path",
)
TIME_COLUMNS = ("t_drive_s", "t_dock_s", "t_sense_s", "t_pick_s", "t_deliver_s", "t_run_s")
TEXT = ("flow", "failure_reason", "failure_detail", "error_type", "error_message", "error_path")
SCHEMA = TrialSchema(
    "palletize_trials",
    COLUMNS,
    ("flow", "trial", "items"),
    TEXT,
    ints=("trial", "seed", "items", "success", "items_placed", "pallet_in_target"),
)


@dataclass(frozen=True)
class PalletizeTrial:
    trial: int
    seed: int
    items: int
    realism: str


def trial_seed(base_seed: int, items: int, trial: int) -> int:
    """Per-trial seeds in [0, 2**63), stable across runs."""
    return derive_seed(base_seed, "palletize_trial", items, trial, bits=63)


def _num(x: Any) -> float | None:
    return float(x) if isinstance(x, int | float) else None


def run_trial(spec: PalletizeTrial) -> dict[str, Any]:
    """One trial in a fresh world (runs in a worker process): its results.csv row."""
    cols, result, _ = task_trial(
        SCENE,
        spec.seed,
        spec.realism,
        TASK,
        {"items": spec.items},
        max_sim_s=TRIAL_MAX_SIM_S,
    )
    picks = [float(t) for t in result.get("t_pick_s", []) if isinstance(t, int | float)]
    compute = cols["t_total_s"]  # simulated plus the planning and perception compute
    row = {
        "flow": FLOW,
        "trial": spec.trial,
        "seed": spec.seed,
        "items": spec.items,
        **cols,
        "t_drive_s": _num(result.get("t_drive_s")),
        "t_dock_s": _num(result.get("t_dock_s")),
        "t_sense_s": _num(result.get("t_sense_s")),
        "t_pick_s": float(np.mean(picks)) if picks else None,
        "t_deliver_s": _num(result.get("t_deliver_s")),
        "t_run_s": compute,
        "items_placed": int(result.get("items_placed", 0) or 0),
        "pallet_in_target": int(bool(result.get("pallet_in_target", False))),
    }
    return {c: row[c] for c in COLUMNS}


def check_items(items: int) -> int:
    if not 1 <= items <= MAX_ITEMS:
        raise CampaignError(f"--items must be 1..{MAX_ITEMS}, got {items}")
    return items


def run_palletize_campaign(
    items: int,
    trials: int,
    seed: int,
    workers: int,
    out_dir: Path,
    *,
    realism: str = "realistic",
    backend: str = "process",
    address: str | None = None,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run (or resume) the campaign and write its outputs; returns the summary. Bad input
    raises CampaignError before anything is written."""
    if trials < 1 or workers < 1:
        raise CampaignError("--trials and --workers must be >= 1")
    check_items(items)
    if realism not in ("realistic", "ideal"):
        raise CampaignError(f"unknown realism {realism!r}; known: realistic, ideal")
    if backend not in ("process", "ray"):
        raise CampaignError(f"unknown backend {backend!r}; known: process, ray")
    out_dir.mkdir(parents=True, exist_ok=True)
    store = TrialStore(out_dir / "trials.db", SCHEMA)
    done = store.done({"realism": realism, "items": items})
    todo = [
        PalletizeTrial(i, trial_seed(seed, items, i), items, realism)
        for i in range(trials)
        if (FLOW, i, trial_seed(seed, items, i)) not in done
    ]
    say = progress or (lambda s: print(s, file=sys.stderr, flush=True))
    record = Recorder(store, realism, trials, trials - len(todo), say)
    if record.finished:
        say(f"resuming: {record.finished}/{trials} trials already stored")
    try:
        run_trials(todo, run_trial, workers, record, backend=backend, address=address)
        rows = store.select(
            [FLOW],
            trials,
            {"realism": realism, "items": items},
            lambda _f, i: trial_seed(seed, items, i),
        )
    finally:
        store.close()
    summary = write_outputs(rows, items, realism, out_dir, record.aborted)
    if record.aborted:
        raise CampaignAborted(record.aborted, summary)
    return summary


def write_outputs(
    rows: list[dict[str, Any]],
    items: int,
    realism: str,
    out_dir: Path,
    aborted: str | None = None,
) -> dict[str, Any]:
    write_results_csv(out_dir / "results.csv", rows, COLUMNS)
    per, total, errors = summarize(rows, [FLOW], "flow", TIME_COLUMNS)
    judged = [r for r in rows if r["failure_reason"] != ERROR]
    done = [r for r in judged if r["success"]]
    total["completed"] = len(done)
    # Phase means over the completed runs (a failed run stops early: its phases are partial).
    for c in TIME_COLUMNS:
        xs = [r[c] for r in done if r[c] is not None]
        total[f"completed_mean_{c}"] = float(np.mean(xs)) if xs else None
    summary: dict[str, Any] = {
        "flow": FLOW,
        "items": items,
        "realism": realism,
        "apple_run_s": list(APPLE_RUN_S),
        "flows": per,
        "total": total,
        "errors": errors,
    }
    if aborted is not None:
        summary["aborted"] = aborted
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    (out_dir / "table.md").write_text(_table_md(summary))
    return summary


def _s(x: float | None) -> str:
    return "–" if x is None else f"{x:.1f}"


def _table_md(summary: dict[str, Any]) -> str:
    t = summary["total"]
    rate = "–" if t["rate"] is None else f"{100 * t['rate']:.0f}"
    m = {c: t[f"completed_mean_{c}"] for c in TIME_COLUMNS}
    manip = None
    if m["t_sense_s"] is not None and m["t_pick_s"] is not None:
        manip = m["t_sense_s"] + summary["items"] * m["t_pick_s"]
    lines = [
        f"# APPLE commissioning run (Fig. 7), {summary['items']} item(s), "
        f"{summary['realism']} preset",
        "",
        "APPLE: hundreds of runs at Hannover Messe, about 2-3 min each, ~1 min of it object "
        "detection and manipulation (real robot, 3 x 5 m area). bartop: trials, completed, "
        "rate [%], errors (not counted), mean run time and phase times over the completed "
        "runs [s] (t_pick per item; manipulation = t_sense + items x t_pick).",
        "",
        "| Flow | APPLE run | APPLE manipulation | bartop # | completed | rate | errors "
        "| run | drive | dock | sense | pick/item | manipulation | deliver |",
        "|" + "---|" * 14,
        f"| Pick & palletize | {APPLE_RUN_S[0]:.0f}-{APPLE_RUN_S[1]:.0f} "
        f"| ~{APPLE_MANIPULATION_S:.0f} | {t['trials']} | {t['completed']} | {rate} "
        f"| {t['errors']} | {_s(m['t_run_s'])} | {_s(m['t_drive_s'])} | {_s(m['t_dock_s'])} "
        f"| {_s(m['t_sense_s'])} | {_s(m['t_pick_s'])} | {_s(manip)} "
        f"| {_s(m['t_deliver_s'])} |",
        "",
    ]
    if "aborted" in summary:
        lines += [f"**Campaign {summary['aborted']}**", ""]
    fails = summary["flows"][FLOW]["failures"]
    if fails:
        lines += ["Failures: " + ", ".join(f"{k} {v}" for k, v in sorted(fails.items())), ""]
    lines += error_lines(summary, "flow")
    return "\n".join(lines)
