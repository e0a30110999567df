"""Microseconds per node-tick of the behavior engine, beside py_trees when it is installed.

Balanced binary trees of 127 and 1023 nodes, two shapes: all-success sequences (every node is
ticked every tick) and alternating Sequence/Selector levels over seeded random leaves (each leaf
replays its own seeded outcome table, so statuses change and deltas flow). Ours runs through an
Executor with status tracking and a subscribed delta consumer; ``delta_overhead`` compares that
with the same run with deltas off. us per node-tick = time / node ticks actually performed.

    python bench/bt_tick.py [--quick]

``us_per_node_fresh_execute_N`` times ``root.execute()`` of a freshly built tree (a one-shot
run: bind, tick to completion, release), beside py_trees' ``tick_once()`` of a fresh tree.

One JSON object per line; the last is the summary (medians of repeats; the worse shape per size).
"""

from __future__ import annotations

import argparse
import itertools
import json
import random
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from behaviors import Behavior, Executor, Node, Selector, Sequence

SIZES = {127: 6, 1023: 9}  # nodes -> depth (2**depth leaves)
SHAPES = ("all_success", "mixed")
OUTCOMES_PER_LEAF = 61  # prime, so leaf tables don't line up with each other


def _true() -> bool:
    return True


def leaf_fns(shape: str, n_leaves: int, seed: int) -> list[Callable[[], bool]]:
    """Identical outcome sources for both engines: a bound ``__next__`` of a seeded cycle."""
    if shape == "all_success":
        return [_true] * n_leaves
    rng = random.Random(seed)
    return [
        itertools.cycle([rng.random() < 0.5 for _ in range(OUTCOMES_PER_LEAF)]).__next__
        for _ in range(n_leaves)
    ]


def composite_kind(shape: str, level: int) -> str:
    if shape == "all_success":
        return "seq"
    return "seq" if level % 2 == 0 else "sel"


def build_ours(shape: str, depth: int, seed: int) -> tuple[Node, list[Node]]:
    leaves: list[Node] = [Behavior(fn) for fn in leaf_fns(shape, 2**depth, seed)]
    level_nodes = list(leaves)
    for level in range(depth - 1, -1, -1):
        cls = Sequence if composite_kind(shape, level) == "seq" else Selector
        level_nodes = [
            cls(level_nodes[i], level_nodes[i + 1]) for i in range(0, len(level_nodes), 2)
        ]
    return level_nodes[0], leaves


def build_pytrees(shape: str, depth: int, seed: int) -> tuple[Any, list[Any]]:
    import py_trees

    success, failure = py_trees.common.Status.SUCCESS, py_trees.common.Status.FAILURE

    class Leaf(py_trees.behaviour.Behaviour):
        def __init__(self, name: str, fn: Callable[[], bool]) -> None:
            super().__init__(name)
            self.fn = fn
            self.calls = 0

        def update(self) -> Any:
            self.calls += 1
            return success if self.fn() else failure

    leaves = [Leaf(f"l{i}", fn) for i, fn in enumerate(leaf_fns(shape, 2**depth, seed))]
    level_nodes: list[Any] = list(leaves)
    for level in range(depth - 1, -1, -1):
        seq = composite_kind(shape, level) == "seq"
        cls = py_trees.composites.Sequence if seq else py_trees.composites.Selector
        level_nodes = [
            cls(f"c{level}_{i}", memory=False, children=level_nodes[i : i + 2])
            for i in range(0, len(level_nodes), 2)
        ]
    return level_nodes[0], leaves


def total_ticks(root: Node) -> int:
    return sum(n.ticks for n in root.walk())


def time_ours(shape: str, depth: int, ticks: int, deltas: bool) -> tuple[float, int, int, float]:
    """(tick seconds, node ticks, leaf ticks, consumer seconds) for ``ticks`` executor steps.

    The consumer (a subscription drained every 10 ticks, as a 5 Hz websocket would) runs on
    the server's thread in production, so its time is measured apart from the tick's.
    """
    root, leaves = build_ours(shape, depth, seed=depth)
    ex = Executor(root, record_deltas=deltas, repeat=True)
    sub = ex.subscribe(maxsize=1024) if deltas else None
    dt = ex.period_s
    step = ex.step
    elapsed = consumer = 0.0
    for first in range(0, ticks, 10):
        start = time.perf_counter()
        for k in range(first, min(first + 10, ticks)):
            step(k * dt)
        elapsed += time.perf_counter() - start
        if sub is not None:
            start = time.perf_counter()
            changes = sum(
                len(e["data"]["changes"]) for e in sub.drain() if e["type"] == "tree_delta"
            )
            consumer += time.perf_counter() - start
            if not changes and shape == "mixed":
                raise RuntimeError("no deltas reached the subscriber")
    if ex.done:
        raise RuntimeError("the bench tree finished; it must keep running between ticks")
    node_ticks = total_ticks(root)
    leaf_ticks = sum(leaf.ticks for leaf in leaves)
    ex.close()
    return elapsed, node_ticks, leaf_ticks, consumer


def time_pytrees(shape: str, depth: int, ticks: int) -> tuple[float, int]:
    root, leaves = build_pytrees(shape, depth, seed=depth)
    start = time.perf_counter()
    for _ in range(ticks):
        root.tick_once()
    elapsed = time.perf_counter() - start
    return elapsed, sum(leaf.calls for leaf in leaves)


