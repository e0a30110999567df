"""`bartop bench grasp`: the Table I campaign (DESIGN.md "Campaigns and scale"), and the runner
every campaign shares.

The runner is campaign-agnostic: a `TrialSchema` says what a campaign's rows are (its SQLite
table, columns and key, and the column a row measures: "object" here, "task" for
`bench manip` in server/campaign_manip.py), `run_trials` runs picklable trial specs through a
trial function (a process pool, one process, or Ray) and `Recorder` stores, reports and
aborts; `summarize` groups judged rows per unit. Each campaign module brings its trial
function, its rows and its paper table.

Independent seeded trials, each `grasp_and_place` in a fresh world holding the one object,
run in a process pool (default) or on Ray (chunked). Every finished trial is committed to
SQLite (`trials.db` in the output folder) at once, so an interrupted campaign resumes: a
re-run skips the (object, trial, approach) rows already stored. Outputs: results.csv,
summary.json, table.md (the paper's Table I beside ours), chart.png.

Times per trial (seconds): perception and planning are simulated seconds plus their compute
(fast mode stops simulated time while a worker leaf computes), motion and grasp simulated
seconds; t_total_s the whole task in simulated seconds plus that compute; wall_s the trial's
wall-clock time; t_lifted_s (after DESIGN.md's columns) from the start to the object lifted
5 cm, on the same clock as t_total_s (empty when it never was): the acquisition time APPLE's
Table I reports. failure_detail is the operator-readable sentence behind failure_reason.

A trial whose code raised is an `error` (failure_reason "error", error_type / error_message /
error_path filled in), never a failure: it is printed loudly as it happens, listed apart in
summary.json and table.md, and left out of the success rate. When the first ABORT_AFTER
trials of a run all raise the same error (a broken install or a bug, not a robot result),
the campaign stops with CampaignAborted.
"""

from __future__ import annotations

import csv
import json
import multiprocessing as mp
import re
import sqlite3
import sys
import time
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from robot import BENCH_OBJECTS, derive_seed

OBJECTS = BENCH_OBJECTS  # the nine ARM-S Table I objects
# ARM-S Table I (grasping row): number of trials and success rate on the real robot.
PAPER_TABLE_I = {
    "rock": (26, 1.00),
    "maglite": (24, 0.92),
    "ball": (32, 1.00),
    "radio": (24, 0.88),
    "screwdriver": (30, 0.92),
    "hammer": (35, 0.97),
    "shovel": (33, 0.82),
    "pelican_case": (37, 0.97),
    "floodlight": (25, 0.84),
}
PAPER_LABELS = {"screwdriver": "Driver", "pelican_case": "Pelican"}
APPLE_ACQUISITION_S = 23.5  # APPLE Table I: mean full grasp acquisition time
COLUMNS = (
    "object",
    "trial",
    "seed",
    "approach",
    "success",
    "failure_reason",
    "t_perception_s",
    "t_planning_s",
    "t_motion_s",
    "t_grasp_s",
    "t_total_s",
    "wall_s",
    "t_lifted_s",
    "failure_detail",
    "error_type",
    "error_message",
    "error_path",
)
TIME_COLUMNS = (*COLUMNS[6:12], "t_lifted_s")
TEXT_COLUMNS = (
    "object",
    "approach",
    "failure_reason",
    "failure_detail",
    "error_type",
    "error_message",
    "error_path",
)
INT_COLUMNS = ("trial", "seed", "success")  # seeds reach 2**63: a REAL column would round them
ERROR = "error"  # failure_reason of a trial whose code raised
ABORT_AFTER = 3  # the first this many trials all raising the same error stop the campaign
TRIAL_MAX_SIM_S = 90.0


class CampaignError(ValueError):
    """Bad campaign input (unknown object, bad counts, missing backend)."""


class CampaignAborted(RuntimeError):
    """The first trials all raised the same error; the outputs hold what ran."""

    def __init__(self, message: str, summary: dict[str, Any]) -> None:
        super().__init__(message)
        self.summary = summary


