"""Name lookups in a compiled MuJoCo model that fail loudly, naming what exists."""

from __future__ import annotations

import mujoco

from ._errors import UnknownNameError

_KINDS = {
    "body": (mujoco.mjtObj.mjOBJ_BODY, "nbody"),
    "geom": (mujoco.mjtObj.mjOBJ_GEOM, "ngeom"),
    "site": (mujoco.mjtObj.mjOBJ_SITE, "nsite"),
    "joint": (mujoco.mjtObj.mjOBJ_JOINT, "njnt"),
    "sensor": (mujoco.mjtObj.mjOBJ_SENSOR, "nsensor"),
    "camera": (mujoco.mjtObj.mjOBJ_CAMERA, "ncam"),
    "actuator": (mujoco.mjtObj.mjOBJ_ACTUATOR, "nu"),
    "keyframe": (mujoco.mjtObj.mjOBJ_KEY, "nkey"),
}


def model_id(model: mujoco.MjModel, kind: str, name: str) -> int:
    """The id of a named element, or an UnknownNameError listing the names of that kind."""
    obj, count = _KINDS[kind]
    i = mujoco.mj_name2id(model, obj, name)
    if i < 0:
        names = (mujoco.mj_id2name(model, obj, k) for k in range(getattr(model, count)))
        raise UnknownNameError(
            f"{kind} in model {model_name(model)!r}", name, (n for n in names if n)
        )
    return int(i)


def model_name(model: mujoco.MjModel) -> str:
    return str(model.names[: model.names.index(b"\0")].decode())


def body_id(model: mujoco.MjModel, name: str) -> int:
    return model_id(model, "body", name)


def geom_id(model: mujoco.MjModel, name: str) -> int:
    return model_id(model, "geom", name)


def site_id(model: mujoco.MjModel, name: str) -> int:
    return model_id(model, "site", name)


def joint_id(model: mujoco.MjModel, name: str) -> int:
    return model_id(model, "joint", name)


def sensor_id(model: mujoco.MjModel, name: str) -> int:
    return model_id(model, "sensor", name)
