"""Looking at a tree from outside: JSON-able snapshots and a text rendering for logs."""

from __future__ import annotations

from typing import Any

from behaviors._composites import AllOf, AnyOf, Composite, Parallel, Selector, Sequence
from behaviors._core import Node
from behaviors._status import STATUS_NAMES

MARKS = {"idle": " ", "running": "*", "success": "+", "failure": "x"}
CHAIN_KINDS = frozenset(c.kind for c in (Sequence, Selector, Parallel, AllOf, AnyOf))


def node_dict(node: Node) -> dict[str, Any]:
    """One node's own fields, without children."""
    return {
        "id": node.id,
        "name": node.name,
        "kind": node.kind,
        "status": STATUS_NAMES[node.status],
        "ticks": node.ticks,
        "successes": node.successes,
        "failures": node.failures,
        "last_change_t": node.last_change_t,
        "error": dict(node.error) if node.error is not None else None,
        "params": node.params(),
    }


def _chain(node: Node) -> tuple[list[Node], list[int]]:
    """The operands of a same-operator chain rooted at ``node`` and the ids folded into it.

    A nested node is folded only if it is the same kind and was never given a name: a name is a
    user's way of saying "this sub-expression is a thing", so it stays visible.
    """
    operands: list[Node] = []
    merged: list[int] = []
    stack = [node.right, node.left] if isinstance(node, Composite) else []
    while stack:
        child = stack.pop()
        if isinstance(child, Composite) and child.kind == node.kind and not child._named:
            merged.append(child.id)
            stack.extend((child.right, child.left))
        else:
            operands.append(child)
    return operands, merged


def snapshot(node: Node, flatten: bool = False) -> dict[str, Any]:
    """The subtree as nested dicts of plain JSON types; ``flatten`` folds operator chains."""
    out = node_dict(node)
    if flatten and isinstance(node, Composite):
        children, merged = _chain(node)
        out["merged_ids"] = merged
    else:
        children = list(node.children)
    out["children"] = [snapshot(c, flatten) for c in children]
    return out


def flatten_snapshot(snap: dict[str, Any]) -> dict[str, Any]:
    """``snapshot(node, flatten=True)`` computed from a stored, unflattened snapshot dict.

    A dict does not say whether a node was named, so a composite whose name equals its kind
    counts as unnamed (what ``Node.named`` is for: a name that differs from the kind).
    An already flattened snapshot (it has ``merged_ids``) comes back unchanged.
    """
    out = {k: v for k, v in snap.items() if k != "children"}
    kids = list(snap.get("children") or [])
    if snap.get("kind") in CHAIN_KINDS and "merged_ids" not in snap:
        operands: list[dict[str, Any]] = []
        merged: list[int] = []
        stack = list(reversed(kids))
        while stack:
            child = stack.pop()
            if child.get("kind") == snap["kind"] and child.get("name") == child.get("kind"):
                merged.append(child["id"])
                stack.extend(reversed(child.get("children") or []))
            else:
                operands.append(child)
        out["merged_ids"] = merged
        kids = operands
    out["children"] = [flatten_snapshot(c) for c in kids]
    return out


def render_text(tree: Node | dict[str, Any], flatten: bool = False) -> str:
    """An indented tree, one node a line: ``[+] #3 Sequence 'name' (error ...)``."""
    snap = tree.snapshot(flatten) if isinstance(tree, Node) else tree
    lines: list[str] = []
    stack: list[tuple[dict[str, Any], int]] = [(snap, 0)]
    while stack:
        item, depth = stack.pop()
        label = item["name"] if item["name"] == item["kind"] else f"{item['kind']} {item['name']!r}"
        line = f"{'    ' * depth}[{MARKS[item['status']]}] #{item['id']} {label}"
        extra = {k: v for k, v in item["params"].items() if v is not None and k != "mode"}
        if extra:
            line += " " + " ".join(f"{k}={v!r}" for k, v in extra.items())
        if item["error"] is not None:
            line += f"  ! {item['error']['type']}: {item['error']['message']}"
        lines.append(line)
        stack.extend((c, depth + 1) for c in reversed(item["children"]))
    return "\n".join(lines)
