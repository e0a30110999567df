"""Shared pytest fixtures."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from robot import BaseSpec, CameraSpec, GripperSpec, JointGroup, RobotSpec, SceneSpec

WaitUntil = Callable[..., Any]


def _wait_until(
    cond: Callable[[], Any], timeout_s: float = 20.0, poll_s: float = 0.02, what: str = "condition"
) -> Any:
    """Poll a condition until it is truthy or the deadline passes (then fail, naming it);
    returns the truthy value, so a condition can hand back what it waited for."""
    deadline = time.monotonic() + timeout_s
    while not (got := cond()):
        if time.monotonic() > deadline:
            pytest.fail(f"timed out after {timeout_s} s waiting for {what}")
        time.sleep(poll_s)
    return got


@pytest.fixture
def wait_until() -> WaitUntil:
    return _wait_until


def _run_tree(world: Any, tree: Any, ctx: Any, max_sim_s: float = 60.0) -> Any:
    """Tick a task tree against its world in lockstep (fast mode) until it finishes or
    `max_sim_s` of simulated time pass; returns the executor's result."""
    from behaviors import Executor

    with Executor(tree, clock=world, blackboard=ctx.blackboard) as ex:
        t0 = world.now()
        while not ex.done and world.now() - t0 < max_sim_s:
            if ex.waiting_on_workers:
                ex.wait_for_workers(0.05)
                continue
            world.run_for(0.02)
            ex.step(world.now())
        return ex.result


@pytest.fixture
def run_tree() -> Callable[..., Any]:
    return _run_tree


# -- a second robot (robots are values): a planar-base 3-DOF arm with a parallel gripper --------
MINI_ASSETS = Path(__file__).parent / "robot" / "assets"


def _mini_robot(mjcf: Path, base_kind: str = "planar") -> RobotSpec:
    base_joints = ("base_x", "base_y", "base_yaw") if base_kind == "planar" else ("base_free",)
    n_base = len(base_joints)
    return RobotSpec(
        name="mini_arm" if base_kind == "planar" else "mini_arm_free",
        mjcf=mjcf,
        arm=JointGroup(("mini_j1", "mini_j2", "mini_j3"), (2.0,) * 3, (6.0,) * 3),
        gripper=GripperSpec(
            "parallel", JointGroup(("finger_l", "finger_r"), (0.2,) * 2, (2.0,) * 2)
        ),
        base=BaseSpec(base_kind, JointGroup(base_joints, (1.0,) * n_base, (2.0,) * n_base)),  # type: ignore[arg-type]
        ee_site="mini_ee",
        cameras=(CameraSpec("mini_cam", 64, 48, "depth"),),
    )


@pytest.fixture(scope="session")
def mini_robot() -> RobotSpec:
    return _mini_robot(MINI_ASSETS / "mini_arm.xml")


@pytest.fixture(scope="session")
def mini_free_robot(tmp_path_factory: pytest.TempPathFactory) -> RobotSpec:
    """The mini arm on a free-floating base (nq = nv + 1), written next to its meshes-free MJCF."""
    text = (MINI_ASSETS / "mini_arm.xml").read_text()
    start, end = text.index('<body name="mini_carriage_x"'), text.index('<body name="mini_base">')
    text = (
        text[:start]
        + '<body name="mini_base" pos="0 0 0.05" childclass="robot">'
        + text[end + len('<body name="mini_base">') :]
    )
    text = text.replace(
        '<joint name="base_yaw" type="hinge" axis="0 0 1" range="-3.14 3.14"/>',
        '<freejoint name="base_free"/>',
    )
    close = "    </body>\n      </body>\n    </body>\n  </worldbody>"
    text = text.replace(close, "    </body>\n  </worldbody>")
    text = "\n".join(
        line
        for line in text.splitlines()
        if not any(f'name="{m}_m"' in line for m in ("base_x", "base_y", "base_yaw"))
    )
    text = text.replace('qpos="0 0 0 0 0.6 -1.2 0 0"', 'qpos="0 0 0.05 1 0 0 0 0 0.6 -1.2 0 0"')
    path = tmp_path_factory.mktemp("mini") / "mini_arm_free.xml"
    path.write_text(text)
    return _mini_robot(path, "free")


@pytest.fixture(scope="session")
def mini_scene(mini_robot: RobotSpec) -> SceneSpec:
    return SceneSpec(
        name="mini",
        mjcf=MINI_ASSETS / "mini_scene.xml",
        robot=mini_robot,
        surfaces=("mini_table_top",),
        objects=("mini_box",),
        reach_m=1.0,
    )
