"""Small meshed models of our own for the viewer's tests (and docs/screenshots.sh): mesh assets defined
inline in the MJCF (``<mesh vertex=... face=...>``), their vertices deliberately away from the mesh's
origin and its principal axes, so that MuJoCo's compiler re-centres and re-orients them.

* :data:`PROBE_XML`: a free "vehicle" body with a box mesh placed by a geom pose, a hinged child carrying
  an off-centre tetrahedron, a material-coloured mesh and a collision box in group 3 (hidden in MuJoCo's
  viewer);
* :func:`meshed_crazyflie`: the shipped Crazyflie with a canopy mesh on its frame (visual only: the model
  takes no inertia from geoms, so it flies exactly as the shipped one).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _numbers(rows) -> str:
    return "  ".join(" ".join(f"{x:.6g}" for x in r) for r in rows)


#: a 0.4 × 0.2 × 0.1 box with one corner at the mesh origin (its centre is at (0.2, 0.1, 0.05))
BOX_VERTICES = np.array([[x, y, z] for z in (0.0, 0.1) for y in (0.0, 0.2) for x in (0.0, 0.4)])
BOX_FACES = np.array([[0, 2, 3], [0, 3, 1], [4, 5, 7], [4, 7, 6], [0, 1, 5], [0, 5, 4],
                      [2, 6, 7], [2, 7, 3], [0, 4, 6], [0, 6, 2], [1, 3, 7], [1, 7, 5]])  # outward, CCW
#: an irregular tetrahedron far from its origin: MuJoCo moves its frame to the centroid and rotates it
TET_VERTICES = np.array([[1.0, 2.0, 3.0], [1.3, 2.0, 3.0], [1.0, 2.2, 3.0], [1.0, 2.0, 3.1]])
TET_FACES = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])

PROBE_XML = f"""
<mujoco model="mesh-probe">
  <compiler angle="radian"/>
  <asset>
    <mesh name="box" vertex="{_numbers(BOX_VERTICES)}" face="{_numbers(BOX_FACES)}"/>
    <mesh name="tet" vertex="{_numbers(TET_VERTICES)}" face="{_numbers(TET_FACES)}"/>
    <material name="paint" rgba="0.1 0.7 0.3 1"/>
  </asset>
  <worldbody>
    <body name="probe" pos="0.3 -0.2 1.0">
      <freejoint/>
      <geom name="hull" type="mesh" mesh="box" pos="0.05 0.02 -0.01" euler="0.3 -0.2 0.5" rgba="0.8 0.3 0.2 1"/>
      <geom name="painted" type="mesh" mesh="tet" pos="-0.2 0 0" material="paint"/>
      <geom name="collision" type="box" size="0.3 0.2 0.1" group="3"/>
      <body name="arm" pos="0.1 0.2 0.05" euler="0 0.4 0">
        <joint name="spin" type="hinge" axis="0.3 0.4 0.866"/>
        <geom name="tip" type="mesh" mesh="tet"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def canopy(radius: float = 0.015, top: float = 0.009, z0: float = 0.004, z1: float = 0.011, sides: int = 8):
    """A low, many-sided dome (frustum) standing on z = z0: (vertices, faces), outward and counter-clockwise."""
    a = 2 * np.pi * (np.arange(sides) + 0.5) / sides
    ring = lambda r, z: np.c_[r * np.cos(a), r * np.sin(a), np.full(sides, z)]  # noqa: E731
    verts = np.vstack([ring(radius, z0), ring(top, z1)])
    faces = []
    for i in range(sides):
        j = (i + 1) % sides
        faces += [[i, j, sides + j], [i, sides + j, sides + i]]  # the side
    faces += [[sides, sides + i, sides + i + 1] for i in range(1, sides - 1)]  # the top cap
    faces += [[0, i + 1, i] for i in range(1, sides - 1)]  # the bottom cap
    return verts, np.array(faces)


def meshed_crazyflie(path: Path) -> Path:
    """Write the shipped Crazyflie with a canopy mesh on its frame to ``path`` (returned)."""
    text = (ROOT / "models_xml" / "crazyflie.xml").read_text(encoding="utf-8")
    verts, faces = canopy()
    asset = (f'  <asset>\n    <mesh name="canopy" vertex="{_numbers(verts)}" face="{_numbers(faces)}"/>\n'
             '    <material name="canopy" rgba="0.2 0.25 0.3 1"/>\n  </asset>\n\n  <worldbody>')
    frame = '<geom name="frame" type="box"'
    assert text.count("<worldbody>") == 1 and text.count(frame) == 1, "the shipped crazyflie.xml changed its layout"
    text = text.replace("  <worldbody>", asset, 1).replace(
        frame, '<geom name="canopy" type="mesh" mesh="canopy" material="canopy"/>\n      ' + frame, 1)
    path.write_text(text, encoding="utf-8")
    return path
