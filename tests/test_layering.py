"""DESIGN.md's layer table: robot and behaviors import none of ours; tasks import robot and
behaviors; console robot and behaviors; server everything; nothing imports server; no module
outside robot/ imports mujoco."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OURS = {"robot", "behaviors", "tasks", "console", "server", "static"}
ALLOWED: dict[str, set[str]] = {
    "robot": set(),
    "behaviors": set(),
    "tasks": {"robot", "behaviors"},
    "console": {"robot", "behaviors"},
    "server": {"robot", "behaviors", "tasks", "console", "static"},
    "static": set(),
    # bench/safety.py runs the palletize campaign's trials (issue 20's brief: a bench script
    # may import server to reuse a campaign's trial runner).
    "bench": {"robot", "behaviors", "tasks", "console", "server"},
}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module.split(".")[0])
    return found


def test_packages_import_only_the_layers_below() -> None:
    violations = []
    for pkg, allowed in ALLOWED.items():
        for path in sorted((ROOT / pkg).rglob("*.py")):
            bad = (_imports(path) & OURS) - allowed - {pkg}
            if bad:
                violations.append(f"{path.relative_to(ROOT)} imports {sorted(bad)}")
    assert not violations, "\n".join(violations)


def test_nothing_outside_robot_imports_mujoco() -> None:
    offenders = []
    for pkg in sorted(set(ALLOWED) - {"robot"}):
        for path in sorted((ROOT / pkg).rglob("*.py")):
            if "mujoco" in _imports(path) or "MjData" in path.read_text():
                offenders.append(str(path.relative_to(ROOT)))
    assert not offenders, offenders


def test_the_rule_checker_catches_a_violation(tmp_path: Path) -> None:
    bad = tmp_path / "x.py"
    bad.write_text("import server.app\nfrom tasks.skills import plan_to\nimport mujoco as mj\n")
    assert _imports(bad) & OURS == {"server", "tasks"}
    assert "mujoco" in _imports(bad)