@dataclass(frozen=True)
class TrialSpec:
    object: str
    trial: int
    seed: int
    approach: str
    realism: str
    localize: str = "perception"
    record_dir: str | None = None  # `--record`: <out>/recordings/<object>_<trial>.mcap


def parse_objects(text: str) -> list[str]:
    if text.strip() == "all":
        return list(OBJECTS)
    names = [n.strip() for n in text.split(",") if n.strip()]
    bad = [n for n in names if n not in OBJECTS]
    if bad or not names:
        raise CampaignError(
            f"unknown object {bad[0] if bad else text!r}; known: {', '.join(OBJECTS)} (or all)"
        )
    return names


def trial_seed(base_seed: int, obj: str, trial: int) -> int:
    """Independent per-trial seeds in [0, 2**63), stable across runs and object subsets.

    Hashed (robot.derive_seed): an affine map of a large --seed leaves the seed range.
    """
    return derive_seed(base_seed, "grasp_trial", obj, trial, bits=63)


def error_signature(row: dict[str, Any]) -> tuple[str, str, str]:
    """What makes two errors "the same": type, node path, message with its numbers masked
    (the issue's open3d error quoted each trial's own seed)."""
    msg = re.sub(r"\d+", "#", str(row.get("error_message") or ""))
    return (str(row.get("error_type") or ""), str(row.get("error_path") or ""), msg)


def run_trial(spec: TrialSpec) -> dict[str, Any]:
    """One trial in a fresh world (runs in a worker process): its results.csv row."""
    return run_trial_logged(spec)[0]


def run_trial_logged(spec: TrialSpec) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """One trial: its row and its tree's status transitions ({id, status, t}, oldest first)."""
    params = {"object": spec.object, "approach": spec.approach, "localize": spec.localize}
    record_path = None
    if spec.record_dir is not None:
        record_path = Path(spec.record_dir) / f"{spec.object}_{spec.trial}.mcap"
    cols, result, transitions = task_trial(
        "bench",
        spec.seed,
        spec.realism,
        "grasp_and_place",
        params,
        [spec.object],
        record_path=record_path,
    )
    lifted = result.get("t_lifted_s")
    row = {
        "object": spec.object,
        "trial": spec.trial,
        "seed": spec.seed,
        "approach": spec.approach,
        **cols,
        "t_lifted_s": None if lifted is None else float(lifted),
    }
    return {c: row[c] for c in COLUMNS}, transitions


def task_trial(
    scene: Any,
    seed: int,
    realism: str,
    task: str,
    params: dict[str, Any],
    objects: list[str] | None = None,
    max_sim_s: float | None = None,
    record_path: Path | None = None,
    on_tick: Callable[[Any, Any], None] | None = None,
) -> tuple[dict[str, Any], dict[str, Any], list[dict[str, Any]]]:
    """One task in a fresh seeded world, fast mode: (the columns every campaign's row has:
    success, failure_reason, the phase times, wall_s, failure_detail and the error columns;
    the task's result; its tree's status transitions). Code that raised, in the tree or
    outside it, makes an `error` row, never a dead campaign. `max_sim_s` defaults to
    TRIAL_MAX_SIM_S as it is when the trial runs; with `record_path` the trial is recorded
    to that MCAP file (`--record`). `scene` may be a `SceneSpec` (a scene with walkers);
    `on_tick(executor, ctx)` observes the run (tasks.execute_in_world's hook; not with
    `record_path`)."""
    from robot import World
    from tasks import execute_in_world

    wall0 = time.perf_counter()
    err: dict[str, Any] | None = None
    transitions: list[dict[str, Any]] = []
    result: dict[str, Any] = {}
    try:
        world = World(scene=scene, seed=seed, realism=realism, objects=objects)
        limit = TRIAL_MAX_SIM_S if max_sim_s is None else max_sim_s
        if record_path is None:
            out = execute_in_world(world, task, params, max_sim_s=limit, on_tick=on_tick)
        else:
            from .recording import record_trial

            out = record_trial(world, task, params, record_path, max_sim_s=limit)
        tm = out.timings
        success, reason = out.success, out.failure_reason
        result = out.result
        detail = str(out.result.get("failure_detail", "")) if not success else ""
        err = out.error
        transitions = out.transitions
    except Exception as exc:  # raised outside the tree: an error trial, not a dead campaign
        tm = {k: {"sim_s": 0.0, "wall_s": 0.0} for k in ("perception", "planning", "motion")}
        tm |= {"grasp": {"sim_s": 0.0, "wall_s": 0.0}, "total": {"sim_s": 0.0, "wall_s": 0.0}}
        success = False
        err = {"type": type(exc).__name__, "message": str(exc), "path": _where(exc)}
    if err is not None:
        success, reason = False, ERROR
        detail = f"{err['type']}: {err['message']} (in {err['path']})"

    def compute(p: str) -> float:
        return tm[p]["sim_s"] + tm[p]["wall_s"]

    cols = {
        "success": bool(success),
        "failure_reason": reason or "",
        "t_perception_s": compute("perception"),
        "t_planning_s": compute("planning"),
        "t_motion_s": tm["motion"]["sim_s"],
        "t_grasp_s": tm["grasp"]["sim_s"],
        "t_total_s": tm["total"]["sim_s"] + tm["perception"]["wall_s"] + tm["planning"]["wall_s"],
        "wall_s": time.perf_counter() - wall0,
        "failure_detail": detail[:300],
        "error_type": "" if err is None else str(err["type"]),
        "error_message": "" if err is None else str(err["message"])[:500],
        "error_path": "" if err is None else str(err["path"]),
    }
    return cols, result, transitions


