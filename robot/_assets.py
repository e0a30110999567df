"""Where the MJCF files live (the robots and scenes using them are values: robots/, scenes/)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

ASSETS_DIR = Path(str(resources.files("robot") / "assets"))
