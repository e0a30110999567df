"""The robot package's exceptions: every bad input raises a RobotError; a physics blow-up raises
a PhysicsError (a bug in a model or a controller, never bad input nor a task failure)."""

from __future__ import annotations

from collections.abc import Iterable


class RobotError(ValueError):
    """Base class for every error the robot package raises on bad input or bad configuration."""


class UnknownNameError(RobotError, KeyError):
    """A scene, object, joint, camera or sensor name that does not exist; lists the valid ones."""

    def __init__(self, kind: str, name: object, known: Iterable[str]) -> None:
        self.kind = kind
        self.name = name
        self.known = sorted(known)
        super().__init__(f"unknown {kind} {name!r}; known: {', '.join(self.known)}")

    def __str__(self) -> str:  # KeyError would otherwise quote the whole message
        return str(self.args[0])


class LimitError(RobotError):
    """A command outside the robot's limits (joint range, torque, speed)."""


class ConfigurationError(RobotError):
    """An inconsistent world configuration (timing, realism, seeds)."""


class PhysicsError(RuntimeError):
    """MuJoCo hit a NaN, Inf or huge value (its warning counters: `mjWARN_BADQACC`, `BADQPOS`,
    `BADQVEL`) and reset the state to the keyframe-less default: the episode's physics is gone.
    Raised loudly by `World.step` instead of letting a reset scene (items back where the model
    put them) pass for a task outcome."""