def _where(exc: BaseException) -> str:
    """Where code outside the tree raised: the innermost frame, as file:line in function."""
    tb = exc.__traceback__
    while tb is not None and tb.tb_next is not None:
        tb = tb.tb_next
    if tb is None:
        return "run_trial"
    code = tb.tb_frame.f_code
    return f"{Path(code.co_filename).name}:{tb.tb_lineno} in {code.co_name}"


def run_chunk(specs: list[Any], fn: TrialFn = run_trial) -> list[dict[str, Any]]:
    return [fn(s) for s in specs]


@dataclass(frozen=True)
class TrialSchema:
    """A campaign's rows: SQLite table, columns (`unit` first, then "trial" and "seed"), the
    primary key besides the realism preset, and which columns are text or integers (the rest
    are REAL). `optional_text` are text columns an older store may lack: read back as ""."""

    table: str
    columns: tuple[str, ...]
    key: tuple[str, ...]
    text: tuple[str, ...]
    ints: tuple[str, ...] = INT_COLUMNS
    optional_text: tuple[str, ...] = ()

    @property
    def unit(self) -> str:
        return self.columns[0]

    def sql_type(self, column: str) -> str:
        return "TEXT" if column in self.text else "INTEGER" if column in self.ints else "REAL"


GRASP_SCHEMA = TrialSchema(
    "campaign_trials",
    COLUMNS,
    ("object", "trial", "approach"),
    TEXT_COLUMNS,
    optional_text=TEXT_COLUMNS[3:],
)


