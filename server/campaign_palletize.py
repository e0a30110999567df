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

With walkers (`PalletizeTrial.walkers` > 0) the hall has that many people on routes drawn from
the trial's seed (`robot.scenes.warehouse_with_walkers`); `run_safety_trial` runs such a trial
with a `SafetyMeter` watching it (bench/safety.py: contacts with people, the smallest
separation, protective stops, the vest camera's track recall and precision).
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
from robot.fixtures import Walkers
from robot.perception.people import SEPARATION_CAP_M, WalkerProximity, visible_walkers
from robot.scenes import walker_names, warehouse_with_walkers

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
    walkers: int = 0  # people in the hall (0: none, the plain campaign)


def trial_seed(base_seed: int, items: int, trial: int) -> int:
    """Per-trial seeds in [0, 2**63), stable across runs."""
    return derive_seed(base_seed, "palletize_trial", items, trial, bits=63)


def _num(x: Any) -> float | None:
    return float(x) if isinstance(x, int | float) else None


def run_trial(spec: PalletizeTrial) -> dict[str, Any]:
    """One trial in a fresh world (runs in a worker process): its results.csv row."""
    return _trial(spec, None)


def _trial(spec: PalletizeTrial, on_tick: Callable[[Any, Any], None] | None) -> dict[str, Any]:
    scene: Any = SCENE if spec.walkers == 0 else warehouse_with_walkers(spec.walkers)
    cols, result, _ = task_trial(
        scene,
        spec.seed,
        spec.realism,
        TASK,
        {"items": spec.items},
        max_sim_s=TRIAL_MAX_SIM_S,
        on_tick=on_tick,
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


MATCH_M = 0.5  # a camera track this close to a walker is that walker


class SafetyMeter:
    """Watches one trial with walkers, tick by tick, on ground truth: MuJoCo contacts
    between robot and walker geoms (each start of a touch counts once), the smallest
    robot-walker distance (`WalkerProximity`, capped at SEPARATION_CAP_M), and at each vest
    camera frame the tracks against the walkers the camera could see (`visible_walkers`:
    inside 1-20 m and 100 deg, vest in sight): recall = visible walkers with a track within
    MATCH_M, precision = tracks within MATCH_M of a walker."""

    def __init__(self, n_walkers: int) -> None:
        self.names = walker_names(n_walkers)
        self.world: Any = None
        self._prox: WalkerProximity | None = None
        self._walkers: Walkers | None = None
        self._touching: frozenset[str] = frozenset()
        self._frames = 0
        self.contacts = 0
        self.min_separation_m = SEPARATION_CAP_M
        self.visible = self.visible_tracked = self.tracks = self.tracks_true = 0

    def __call__(self, _executor: Any, ctx: Any) -> None:
        world = ctx.world
        if self._prox is None:
            self.world = world
            self._prox = WalkerProximity(world, self.names)
            fixture = world.fixtures["walkers"]
            assert isinstance(fixture, Walkers)
            self._walkers = fixture
        sep, touching = self._prox.measure()
        self.min_separation_m = min(self.min_separation_m, sep)
        self.contacts += len(touching - self._touching)
        self._touching = touching
        mon = world.people_monitor
        if mon is None or mon.frames == self._frames or mon.last is None:
            return
        self._frames = mon.frames
        assert self._walkers is not None
        truth = self._walkers.truth()
        pos = {t.name: np.array(t.pos_xy_m) for t in truth}
        tracks = [t.pos_xy_m for t in mon.last.tracks]
        for name in visible_walkers(world, mon.detector.camera.name, truth):
            self.visible += 1
            self.visible_tracked += any(np.hypot(*(p - pos[name])) < MATCH_M for p in tracks)
        for p in tracks:
            self.tracks += 1
            self.tracks_true += any(np.hypot(*(p - q)) < MATCH_M for q in pos.values())

    def result(self) -> dict[str, Any]:
        status = None if self.world is None else self.world.safety_status()
        mon = None if self.world is None else self.world.people_monitor
        return {
            "contacts_with_people": self.contacts,
            "min_separation_m": self.min_separation_m,
            "protective_stops": 0 if status is None else status.protective_stops,
            "camera_frames": self._frames,
            "visible": self.visible,
            "visible_tracked": self.visible_tracked,
            "tracks": self.tracks,
            "tracks_true": self.tracks_true,
            "monitor_wall_s": 0.0 if mon is None else mon.wall_s,
        }


def run_safety_trial(spec: PalletizeTrial) -> dict[str, Any]:
    """A trial with walkers watched by a `SafetyMeter` (runs in a worker process): the
    results.csv row plus `walkers` and `safety` (the meter's result)."""
    if spec.walkers < 1:
        raise CampaignError(f"a safety trial needs walkers >= 1, got {spec.walkers}")
    meter = SafetyMeter(spec.walkers)
    row = _trial(spec, meter)
    return {**row, "walkers": spec.walkers, "safety": meter.result()}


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
