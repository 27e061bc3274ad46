"""Compile shipped or user MJCF models with one-line errors; the self-contained MJCF text a recording embeds."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

from mjatt.errors import ModelLoadError, ResourceError
from mjatt.resources import model_path

__all__ = ["ModelLoadError", "load_model", "model_source", "model_from_source", "model_differences",
           "model_description"]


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


def model_source(name_or_path: str | Path) -> str:
    """The MJCF of a model as one text that compiles without its folder: the file's own text (comments
    kept), or, for a file that ``<include>``s others, MuJoCo's XML of the whole model (``MjSpec.to_xml``,
    the includes merged in).  Mesh, texture and height-field files stay references by path."""
    try:
        path = model_path(name_or_path)
    except ResourceError as e:
        raise ModelLoadError(str(e)) from None
    text = path.read_text(encoding="utf-8")
    if re.search(r"<include\b", text):
        # inlined by hand, not MjSpec.to_xml(): that rewrites numbers (measured: the shipped satellite's
        # body_inertia and geom_quat change in the last bits), while the attribute strings kept here
        # compile to the same model bit for bit
        root = ET.fromstring(text)
        _inline(root, path.parent)
        text = ET.tostring(root, encoding="unicode")
    return text


def _inline(element: ET.Element, folder: Path, depth: int = 0) -> None:
    """Replace every ``<include file=...>`` below ``element`` by the children of that file's ``<mujoco>``
    (MuJoCo resolves include paths against the main file's folder)."""
    children = []
    for child in list(element):
        if child.tag != "include":
            _inline(child, folder, depth)
            children.append(child)
            continue
        name = child.get("file", "")
        if depth > 20:
            raise ModelLoadError(f"<include file={name!r}>: includes nested more than 20 deep")
        try:
            sub = ET.fromstring((folder / name).read_text(encoding="utf-8"))
        except (OSError, ET.ParseError) as e:
            raise ModelLoadError(f"<include file={name!r}> in a model under {str(folder)!r}: {e}") from None
        _inline(sub, folder, depth + 1)
        children.extend(sub)
    element[:] = children


def model_from_source(text: str, where: str) -> mujoco.MjModel:
    """Compile MJCF text (e.g. a recording's ``/model``); ``where`` names it in the error."""
    try:
        return mujoco.MjModel.from_xml_string(text)
    except ValueError as e:
        raise ModelLoadError(f"{where}: the MJCF does not compile: {' '.join(str(e).split())}") from None


def model_differences(a: mujoco.MjModel, b: mujoco.MjModel) -> list[str]:
    """Fields of two compiled models that are not bit for bit equal (sizes, every numeric array, the
    options, the names); empty when ``b`` is the same model as ``a``."""
    out = []
    for name in dir(a):
        if name.startswith("_"):
            continue
        va, vb = getattr(a, name), getattr(b, name, None)
        if isinstance(va, (int, float)) and not isinstance(va, bool):
            if va != vb:
                out.append(name)
        elif isinstance(va, np.ndarray):
            if not (isinstance(vb, np.ndarray) and va.shape == vb.shape
                    and np.array_equal(va, vb, equal_nan=va.dtype.kind in "fc")):
                out.append(name)
    for name in dir(a.opt):
        if not name.startswith("_") and not callable(getattr(a.opt, name)):
            va, vb = np.asarray(getattr(a.opt, name)), np.asarray(getattr(b.opt, name))
            if va.shape != vb.shape or not np.array_equal(va, vb):
                out.append(f"opt.{name}")
    return out


def model_description(path: Path) -> str:
    """The first paragraph of an MJCF file's leading comment, on one line ("" when it has none)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError:
        return ""
    m = re.match(r"\s*<!--(.*?)-->", text, re.S)
    if not m:
        return ""
    first = " ".join(re.split(r"\n\s*\n", m.group(1).strip(), maxsplit=1)[0].split())
    return re.sub(r'\s*\("[^"]*"\)', "", first)  # without a quoted paper title in parentheses