class TrialStore:
    """Campaign trials in SQLite (WAL, synchronous=FULL), keyed by the schema's key and the
    realism preset (the grasp campaign's by default: object/trial/approach)."""

    def __init__(self, path: Path, schema: TrialSchema = GRASP_SCHEMA) -> None:
        self.schema = schema
        self.db = sqlite3.connect(str(path))
        self.db.execute("PRAGMA journal_mode=WAL")
        self.db.execute("PRAGMA synchronous=FULL")
        cols = ", ".join(f"{c} {schema.sql_type(c)}" for c in schema.columns)
        self.db.execute(
            f"CREATE TABLE IF NOT EXISTS {schema.table} ({cols}, realism TEXT, "
            f"PRIMARY KEY ({', '.join(schema.key)}, realism))"
        )
        # A store from before the t_lifted_s / failure_detail / error columns resumes with
        # them empty.
        have = {r[1] for r in self.db.execute(f"PRAGMA table_info({schema.table})")}
        for c in schema.columns:
            if c not in have:
                self.db.execute(f"ALTER TABLE {schema.table} ADD COLUMN {c} {schema.sql_type(c)}")
        self.db.commit()

    def done(self, where: dict[str, Any]) -> set[tuple[str, int, int]]:
        """(unit, trial, seed) stored with these column values: a trial resumes only under
        the seed it ran with."""
        cond = " AND ".join(f"{k}=?" for k in where)
        rows = self.db.execute(
            f"SELECT {self.schema.unit}, trial, seed FROM {self.schema.table} WHERE {cond}",
            tuple(where.values()),
        )
        return {(o, int(t), int(sd)) for o, t, sd in rows}

    def done_keys(self, approach: str, realism: str) -> set[tuple[str, int, int]]:
        """(object, trial, seed) stored for a grasp campaign's approach and preset."""
        return self.done({"approach": approach, "realism": realism})

    def add(self, row: dict[str, Any], realism: str) -> None:
        columns = self.schema.columns
        vals = [row[c] for c in columns] + [realism]
        marks = ", ".join("?" * len(vals))
        names = ", ".join((*columns, "realism"))
        self.db.execute(
            f"INSERT OR REPLACE INTO {self.schema.table} ({names}) VALUES ({marks})", vals
        )
        self.db.commit()

    def select(
        self,
        units: Iterable[str],
        trials: int,
        where: dict[str, Any],
        seed_of: Callable[[str, int], int] | None = None,
    ) -> list[dict[str, Any]]:
        """Stored rows of these units with trial < `trials` and these column values, in the
        units' order then by trial; rows whose seed is not `seed_of(unit, trial)` (stored by
        a campaign with another --seed) are left out."""
        sc, us = self.schema, list(units)
        cond = " AND ".join(f"{k}=?" for k in where)
        cur = self.db.execute(
            f"SELECT {', '.join(sc.columns)} FROM {sc.table} WHERE {cond} AND trial < ? "
            f"AND {sc.unit} IN ({', '.join('?' * len(us))}) ORDER BY {sc.unit}, trial",
            (*where.values(), trials, *us),
        )
        out = []
        for r in cur:
            d = dict(zip(sc.columns, r, strict=True))
            d["trial"], d["seed"], d["success"] = (
                int(d["trial"]),
                int(d["seed"]),
                bool(d["success"]),
            )
            for c in sc.optional_text:
                d[c] = d[c] or ""
            if seed_of is not None and d["seed"] != seed_of(d[sc.unit], d["trial"]):
                continue  # stored by a campaign with another --seed
            out.append(d)
        order = {o: i for i, o in enumerate(us)}
        return sorted(out, key=lambda d: (order[d[sc.unit]], d["trial"]))

    def rows(
        self,
        objects: Iterable[str],
        trials: int,
        approach: str,
        realism: str,
        seed_of: Callable[[str, int], int] | None = None,
    ) -> list[dict[str, Any]]:
        """A grasp campaign's stored rows (see `select`)."""
        return self.select(objects, trials, {"approach": approach, "realism": realism}, seed_of)

    def close(self) -> None:
        self.db.close()


TrialFn = Callable[[Any], dict[str, Any]]


class Recorder:
    """Stores each finished trial at once, reports it, and decides when a run must stop: when
    its first ABORT_AFTER trials all raised the same error (then `aborted` says why)."""

    def __init__(
        self,
        store: TrialStore,
        realism: str,
        total: int,
        finished: int,
        say: Callable[[str], None],
    ) -> None:
        self.store, self.realism, self.total, self.finished = store, realism, total, finished
        self.say = say
        self.t0 = time.perf_counter()
        self.first: list[dict[str, Any]] = []  # this run's first trials, in finishing order
        self.aborted: str | None = None

    def __call__(self, row: dict[str, Any]) -> bool:
        """Store one trial and report it; False once the campaign should stop."""
        self.store.add(row, self.realism)
        self.finished += 1
        el = time.perf_counter() - self.t0
        unit = self.store.schema.unit
        head = f"[{self.finished}/{self.total}] {row[unit]} #{row['trial']} (seed {row['seed']})"
        if row["failure_reason"] == ERROR:
            self.say(f"{head}: ERROR {row['failure_detail']} ({el:.0f} s)")
        else:
            ok = "ok" if row["success"] else row["failure_reason"]
            self.say(f"{head}: {ok} ({el:.0f} s)")
        first = self.first
        if len(first) < ABORT_AFTER:
            first.append(row)
            sigs = {error_signature(r) for r in first if r["failure_reason"] == ERROR}
            if (
                len(first) == ABORT_AFTER
                and len(sigs) == 1
                and all(r["failure_reason"] == ERROR for r in first)
            ):
                self.aborted = (
                    f"stopped: the first {ABORT_AFTER} trials all raised the same error "
                    f"({first[0]['failure_detail']}); this is a bug or a broken install, "
                    "not a robot result"
                )
                self.say(f"bartop bench: {self.aborted}")
                return False
        return True


