"""`bartop bench apple`: APPLE Table I, cluster grasping per product and arrangement.

Each trial is `cluster_grasp` in a fresh `warehouse` world whose cluster (product,
arrangement, position, yaw, size) is drawn from the trial's seed. Trials are stored in SQLite
(`apple_trials.db` in the output folder) as they finish, so a re-run resumes. Outputs:
results.csv (one row per trial), summary.json (per scenario: trials, successes, errors, rate,
failures, mean times), table.md (APPLE Table I's rows beside ours: rate, t^p, t^m, their
sum, and our grasp execution time, which APPLE gives as 6 s or 12 s with separation) and
chart.png. Error trials (our code raised) are listed apart and never counted as failures,
as in `bartop bench grasp` (server/campaign.py, whose error handling this reuses).

Times per trial [s]: t_perception_s is simulated plus compute time (fast mode stops the
clock while perception computes: APPLE's t^p is compute); t_motion_s is the approach (t^m),
t_grasp_s the Fig. 4 sequence and the lift, simulated; t_total_s the whole task, simulated
plus perception compute. sigma columns describe the trial's cluster: its centre (x, y) and
the spread of its items along their principal axes (Table I's sigma^c and sigma^d).
"""

from __future__ import annotations

import json
import sqlite3
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from robot import derive_seed
from robot.scenes import ARRANGEMENTS, PRODUCT_NAMES, PRODUCTS

from .campaign import (
    ABORT_AFTER,
    ERROR,
    CampaignAborted,
    CampaignError,
    error_signature,
    rate_chart,
    run_trials,
    write_results_csv,
)

TRIAL_MAX_SIM_S = 60.0
# APPLE Table I: (# of exp., successes, t^p mean, t^m mean, sum) per scenario [s].
APPLE_TABLE_I: dict[tuple[str, str], tuple[int, int, float, float, float]] = {
    ("beer", "rect"): (25, 22, 7.3, 9.0, 16.3),
    ("beer", "random"): (25, 23, 3.4, 11.1, 14.5),
    ("coke", "rect"): (25, 25, 3.0, 11.2, 14.2),
    ("coke", "random"): (25, 24, 3.0, 11.5, 14.5),
    ("bull", "rect"): (25, 25, 2.4, 11.1, 13.5),
    ("bull", "random"): (25, 23, 2.4, 11.5, 14.0),
}
APPLE_TOTAL = (150, 142, 3.6, 10.9, 14.5)
APPLE_GRASP_S = (6.0, 12.0)  # grasp execution without / with the separation step
ARRANGEMENT_LABELS = {"rect": "rct.", "random": "rd."}

COLUMNS = (
    "product",
    "arrangement",
    "trial",
    "seed",
    "success",
    "failure_reason",
    "t_perception_s",
    "t_motion_s",
    "t_grasp_s",
    "t_total_s",
    "wall_s",
    "separated",
    "n_items",
    "cluster_x_m",
    "cluster_y_m",
    "cluster_sd1_m",
    "cluster_sd2_m",
    "failure_detail",
    "error_type",
    "error_message",
    "error_path",
)
TIME_COLUMNS = ("t_perception_s", "t_motion_s", "t_grasp_s", "t_total_s", "wall_s")
TEXT_COLUMNS = (
    "product",
    "arrangement",
    "failure_reason",
    "failure_detail",
    "error_type",
    "error_message",
    "error_path",
)
INT_COLUMNS = ("trial", "seed", "success", "separated", "n_items")


@dataclass(frozen=True)
class AppleTrial:
    product: str
    arrangement: str
    trial: int
    seed: int
    realism: str


def _parse_list(text: str, known: tuple[str, ...], what: str) -> list[str]:
    if text.strip() == "all":
        return list(known)
    names = [n.strip() for n in text.split(",") if n.strip()]
    bad = [n for n in names if n not in known]
    if bad or not names:
        raise CampaignError(
            f"unknown {what} {bad[0] if bad else text!r}; known: {', '.join(known)} (or all)"
        )
    return list(dict.fromkeys(names))