def time_fresh_execute(shape: str, depth: int, runs: int) -> tuple[float, float | None]:
    """(ours, py_trees) microseconds per node for a one-shot run of a freshly built tree:
    ``root.execute()`` (BART's execute(): bind, tick to completion, release) against
    py_trees' ``tick_once()`` of a fresh tree. Building the trees is not timed."""
    ours = 0.0
    for run in range(runs):
        root, _ = build_ours(shape, depth, seed=depth + run)
        start = time.perf_counter()
        root.execute()
        ours += time.perf_counter() - start
    nodes = 2 ** (depth + 1) - 1
    try:
        import py_trees  # noqa: F401
    except ImportError:
        return ours / runs / nodes * 1e6, None
    peer = 0.0
    for run in range(runs):
        pt_root, _ = build_pytrees(shape, depth, seed=depth + run)
        start = time.perf_counter()
        pt_root.tick_once()
        peer += time.perf_counter() - start
    return ours / runs / nodes * 1e6, peer / runs / nodes * 1e6


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer ticks and repeats")
    parser.add_argument("--repeats", type=int, default=None)
    args = parser.parse_args(argv)
    repeats = args.repeats or (3 if args.quick else 7)
    node_tick_budget = 60_000 if args.quick else 400_000  # node ticks per timed run
    try:
        import py_trees  # noqa: F401

        have_pytrees = True
    except ImportError:
        have_pytrees = False

    summary: dict[str, Any] = {"repeats": repeats, "py_trees": have_pytrees}
    ratios: list[float] = []
    overheads: list[float] = []
    for nodes, depth in SIZES.items():
        worst = 0.0
        for shape in SHAPES:
            ticks = max(20, node_tick_budget // nodes)
            on: list[float] = []
            off: list[float] = []
            peer: list[float] = []
            drain: list[float] = []  # consumer-side us per tick
            pair_overhead: list[float] = []  # on/off of back-to-back runs share the machine's load
            for _ in range(repeats):
                sec, node_ticks, leaf_ticks, drain_sec = time_ours(shape, depth, ticks, deltas=True)
                on.append(sec / node_ticks * 1e6)
                drain.append(drain_sec / ticks * 1e6)
                sec_off, node_ticks_off, _, _ = time_ours(shape, depth, ticks, deltas=False)
                off.append(sec_off / node_ticks_off * 1e6)
                pair_overhead.append(on[-1] / off[-1] - 1.0)
                if have_pytrees:
                    sec_pt, pt_leaf_calls = time_pytrees(shape, depth, ticks)
                    if pt_leaf_calls != leaf_ticks:
                        raise RuntimeError(
                            f"py_trees ran {pt_leaf_calls} leaves, ours {leaf_ticks}: not the same "
                            "work, so no comparison"
                        )
                    peer.append(sec_pt / node_ticks * 1e6)  # same ticked set as ours
            row: dict[str, Any] = {
                "nodes": nodes,
                "shape": shape,
                "ticks": ticks,
                "node_ticks_per_tick": node_ticks / ticks,
                "us_per_node_tick": statistics.median(on),
                "us_per_node_tick_no_deltas": statistics.median(off),
                "delta_overhead": statistics.median(pair_overhead),
                "consumer_us_per_tick": statistics.median(drain),
            }
            overheads.append(row["delta_overhead"])
            if peer:
                row["pytrees_us_per_node_tick"] = statistics.median(peer)
                row["pytrees_ratio"] = statistics.median(peer) / statistics.median(on)
                ratios.append(row["pytrees_ratio"])
            print(json.dumps(row), flush=True)
            worst = max(worst, row["us_per_node_tick"])
        summary[f"us_per_node_tick_{nodes}"] = worst
    summary["pytrees_ratio"] = min(ratios) if ratios else None
    summary["delta_overhead"] = max(overheads)
    fresh_ratios: list[float] = []
    for nodes, depth in SIZES.items():
        worst_fresh = 0.0
        for shape in SHAPES:
            runs = max(5, node_tick_budget // 10 // nodes)
            ours_us: list[float] = []
            peer_us: list[float] = []
            for _ in range(repeats):
                o, p = time_fresh_execute(shape, depth, runs)
                ours_us.append(o)
                if p is not None:
                    peer_us.append(p)
            row = {
                "nodes": nodes,
                "shape": shape,
                "fresh_execute_runs": runs,
                "us_per_node_fresh_execute": statistics.median(ours_us),
            }
            if peer_us:
                row["pytrees_us_per_node_fresh"] = statistics.median(peer_us)
                row["pytrees_ratio_fresh"] = statistics.median(peer_us) / statistics.median(ours_us)
                fresh_ratios.append(row["pytrees_ratio_fresh"])
            print(json.dumps(row), flush=True)
            worst_fresh = max(worst_fresh, row["us_per_node_fresh_execute"])
        summary[f"us_per_node_fresh_execute_{nodes}"] = worst_fresh
    summary["pytrees_ratio_fresh_execute"] = min(fresh_ratios) if fresh_ratios else None
    print(json.dumps(summary), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