def run_trials(
    todo: list[Any],
    fn: TrialFn,
    workers: int,
    record: Callable[[dict[str, Any]], bool],
    *,
    backend: str = "process",
    address: str | None = None,
) -> None:
    """Run trial specs through `fn` (a picklable module-level function) and hand each row to
    `record` as it finishes, until `record` says stop."""
    if not todo:
        return
    if backend == "ray":
        _run_ray(todo, workers, address, record, fn)
    elif workers == 1:
        for spec in todo:
            if not record(fn(spec)):
                break
    else:
        _run_pool(todo, workers, record, fn)


def run_campaign(
    objects: list[str],
    trials: int,
    seed: int,
    workers: int,
    approach: str,
    out_dir: Path,
    *,
    backend: str = "process",
    realism: str = "realistic",
    address: str | None = None,
    localize: str = "perception",
    progress: Callable[[str], None] | None = None,
    record_trials: bool = False,
) -> dict[str, Any]:
    """Run (or resume) a campaign and write the four outputs; returns the summary."""
    if trials < 1 or workers < 1:
        raise CampaignError("--trials and --workers must be >= 1")
    if approach not in ("planned", "reactive"):
        raise CampaignError(f"unknown approach {approach!r}; known: planned, reactive")
    if realism not in ("realistic", "ideal"):
        raise CampaignError(f"unknown realism {realism!r}; known: realistic, ideal")
    if backend not in ("process", "ray"):
        raise CampaignError(f"unknown backend {backend!r}; known: process, ray")
    out_dir.mkdir(parents=True, exist_ok=True)
    store = TrialStore(out_dir / "trials.db")
    done = store.done_keys(approach, realism)
    todo = [
        TrialSpec(
            o,
            t,
            trial_seed(seed, o, t),
            approach,
            realism,
            localize,
            str(out_dir / "recordings") if record_trials else None,
        )
        for o in objects
        for t in range(trials)
        if (o, t, trial_seed(seed, o, t)) not in done
    ]
    total = len(objects) * trials
    say = progress or (lambda s: print(s, file=sys.stderr, flush=True))
    record = Recorder(store, realism, total, total - len(todo), say)
    if record.finished:
        say(f"resuming: {record.finished}/{total} trials already stored")
    try:
        run_trials(todo, run_trial, workers, record, backend=backend, address=address)
        rows = store.rows(objects, trials, approach, realism, lambda o, t: trial_seed(seed, o, t))
    finally:
        store.close()
    summary = write_outputs(rows, objects, approach, realism, out_dir, record.aborted)
    if record.aborted:
        raise CampaignAborted(record.aborted, summary)
    return summary


