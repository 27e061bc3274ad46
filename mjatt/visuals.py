"""The 3-D part of a recording: a vehicle's MuJoCo bodies as nested Rerun entities below
``/world/<vehicle>``, its geoms as static shapes, and the body poses as columns.

A child body's offset from its parent never changes, so it is logged once (static); rotations of hinged
bodies (the satellite's wheels, the rotors) and the root's free-joint pose are logged per sample.
Quaternions are w-first here and converted to Rerun's xyzw at this boundary only.
"""

from __future__ import annotations

import mujoco
import numpy as np
import rerun as rr

from mjatt.rotations import qmul, to_xyzw

__all__ = ["BodyVisuals"]


class BodyVisuals:
    """The bodies below ``root_body`` of one vehicle, drawn as Rerun entities."""

    def __init__(self, rec, model: mujoco.MjModel, vehicle: str, root_body: str, prefix: str = ""):
        self.rec, self.model, self.vehicle, self.prefix = rec, model, vehicle, prefix
        self._bodies = self._log_visual(root_body)

    def _body_name(self, b: int) -> str:
        name = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, b) or f"body{b}"
        return name.removeprefix(self.prefix) or f"body{b}"

    def _log_visual(self, root_body: str) -> list[tuple[int, str]]:
        m = self.model
        root = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, root_body)
        paths = {root: f"/world/{self.vehicle}"}
        order = [root]
        for b in range(root + 1, m.nbody):  # MuJoCo orders bodies parent-before-child
            p = int(m.body_parentid[b])
            if p in paths:
                paths[b] = f"{paths[p]}/{self._body_name(b)}"
                order.append(b)
        for b in order:
            if b != root:  # a child body's offset from its parent never changes: logged once
                self.rec.log(paths[b], rr.Transform3D(translation=m.body_pos[b]), static=True)
            for g in range(m.body_geomadr[b], m.body_geomadr[b] + m.body_geomnum[b]):
                self._log_geom(paths[b], g)
        return [(b, paths[b]) for b in order]

    def _log_geom(self, body_path: str, g: int) -> None:
        m = self.model
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"
        path = f"{body_path}/geom/{name}"
        color = (np.clip(m.geom_rgba[g], 0, 1) * 255).astype(np.uint8)
        size = m.geom_size[g]
        gtype = m.geom_type[g]
        self.rec.log(path, rr.Transform3D(translation=m.geom_pos[g], quaternion=rr.Quaternion(xyzw=to_xyzw(m.geom_quat[g]))),
                     static=True)
        if gtype == mujoco.mjtGeom.mjGEOM_BOX:
            shape = rr.Boxes3D(half_sizes=[size], colors=[color], fill_mode="solid")
        elif gtype == mujoco.mjtGeom.mjGEOM_CYLINDER:
            shape = rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], colors=[color], fill_mode="solid")
        elif gtype == mujoco.mjtGeom.mjGEOM_CAPSULE:
            # Rerun puts one end of a capsule at the origin, MuJoCo centres it: shift by half its length
            shape = rr.Capsules3D(lengths=[2 * size[1]], radii=[size[0]], translations=[[0.0, 0.0, -size[1]]],
                                  colors=[color])
        elif gtype in (mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_ELLIPSOID):
            half = [size[0]] * 3 if gtype == mujoco.mjtGeom.mjGEOM_SPHERE else size
            shape = rr.Ellipsoids3D(half_sizes=[half], colors=[color], fill_mode="solid")
        else:  # meshes, planes: not drawn (the pose still is)
            return
        self.rec.log(path, shape, static=True)

    def _body_poses(self, qpos: np.ndarray) -> list[tuple[str, np.ndarray | None, np.ndarray]]:
        """Per body entity: translation (None where it never changes: logged once, statically) and w-first
        quaternion relative to its parent entity, from qpos rows (free joint on the root, hinges below;
        other joints are drawn at their rest pose)."""
        m = self.model
        out = []
        n = len(qpos)
        for b, path in self._bodies:
            pos = None
            quat = np.tile(m.body_quat[b], (n, 1))
            for j in range(m.body_jntadr[b], m.body_jntadr[b] + m.body_jntnum[b]):
                adr = m.jnt_qposadr[j]
                if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
                    pos, quat = qpos[:, adr:adr + 3], qpos[:, adr + 3:adr + 7]
                elif m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
                    ang = qpos[:, adr]
                    axis = m.jnt_axis[j]
                    rot = np.concatenate([np.cos(ang / 2)[:, None], np.sin(ang / 2)[:, None] * axis], axis=1)
                    quat = qmul(quat, rot)
            out.append((path, pos, quat))
        return out

    def write(self, index, qpos: np.ndarray) -> None:
        """Send the body poses of the rows of ``qpos`` at the time ``index``."""
        for path, pos, quat in self._body_poses(qpos):
            cols = (rr.Transform3D.columns(quaternion=to_xyzw(quat)) if pos is None else
                    rr.Transform3D.columns(translation=pos, quaternion=to_xyzw(quat)))
            self.rec.send_columns(path, indexes=index, columns=cols)