# `bench apple --flow`: grasp (Table I, the default) or palletize (the Fig. 7 commissioning run,
# server/campaign_palletize.py).
FLOWS = ("grasp", "palletize")


def parse_flow(text: str) -> str:
    if text not in FLOWS:
        raise CampaignError(f"unknown flow {text!r}; known: {', '.join(FLOWS)}")
    return text


def parse_products(text: str) -> list[str]:
    return _parse_list(text, PRODUCT_NAMES, "product")


def parse_arrangements(text: str) -> list[str]:
    return _parse_list(text, ARRANGEMENTS, "arrangement")


def trial_seed(base_seed: int, product: str, arrangement: str, trial: int) -> int:
    """Per-trial seeds in [0, 2**63), stable across runs and scenario subsets."""
    return derive_seed(base_seed, "apple_trial", product, arrangement, trial, bits=63)


def _cluster_stats(xy: np.ndarray) -> tuple[float, float, float, float]:
    """Centre (x, y) and the item spread along the principal axes, larger first [m]."""
    c = xy.mean(axis=0)
    ev = np.sqrt(np.clip(np.linalg.eigvalsh(np.cov(xy.T)), 0.0, None))[::-1]
    return float(c[0]), float(c[1]), float(ev[0]), float(ev[1])


def run_trial(spec: AppleTrial) -> dict[str, Any]:
    """One trial in a fresh world (runs in a worker process): its results.csv row."""
    from robot import World
    from robot.scenes import draw_cluster, warehouse_scene
    from tasks import execute_in_world

    wall0 = time.perf_counter()
    cluster = draw_cluster(spec.product, spec.arrangement, spec.seed)
    err: dict[str, Any] | None = None
    tm: dict[str, dict[str, float]] = {
        k: {"sim_s": 0.0, "wall_s": 0.0} for k in ("perception", "motion", "grasp", "total")
    }
    success, reason, detail, separated = False, "", "", False
    try:
        world = World(
            warehouse_scene(spec.product, spec.arrangement, spec.seed),
            seed=spec.seed,
            realism=spec.realism,
            use_gl=False,
        )
        out = execute_in_world(
            world, "cluster_grasp", {"product": spec.product}, max_sim_s=TRIAL_MAX_SIM_S
        )
        tm, success = out.timings, out.success
        reason = out.failure_reason or ""
        detail = str(out.result.get("failure_detail", "")) if not success else ""
        separated = bool(out.result.get("separated", False))
        err = out.error
    except Exception as exc:  # raised outside the tree: an error trial, not a dead campaign
        tb = exc.__traceback__
        while tb is not None and tb.tb_next is not None:
            tb = tb.tb_next
        where = "run_trial" if tb is None else f"{Path(tb.tb_frame.f_code.co_filename).name}"
        err = {"type": type(exc).__name__, "message": str(exc), "path": where}
    if err is not None:
        success, reason = False, ERROR
        detail = f"{err['type']}: {err['message']} (in {err['path']})"
    cx, cy, sd1, sd2 = _cluster_stats(cluster.xy_m)
    return {
        "product": spec.product,
        "arrangement": spec.arrangement,
        "trial": spec.trial,
        "seed": spec.seed,
        "success": bool(success),
        "failure_reason": reason,
        "t_perception_s": tm["perception"]["sim_s"] + tm["perception"]["wall_s"],
        "t_motion_s": tm["motion"]["sim_s"],
        "t_grasp_s": tm["grasp"]["sim_s"],
        "t_total_s": tm["total"]["sim_s"] + tm["perception"]["wall_s"],
        "wall_s": time.perf_counter() - wall0,
        "separated": int(separated),
        "n_items": len(cluster.xy_m),
        "cluster_x_m": cx,
        "cluster_y_m": cy,
        "cluster_sd1_m": sd1,
        "cluster_sd2_m": sd2,
        "failure_detail": detail[:300],
        "error_type": "" if err is None else str(err["type"]),
        "error_message": "" if err is None else str(err["message"])[:500],
        "error_path": "" if err is None else str(err["path"]),
    }