def _run_pool(
    todo: list[Any],
    workers: int,
    record: Callable[[dict[str, Any]], bool],
    fn: TrialFn = run_trial,
) -> None:
    # forkserver, not fork: a fork of a process that holds EGL contexts (a test run, a
    # server) hangs in the worker's first render, and forking a threaded process is unsafe.
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("forkserver"))
    try:
        pending = {pool.submit(fn, s) for s in todo}
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for f in done:
                if not record(f.result()):
                    for p in pending:
                        p.cancel()
                    return
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _run_ray(
    todo: list[Any],
    workers: int,
    address: str | None,
    record: Callable[[dict[str, Any]], bool],
    fn: TrialFn = run_trial,
) -> None:
    try:
        import ray
    except ImportError as exc:
        raise CampaignError(
            "the ray backend needs the 'ray' package (pip install ray); it is not installed"
        ) from exc
    if address:
        ray.init(address=address, _node_ip_address="127.0.0.1", ignore_reinit_error=True)
    else:
        ray.init(num_cpus=workers, _node_ip_address="127.0.0.1", ignore_reinit_error=True)
    remote = ray.remote(run_chunk)
    size = max(1, len(todo) // (workers * 4))
    pending = [remote.remote(todo[i : i + size], fn) for i in range(0, len(todo), size)]
    while pending:
        ready, pending = ray.wait(pending, num_returns=1)
        for row in ray.get(ready[0]):
            if not record(row):
                for ref in pending:
                    ray.cancel(ref)
                return


def _mean(xs: list[float | None]) -> float | None:
    """Mean over the values present (t_lifted_s is empty for a trial that never lifted)."""
    vals = [x for x in xs if x is not None]
    return sum(vals) / len(vals) if vals else None


def summarize(
    rows: list[dict[str, Any]], units: list[str], unit: str, time_columns: Iterable[str]
) -> tuple[dict[str, Any], dict[str, Any], list[dict[str, Any]]]:
    """(per unit, total, errors): judged trials, successes, errors apart, rate, the failure
    reasons counted, and mean times over the judged trials (errors are not robot trials)."""
    tcs = tuple(time_columns)
    per: dict[str, Any] = {}
    for o in units:
        rs = [r for r in rows if r[unit] == o]
        judged = [r for r in rs if r["failure_reason"] != ERROR]
        n, k = len(judged), sum(r["success"] for r in judged)
        reasons: dict[str, int] = {}
        for r in judged:
            if not r["success"]:
                reasons[r["failure_reason"]] = reasons.get(r["failure_reason"], 0) + 1
        per[o] = {
            "trials": n,  # judged trials: errors are not trials of the robot
            "successes": k,
            "errors": len(rs) - n,
            "rate": k / n if n else None,
            "failures": reasons,
            **{f"mean_{c}": _mean([r[c] for r in judged]) for c in tcs},
        }
    judged_all = [r for r in rows if r["failure_reason"] != ERROR]
    n_all = len(judged_all)
    k_all = sum(r["success"] for r in judged_all)
    errors = [
        {c: r[c] for c in (unit, "trial", "seed", "error_type", "error_message", "error_path")}
        for r in rows
        if r["failure_reason"] == ERROR
    ]
    total = {
        "trials": n_all,
        "successes": k_all,
        "errors": len(errors),
        "rate": k_all / n_all if n_all else None,
        **{f"mean_{c}": _mean([r[c] for r in judged_all]) for c in tcs},
    }
    return per, total, errors


def write_outputs(
    rows: list[dict[str, Any]],
    objects: list[str],
    approach: str,
    realism: str,
    out_dir: Path,
    aborted: str | None = None,
) -> dict[str, Any]:
    write_results_csv(out_dir / "results.csv", rows, COLUMNS)
    per, total, errors = summarize(rows, objects, "object", TIME_COLUMNS)
    summary = {
        "approach": approach,
        "realism": realism,
        "objects": per,
        "total": total,
        "errors": errors,
    }
    if aborted is not None:
        summary["aborted"] = aborted
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    (out_dir / "table.md").write_text(_table_md(per, objects, approach, realism, summary))
    _chart(per, objects, out_dir / "chart.png")
    return summary


def _secs(x: float | None) -> str:
    return "–" if x is None else f"{x:.1f} s"


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:.0f}%"


