"""Compile shipped or user MJCF models with one-line errors."""

from __future__ import annotations

from pathlib import Path

import mujoco

from mjatt.errors import ModelLoadError, ResourceError
from mjatt.resources import model_path

__all__ = ["ModelLoadError", "load_model"]




def load_model(name_or_path: str | Path) -> mujoco.MjModel:
    """``"satellite"`` → the shipped ``models_xml/satellite.xml``; a path → that file."""
    try:
        path = model_path(name_or_path)
    except ResourceError as e:
        raise ModelLoadError(str(e)) from None
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except ValueError as e:
        reason = " ".join(str(e).split())
        raise ModelLoadError(f"model file {str(path)!r} does not compile: {reason}") from None
