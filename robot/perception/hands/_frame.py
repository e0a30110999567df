"""One stereo observation of the hand: both images, the believed camera rig, the FK prediction.

Capturing (rendering) is kept apart from tracking so benchmarks can time the tracker alone,
and tests can hand the tracker images they drew into.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..._spatial import FloatArray, invert_transform
from ..._world import World
from ._depth import DepthView
from ._errors import HandTrackingError
from ._image import F_MJ_OPT, Pinhole

STEREO_LEFT, STEREO_RIGHT = "stereo_left", "stereo_right"


@dataclass(frozen=True)
class StereoFrame:
    """What the tracker gets: images and what the robot believes about its cameras and arm.

    Camera poses are MuJoCo camera frames (−z forward, +y up) through the believed
    (mis-calibrated) extrinsics; `q_rad` is the believed robot configuration (the order of
    world.robot.joint_names) whose forward kinematics predicts the hand pose. `depth` is the
    head's depth image taken with the pair (None: the robot has none, or it was not asked
    for), which the tracker fuses for the depth the stereo edges see poorly."""

    images: dict[str, NDArray[np.uint8]]
    cameras: tuple[str, str]
    intrinsics: dict[str, Pinhole]
    T_world_cam: dict[str, FloatArray]
    q_rad: FloatArray
    T_world_hand_fk: FloatArray
    t_s: float
    depth: DepthView | None = None

    @property
    def T_left_right_opt(self) -> FloatArray:
        """Pose of the right camera's optical frame in the left one's."""
        left, right = self.cameras
        return (
            F_MJ_OPT @ invert_transform(self.T_world_cam[left]) @ self.T_world_cam[right] @ F_MJ_OPT
        )


def tool_site(world: World) -> str:
    """The name of the robot's tool frame (the tracked hand frame).

    A robot spec names it where the World has one (robots as values); the ARM-S tool site
    has always been "ee_site"."""
    spec = getattr(world, "robot_spec", None)
    return str(spec.ee_site) if spec is not None else "ee_site"


def believed_configuration(world: World) -> FloatArray:
    """The robot configuration the robot believes (encoder readings), in the order of
    world.robot.joint_names (arm, hand, neck, then a base where the robot has one)."""
    s = world.state()
    base = getattr(s, "q_base", np.zeros(0))
    return np.concatenate([s.q_arm_rad, s.q_hand_rad, s.q_neck, base])


def capture_frame(
    world: World,
    q_rad: FloatArray | None = None,
    images: dict[str, NDArray[np.uint8]] | None = None,
    cameras: tuple[str, str] = (STEREO_LEFT, STEREO_RIGHT),
    frame: str | None = None,
    depth: bool = True,
) -> StereoFrame:
    """Render (or take) both stereo images and read the believed rig and FK prediction.

    `q_rad` overrides the believed configuration (a test injects joint errors this way);
    `images` overrides the rendered images (a test draws distractors into them). With
    `depth` the robot's depth camera (its first camera of kind "depth", if it has one) is
    read too, with the realism preset's noise, through its believed extrinsics.
    """
    if world.cameras is None:
        raise HandTrackingError("bad_input", "the world has no camera rig")
    if len(cameras) != 2 or cameras[0] == cameras[1]:
        raise HandTrackingError("bad_input", f"expected two distinct cameras, got {cameras}")
    q = believed_configuration(world) if q_rad is None else np.asarray(q_rad, dtype=float)
    n_joints = len(world.robot.joint_names)
    if q.shape != (n_joints,) or not np.all(np.isfinite(q)):
        raise HandTrackingError(
            "bad_input", f"q_rad must be {n_joints} finite joint values, got {q.shape}"
        )
    if images is None:
        if not world.gl_available:
            raise HandTrackingError("no_gl", "hand tracking needs RGB images: the world has no GL")
        images = {c: world.render_rgb(c) for c in cameras}
    K, T = {}, {}
    for c in cameras:
        if c not in images:
            raise HandTrackingError("bad_input", f"no image for camera {c!r}; got {list(images)}")
        k = world.cameras.intrinsics(c)  # raises UnknownNameError for an unknown camera
        K[c] = Pinhole(float(k.f_px), float(k.cx), float(k.cy), int(k.width), int(k.height))
        im = np.asarray(images[c])
        if im.shape != (k.height, k.width, 3) or im.dtype != np.uint8:
            raise HandTrackingError(
                "bad_input",
                f"image for {c!r} must be {k.height}×{k.width}×3 uint8, got {im.shape} {im.dtype}",
            )
        T[c] = world.T_world_camera(c, believed=True)
    view = None
    tof = [s.name for s in world.cameras.specs if s.kind == "depth"] if depth else []
    if tof:
        k = world.cameras.intrinsics(tof[0])
        view = DepthView(
            tof[0],
            world.depth_image(tof[0], noisy=True),
            Pinhole(float(k.f_px), float(k.cx), float(k.cy), int(k.width), int(k.height)),
            world.T_world_camera(tof[0], believed=True),
        )
    return StereoFrame(
        {c: np.asarray(images[c]) for c in cameras},
        (cameras[0], cameras[1]),
        K,
        T,
        q,
        world.robot.frame_pose(q, tool_site(world) if frame is None else frame),
        world.sim_time_s,
        view,
    )
