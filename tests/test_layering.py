"""DESIGN.md's import rule: robot ← behaviors ← console/server; nothing imports server."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OURS = {"robot", "behaviors", "console", "server", "static"}
ALLOWED: dict[str, set[str]] = {
    "robot": set(),
    "behaviors": {"robot"},
    "console": {"robot", "behaviors"},
    "server": {"robot", "behaviors", "console", "static"},
    "static": set(),
}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module.split(".")[0])
    return found & OURS


def test_packages_import_only_the_layers_below() -> None:
    violations = []
    for pkg, allowed in ALLOWED.items():
        for path in sorted((ROOT / pkg).rglob("*.py")):
            bad = _imports(path) - allowed - {pkg}
            if bad:
                violations.append(f"{path.relative_to(ROOT)} imports {sorted(bad)}")
    assert not violations, "\n".join(violations)


def test_nothing_outside_robot_touches_mjdata() -> None:
    offenders = []
    for pkg in ("behaviors", "console", "server", "bench"):
        for path in sorted((ROOT / pkg).rglob("*.py")):
            text = path.read_text()
            if "import mujoco" in text or "MjData" in text:
                offenders.append(str(path.relative_to(ROOT)))
    assert not offenders, offenders


def test_the_rule_checker_catches_a_violation(tmp_path: Path) -> None:
    bad = tmp_path / "x.py"
    bad.write_text("import server.app\nfrom behaviors import Sequence\n")
    assert _imports(bad) == {"server", "behaviors"}
