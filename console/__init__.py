"""The console's viser 3-D scene (imports robot/ and behaviors/ only; control goes through the
API, never through viser)."""

from ._layers import LAYERS, Layers, downsample
from ._scene import ConsoleError, ConsoleScene

__all__ = ["LAYERS", "ConsoleError", "ConsoleScene", "Layers", "downsample"]