def _sql_type(column: str) -> str:
    return "TEXT" if column in TEXT_COLUMNS else "INTEGER" if column in INT_COLUMNS else "REAL"


class AppleStore:
    """Trials in SQLite (WAL, synchronous=FULL), keyed by product/arrangement/trial/realism."""

    def __init__(self, path: Path) -> None:
        self.db = sqlite3.connect(str(path))
        self.db.execute("PRAGMA journal_mode=WAL")
        self.db.execute("PRAGMA synchronous=FULL")
        cols = ", ".join(f"{c} {_sql_type(c)}" for c in COLUMNS)
        self.db.execute(
            f"CREATE TABLE IF NOT EXISTS apple_trials ({cols}, realism TEXT, "
            "PRIMARY KEY (product, arrangement, trial, realism))"
        )
        self.db.commit()

    def add(self, row: dict[str, Any], realism: str) -> None:
        vals = [row[c] for c in COLUMNS] + [realism]
        names = ", ".join((*COLUMNS, "realism"))
        self.db.execute(
            f"INSERT OR REPLACE INTO apple_trials ({names}) VALUES ({', '.join('?' * len(vals))})",
            vals,
        )
        self.db.commit()

    def rows(self, realism: str) -> list[dict[str, Any]]:
        cur = self.db.execute(
            f"SELECT {', '.join(COLUMNS)} FROM apple_trials WHERE realism=?", (realism,)
        )
        out = []
        for r in cur:
            d = dict(zip(COLUMNS, r, strict=True))
            for c in INT_COLUMNS:
                d[c] = int(d[c])
            d["success"] = bool(d["success"])
            for c in TEXT_COLUMNS:
                d[c] = d[c] or ""
            out.append(d)
        return out

    def close(self) -> None:
        self.db.close()