def _table_md(
    per: dict[str, Any], objects: list[str], approach: str, realism: str, summary: dict[str, Any]
) -> str:
    head = ["Grasping"] + [PAPER_LABELS.get(o, o.replace("_", " ").title()) for o in objects]
    lines = [
        f"# Grasp-and-place, ARM-S Table I layout ({approach} approach, {realism} preset)",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
        "| Num. Trials (paper) | " + " | ".join(str(PAPER_TABLE_I[o][0]) for o in objects) + " |",
        "| Success Rate (paper) | " + " | ".join(_pct(PAPER_TABLE_I[o][1]) for o in objects) + " |",
        "| Num. Trials (bartop) | " + " | ".join(str(per[o]["trials"]) for o in objects) + " |",
        "| Success Rate (bartop) | " + " | ".join(_pct(per[o]["rate"]) for o in objects) + " |",
        "| Errors, not counted (bartop) | "
        + " | ".join(str(per[o]["errors"]) for o in objects)
        + " |",
        "| Mean t_total_s (bartop) | "
        + " | ".join(
            "–" if per[o]["mean_t_total_s"] is None else f"{per[o]['mean_t_total_s']:.1f}"
            for o in objects
        )
        + " |",
        "| Mean t_lifted_s (bartop) | "
        + " | ".join(
            "–" if per[o]["mean_t_lifted_s"] is None else f"{per[o]['mean_t_lifted_s']:.1f}"
            for o in objects
        )
        + " |",
        "",
        f"Paper numbers: ARM-S Table I (real robot). APPLE Table I reports a mean grasp "
        f"acquisition time of {APPLE_ACQUISITION_S} s. bartop overall: "
        f"{summary['total']['successes']}/{summary['total']['trials']} "
        f"({_pct(summary['total']['rate'])}), mean t_lifted_s "
        f"{_secs(summary['total']['mean_t_lifted_s'])}.",
        "",
    ]
    if "aborted" in summary:
        lines += [f"**Campaign {summary['aborted']}**", ""]
    lines += error_lines(summary, "object")
    return "\n".join(lines)


def write_results_csv(path: Path, rows: list[dict[str, Any]], columns: tuple[str, ...]) -> None:
    """Every campaign's results.csv: one row per trial, success as 0/1."""
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(columns))
        w.writeheader()
        for r in rows:
            w.writerow({**r, "success": int(r["success"])})


def error_lines(summary: dict[str, Any], unit: str) -> list[str]:
    """table.md's list of trials whose code raised (empty when none), `unit` naming the case."""
    if not summary["errors"]:
        return []
    lines = [
        f"**{len(summary['errors'])} trial(s) raised an error** (a bug or a broken install, "
        "not a robot result; left out of the success rates above):",
        "",
    ]
    lines += [
        f"- {e[unit]} #{e['trial']} (seed {e['seed']}): {e['error_type']}: "
        f"{e['error_message']} (in {e['error_path']})"
        for e in summary["errors"]
    ]
    return [*lines, ""]


def _chart(per: dict[str, Any], objects: list[str], path: Path) -> None:
    ours = [per[o]["rate"] or 0.0 for o in objects]
    paper = [PAPER_TABLE_I[o][1] for o in objects]
    rate_chart(path, objects, paper, ours, "ARM-S paper")


def rate_chart(
    path: Path,
    labels: list[str],
    paper: list[float],
    ours: list[float | None],
    paper_label: str,
    rotation_deg: float = 30.0,
) -> None:
    """Every campaign's chart.png: the paper's success rate beside ours per case (a case
    with `None` was not run: no bar)."""
    run = [(x, o) for x, o in enumerate(ours) if o is not None]
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        # Without matplotlib, Pillow (a dependency) draws plain bars.
        from PIL import Image, ImageDraw

        img = Image.new("RGB", (60 * len(labels) + 20, 220), "white")
        d = ImageDraw.Draw(img)
        for i, p in enumerate(paper):
            d.rectangle([20 + 60 * i, 200 - 180 * p, 42 + 60 * i, 200], fill=(120, 120, 200))
            d.text((20 + 60 * i, 205), labels[i][:8], fill="black")
        for i, o in run:
            d.rectangle([44 + 60 * i, 200 - 180 * o, 66 + 60 * i, 200], fill=(230, 130, 40))
        img.save(path)
        return
    fig, ax = plt.subplots(figsize=(8, 3.5))
    xs = range(len(labels))
    ax.bar([x - 0.2 for x in xs], paper, 0.4, label=paper_label)
    ax.bar([x + 0.2 for x, _ in run], [o for _, o in run], 0.4, label="bartop")
    ax.set_xticks(list(xs), labels, rotation=rotation_deg)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success rate")
    # Above the axes: inside, it covers the bars of a rate near 1.
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2, frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