def run_apple_campaign(
    products: list[str],
    arrangements: list[str],
    trials: int,
    seed: int,
    workers: int,
    out_dir: Path,
    *,
    realism: str = "realistic",
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run (or resume) the campaign and write the four outputs; returns the summary.
    Bad input raises CampaignError before anything is written."""
    if trials < 1 or workers < 1:
        raise CampaignError("--trials and --workers must be >= 1")
    if realism not in ("realistic", "ideal"):
        raise CampaignError(f"unknown realism {realism!r}; known: realistic, ideal")
    for p in products:
        parse_products(p)
    for a in arrangements:
        parse_arrangements(a)
    out_dir.mkdir(parents=True, exist_ok=True)
    store = AppleStore(out_dir / "apple_trials.db")
    wanted = {
        (p, a, t): trial_seed(seed, p, a, t)
        for p in products
        for a in arrangements
        for t in range(trials)
    }
    have = {(r["product"], r["arrangement"], r["trial"]): r["seed"] for r in store.rows(realism)}
    todo = [
        AppleTrial(p, a, t, s, realism)
        for (p, a, t), s in wanted.items()
        if have.get((p, a, t)) != s
    ]
    total, finished = len(wanted), len(wanted) - len(todo)
    say = progress or (lambda s: print(s, file=sys.stderr, flush=True))
    t0 = time.perf_counter()
    first: list[dict[str, Any]] = []
    abort: list[str] = []

    def record(row: dict[str, Any]) -> bool:
        nonlocal finished
        store.add(row, realism)
        finished += 1
        head = (
            f"[{finished}/{total}] {row['product']} {row['arrangement']} #{row['trial']} "
            f"(seed {row['seed']})"
        )
        el = time.perf_counter() - t0
        if row["failure_reason"] == ERROR:
            say(f"{head}: ERROR {row['failure_detail']} ({el:.0f} s)")
        else:
            say(f"{head}: {'ok' if row['success'] else row['failure_reason']} ({el:.0f} s)")
        if len(first) < ABORT_AFTER:
            first.append(row)
            errs = [r for r in first if r["failure_reason"] == ERROR]
            if (
                len(first) == ABORT_AFTER
                and len(errs) == ABORT_AFTER
                and len({error_signature(r) for r in errs}) == 1
            ):
                abort.append(
                    f"stopped: the first {ABORT_AFTER} trials all raised the same error "
                    f"({first[0]['failure_detail']}); a bug or a broken install, "
                    "not a robot result"
                )
                say(f"bartop bench: {abort[0]}")
                return False
        return True

    if finished:
        say(f"resuming: {finished}/{total} trials already stored")
    run_trials(todo, run_trial, workers, record)
    rows = [
        r
        for r in store.rows(realism)
        if wanted.get((r["product"], r["arrangement"], r["trial"])) == r["seed"]
    ]
    store.close()
    order = {k: i for i, k in enumerate(wanted)}
    rows.sort(key=lambda r: order[(r["product"], r["arrangement"], r["trial"])])
    summary = write_outputs(
        rows, products, arrangements, realism, out_dir, abort[0] if abort else None
    )
    if abort:
        raise CampaignAborted(abort[0], summary)
    return summary


def _mean(xs: list[float]) -> float | None:
    return float(np.mean(xs)) if xs else None


def _std(xs: list[float]) -> float | None:
    return float(np.std(xs)) if xs else None


def _stats(rows: list[dict[str, Any]]) -> dict[str, Any]:
    judged = [r for r in rows if r["failure_reason"] != ERROR]
    n, k = len(judged), sum(r["success"] for r in judged)
    reasons: dict[str, int] = {}
    for r in judged:
        if not r["success"]:
            reasons[r["failure_reason"]] = reasons.get(r["failure_reason"], 0) + 1
    out: dict[str, Any] = {
        "trials": n,
        "successes": k,
        "errors": len(rows) - n,
        "rate": k / n if n else None,
        "failures": reasons,
        "separations": sum(r["separated"] for r in judged),
    }
    for c in TIME_COLUMNS:
        out[f"mean_{c}"] = _mean([r[c] for r in judged])
        out[f"std_{c}"] = _std([r[c] for r in judged])
    tpm = [r["t_perception_s"] + r["t_motion_s"] for r in judged]
    out["mean_t_perception_plus_motion_s"] = _mean(tpm)
    out["std_t_perception_plus_motion_s"] = _std(tpm)
    if len(rows) >= 2:
        centres = np.array([[r["cluster_x_m"], r["cluster_y_m"]] for r in rows])
        ev = np.sqrt(np.clip(np.linalg.eigvalsh(np.cov(centres.T)), 0.0, None))[::-1]
        out["sigma_c_cm"] = [round(100 * float(e), 2) for e in ev]
    out["sigma_d_cm"] = (
        [
            round(100 * float(np.mean([r[c] for r in rows])), 2)
            for c in ("cluster_sd1_m", "cluster_sd2_m")
        ]
        if rows
        else None
    )
    return out


def write_outputs(
    rows: list[dict[str, Any]],
    products: list[str],
    arrangements: list[str],
    realism: str,
    out_dir: Path,
    aborted: str | None = None,
) -> dict[str, Any]:
    write_results_csv(out_dir / "results.csv", rows, COLUMNS)
    scenarios: dict[str, Any] = {}
    for p in products:
        for a in arrangements:
            scenarios[f"{p}/{a}"] = _stats(
                [r for r in rows if r["product"] == p and r["arrangement"] == a]
            )
    errors = [
        {
            c: r[c]
            for c in (
                "product",
                "arrangement",
                "trial",
                "seed",
                "error_type",
                "error_message",
                "error_path",
            )
        }
        for r in rows
        if r["failure_reason"] == ERROR
    ]
    summary: dict[str, Any] = {
        "realism": realism,
        "scenarios": scenarios,
        "total": _stats(rows),
        "errors": errors,
    }
    if aborted is not None:
        summary["aborted"] = aborted
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    (out_dir / "table.md").write_text(_table_md(summary, products, arrangements))
    _chart(summary, products, arrangements, out_dir / "chart.png")
    return summary


def _f(x: float | None, sd: float | None = None) -> str:
    if x is None:
        return "–"
    return f"{x:.1f}" if sd is None else f"{x:.1f} ± {sd:.1f}"


def _label(p: str, a: str) -> str:
    return f"{PRODUCTS[p].title} {ARRANGEMENT_LABELS[a]}"


def _row(label: str, paper: tuple[int, int, float, float, float], s: dict[str, Any]) -> str:
    n, k, tp, tm, tsum = paper
    rate = "–" if s["rate"] is None else f"{100 * s['rate']:.1f}"
    return (
        f"| {label} | {n} | {k} | {100 * k / n:.1f} | {tp} | {tm} | {tsum} "
        f"| {s['trials']} | {s['successes']} | {rate} | {s['errors']} "
        f"| {_f(s['mean_t_perception_s'], s['std_t_perception_s'])} "
        f"| {_f(s['mean_t_motion_s'], s['std_t_motion_s'])} "
        f"| {_f(s['mean_t_perception_plus_motion_s'], s['std_t_perception_plus_motion_s'])} "
        f"| {_f(s['mean_t_grasp_s'], s['std_t_grasp_s'])} | {s['separations']} "
        f"| {', '.join(map(str, s.get('sigma_c_cm') or [])) or '–'} "
        f"| {', '.join(map(str, s.get('sigma_d_cm') or [])) or '–'} |"
    )


def _table_md(summary: dict[str, Any], products: list[str], arrangements: list[str]) -> str:
    lines = [
        f"# Cluster grasping, APPLE Table I layout ({summary['realism']} preset)",
        "",
        "APPLE columns: # of exp., successes, rate [%], t^p, t^m, sum [s] (real robot). bartop: "
        "trials, successes, rate [%], errors (not counted), t^p, t^m, t^p + t^m, grasp execution "
        f"[s] (APPLE: {APPLE_GRASP_S[0]:.0f} s, {APPLE_GRASP_S[1]:.0f} s with separation), "
        "separations, sigma^c and sigma^d of the clusters [cm]; times mean ± std.",
        "",
        "| Scenario | APPLE # | APPLE succ. | APPLE rate | APPLE t^p | APPLE t^m | APPLE sum "
        "| bartop # | bartop succ. | bartop rate | errors | t^p | t^m | t^p + t^m | grasp | sep. "
        "| sigma^c | sigma^d |",
        "|" + "---|" * 18,
    ]
    for p in products:
        for a in arrangements:
            lines.append(
                _row(_label(p, a), APPLE_TABLE_I[(p, a)], summary["scenarios"][f"{p}/{a}"])
            )
    lines.append(_row("Total", APPLE_TOTAL, summary["total"]))
    lines.append("")
    if "aborted" in summary:
        lines += [f"**Campaign {summary['aborted']}**", ""]
    fails = summary["total"]["failures"]
    if fails:
        lines += ["Failures: " + ", ".join(f"{k} {v}" for k, v in sorted(fails.items())), ""]
    if summary["errors"]:
        lines += [
            f"**{len(summary['errors'])} trial(s) raised an error** (a bug or a broken install, "
            "not a robot result; left out of the rates above):",
            "",
        ]
        lines += [
            f"- {e['product']} {e['arrangement']} #{e['trial']} (seed {e['seed']}): "
            f"{e['error_type']}: {e['error_message']} (in {e['error_path']})"
            for e in summary["errors"]
        ]
        lines.append("")
    return "\n".join(lines)


def _chart(
    summary: dict[str, Any], products: list[str], arrangements: list[str], path: Path
) -> None:
    keys = [(p, a) for p in products for a in arrangements]
    ours: list[float | None] = [summary["scenarios"][f"{p}/{a}"]["rate"] or 0.0 for p, a in keys]
    paper = [APPLE_TABLE_I[k][1] / APPLE_TABLE_I[k][0] for k in keys]
    rate_chart(path, [_label(p, a) for p, a in keys], paper, ours, "APPLE paper")
