"""The 3-D part of a recording: a vehicle's MuJoCo bodies as nested Rerun entities below
``/world/<vehicle>``, its geoms as static shapes, and the body poses as columns; and what is drawn
beside them (:class:`Overlays`: body axes, target attitude, flown path, velocity, labels).

A child body's offset from its parent never changes, so it is logged once (static); rotations of hinged
bodies (the satellite's wheels, the rotors) and the root's free-joint pose are logged per sample.
Quaternions are w-first here and converted to Rerun's xyzw at this boundary only.

What is drawn is what MuJoCo's own viewer draws by default: the geoms of the groups its default
``mjvOption.geomgroup`` shows (0–2; menagerie models put collision shapes in group 3), coloured as
MuJoCo colours them (the geom's rgba, or its material's where the geom's rgba is MuJoCo's default).
A mesh geom is drawn from the compiled model's vertex and face arrays (:func:`mesh_triangles`).
"""

from __future__ import annotations

import mujoco
import numpy as np
import rerun as rr

from mjatt.rotations import qmul, to_xyzw

__all__ = ["BodyVisuals", "Overlays", "geom_color", "mesh_triangles", "rest_extent", "subtree"]

#: the geom groups MuJoCo's viewer shows unless told otherwise (1, 1, 1, 0, 0, 0)
_SHOWN_GROUPS = np.flatnonzero(mujoco.MjvOption().geomgroup)
_DEFAULT_RGBA = np.array([0.5, 0.5, 0.5, 1.0], dtype=np.float32)  # MuJoCo's rgba when a geom sets none


def geom_color(m: mujoco.MjModel, g: int) -> np.ndarray:
    """The geom's colour as MuJoCo's viewer draws it (RGBA, uint8): its material's rgba when it has a material
    and its own rgba is MuJoCo's default, else its own rgba (MuJoCo's ``setMaterial`` rule)."""
    rgba = m.geom_rgba[g]
    mat = m.geom_matid[g]
    if mat >= 0 and np.array_equal(rgba.astype(np.float32), _DEFAULT_RGBA):
        rgba = m.mat_rgba[mat]
    return (np.clip(rgba, 0, 1) * 255).round().astype(np.uint8)


def mesh_triangles(m: mujoco.MjModel, mesh: int) -> tuple[np.ndarray, np.ndarray]:
    """Mesh ``mesh`` of the compiled model as a triangle list: (3F, 3) vertex positions, three per face in
    face order, and their (3F, 3) normals, each face's own (flat shading: a box mesh keeps its edges).

    The positions are in the mesh's own frame: MuJoCo's compiler moves the vertices so that the frame sits at
    the mesh's centre of volume along its principal axes, and folds that offset into the geom's
    ``geom_pos``/``geom_quat`` — so the geom's pose places them (world = geom_xpos + geom_xmat · v).
    One vertex per face corner costs 3× the shared vertices (24 bytes per corner); it is logged once."""
    v0, f0 = m.mesh_vertadr[mesh], m.mesh_faceadr[mesh]
    verts = m.mesh_vert[v0:v0 + m.mesh_vertnum[mesh]]
    corners = verts[m.mesh_face[f0:f0 + m.mesh_facenum[mesh]]]  # (F, 3 corners, 3)
    normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-30)
    return corners.reshape(-1, 3), np.repeat(normal, 3, axis=0)


def rest_extent(m: mujoco.MjModel, bodies) -> tuple[np.ndarray, float]:
    """World position of the first of ``bodies`` (the root) and the radius [m] about it of the bounding
    spheres of the geoms of ``bodies``, at the model's rest pose (qpos0); 1.0 where they have no geoms."""
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    bodies = list(bodies)
    centre = d.xpos[bodies[0]].copy()
    r = 0.0
    for b in bodies:
        for g in range(m.body_geomadr[b], m.body_geomadr[b] + m.body_geomnum[b]):
            r = max(r, float(np.linalg.norm(d.geom_xpos[g] - centre) + m.geom_rbound[g]))
    return centre, r or 1.0


def subtree(m: mujoco.MjModel, root_body: str) -> list[int]:
    """Ids of ``root_body`` and its descendants, parents before children."""
    root = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, root_body)
    inside = {root}
    for b in range(root + 1, m.nbody):  # MuJoCo orders bodies parent-before-child
        if int(m.body_parentid[b]) in inside:
            inside.add(b)
    return sorted(inside)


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
        order = subtree(m, root_body)
        paths = {order[0]: f"/world/{self.vehicle}"}
        for b in order[1:]:
            paths[b] = f"{paths[int(m.body_parentid[b])]}/{self._body_name(b)}"
        for b in order:
            if b != order[0]:  # a child body's offset from its parent never changes: logged once
                self.rec.log(paths[b], rr.Transform3D(translation=m.body_pos[b]), static=True)
            for g in range(m.body_geomadr[b], m.body_geomadr[b] + m.body_geomnum[b]):
                self._log_geom(paths[b], g)
        return [(b, paths[b]) for b in order]

    def _log_geom(self, body_path: str, g: int) -> None:
        m = self.model
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"
        path = f"{body_path}/geom/{name}"
        if m.geom_group[g] not in _SHOWN_GROUPS:  # hidden in MuJoCo's viewer too (collision shapes)
            return
        color = geom_color(m, g)
        size = m.geom_size[g]
        gtype = m.geom_type[g]
        self.rec.log(path, rr.Transform3D(translation=m.geom_pos[g], quaternion=rr.Quaternion(xyzw=to_xyzw(m.geom_quat[g]))),
                     static=True)
        if gtype == mujoco.mjtGeom.mjGEOM_BOX:
            shape = rr.Boxes3D(half_sizes=[size], colors=[color], fill_mode="solid")
        elif gtype == mujoco.mjtGeom.mjGEOM_CYLINDER:
            shape = rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], colors=[color], fill_mode="solid")
        elif gtype == mujoco.mjtGeom.mjGEOM_CAPSULE:
            # Rerun's capsule starts at its frame and runs along +z; MuJoCo's is centred on the geom frame
            shape = rr.Capsules3D(lengths=[2 * size[1]], radii=[size[0]], colors=[color],
                                  translations=[[0.0, 0.0, -size[1]]])
        elif gtype in (mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_ELLIPSOID):
            half = [size[0]] * 3 if gtype == mujoco.mjtGeom.mjGEOM_SPHERE else size
            shape = rr.Ellipsoids3D(half_sizes=[half], colors=[color], fill_mode="solid")
        elif gtype == mujoco.mjtGeom.mjGEOM_MESH and m.geom_dataid[g] >= 0:
            # no triangle_indices: Rerun reads the positions as a triangle list, three per face
            positions, normals = mesh_triangles(m, int(m.geom_dataid[g]))
            shape = rr.Mesh3D(vertex_positions=positions.astype(np.float32), vertex_normals=normals.astype(np.float32),
                              albedo_factor=color)
        else:  # planes, height fields, SDFs: not drawn (the pose still is)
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

    def root_position(self, qpos: np.ndarray) -> np.ndarray:
        """World position of the root body for the rows of ``qpos`` (its free joint; fixed: its body_pos)."""
        m, root = self.model, self._bodies[0][0]
        for j in range(m.body_jntadr[root], m.body_jntadr[root] + m.body_jntnum[root]):
            if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
                return qpos[:, m.jnt_qposadr[j]:m.jnt_qposadr[j] + 3]
        return np.tile(m.body_pos[root], (len(qpos), 1))

    def extent(self) -> float:
        """Radius [m] of the vehicle's drawing about its root body (at the model's rest pose)."""
        return rest_extent(self.model, [b for b, _ in self._bodies])[1]


_AXES = np.eye(3)
_AXIS_RGB = np.array([[230, 60, 60], [60, 200, 80], [70, 120, 255]], dtype=np.uint8)
_PATH_POINTS = 1500  # segments of a drawn path over the whole run (decimated in time)


class Overlays:
    """What the 3-D views draw besides the bodies of one vehicle (its adapter's ``VIEW_3D``):

    * ``/world/V`` body axes (x red, y green, z blue), always;
    * ``/world/V_target``: the reference attitude as a second, translucent triad (when the run logs
      ``ref_quat``);
    * ``/world/V_path``: the flown path, one segment per row at its time, so a view that shows
      0 … cursor of it draws the path up to now (``path``);
    * ``/world/V_frame``: the vehicle's position without its rotation, carrying the velocity arrow
      (``velocity``, from the positions' differences) and, in a scene, the vehicle's name;
    * ``/trajectory_km/V/{path,now,start}``: the path and the current position in km from the start
      (``centred``).
    """

    def __init__(self, rec, visuals: BodyVisuals, adapter, signals, duration: float, label: bool = False):
        self.rec, self.visuals, self.v = rec, visuals, adapter.name
        spec = getattr(adapter, "VIEW_3D", {})
        self.size = size = visuals.extent()
        self.target = "ref_quat" in signals
        self.path, self.km = bool(spec.get("path")), bool(spec.get("centred"))
        self.velocity, self.label = bool(spec.get("velocity")), label
        self.dt = max(float(duration), 1e-9) / _PATH_POINTS
        self._last = None  # (time bin, position, time) of the last path point, carried across chunks
        self._origin_km = None  # the km view's origin: the first position
        v = self.v
        rec.log(f"/world/{v}", rr.TransformAxes3D(axis_length=1.3 * size), static=True)
        if self.target:
            rec.log(f"/world/{v}_target", rr.Arrows3D(
                vectors=_AXES * 1.6 * size, colors=np.c_[_AXIS_RGB, np.full(3, 90)],
                radii=0.012 * size, labels=["target", "", ""], show_labels=True), static=True)
        if self.path:
            rec.log(f"/world/{v}_path", rr.LineStrips3D.from_fields(
                colors=[[255, 255, 255, 200]], radii=rr.components.Radius.ui_points(1.5)), static=True)
        if label:
            rec.log(f"/world/{v}_frame/label", rr.Points3D([[0.0, 0.0, 1.2 * size]], radii=[0.01 * size],
                                                             labels=[v], show_labels=True), static=True)
        if self.velocity:
            rec.log(f"/world/{v}_frame/velocity", rr.Arrows3D.from_fields(
                colors=[[255, 220, 0]], radii=0.01 * size, labels=["V"], show_labels=True), static=True)
        if self.km:
            rec.log(f"/trajectory_km/{v}/path", rr.LineStrips3D.from_fields(
                colors=[[255, 220, 0]], radii=rr.components.Radius.ui_points(2.0)), static=True)
            rec.log(f"/trajectory_km/{v}/now", rr.Points3D.from_fields(
                colors=[[255, 80, 80]], radii=rr.components.Radius.ui_points(6.0), labels=[v],
                show_labels=True), static=True)

    def write(self, index, times_ns: np.ndarray, signals: dict, qpos: np.ndarray) -> None:
        """Send this chunk's overlay rows (``index``: the chunk's time column)."""
        v = self.v
        pos = self.visuals.root_position(qpos)
        if self.target and "ref_quat" in signals:
            self.rec.send_columns(f"/world/{v}_target", indexes=index, columns=rr.Transform3D.columns(
                translation=pos, quaternion=to_xyzw(signals["ref_quat"])))
        if self.label or self.velocity:
            self.rec.send_columns(f"/world/{v}_frame", indexes=index,
                                  columns=rr.Transform3D.columns(translation=pos))
        if self.km and self._origin_km is None and len(pos):
            self._origin_km = pos[0] * 1e-3
            self.rec.log(f"/trajectory_km/{v}/start", rr.Points3D([[0.0, 0.0, 0.0]], labels=["start"], show_labels=True,
                                                                  radii=rr.components.Radius.ui_points(4.0)), static=True)
        if self.path or self.velocity or self.km:
            self._trail(times_ns, pos)

    def _trail(self, times_ns: np.ndarray, pos: np.ndarray) -> None:
        """Path segments (decimated to ~_PATH_POINTS per run) and, at the same rows, the velocity."""
        t = np.asarray(times_ns, dtype=np.int64) * 1e-9
        bins = np.floor(t / self.dt)
        prev_bin = self._last[0] if self._last is not None else -1.0
        keep = np.flatnonzero(bins > np.maximum.accumulate(np.r_[prev_bin, bins[:-1]]))
        if len(keep) == 0:
            return
        first = (pos[keep[0]], t[keep[0]]) if self._last is None else self._last[1:]
        pts = np.vstack([first[0], pos[keep]])
        ts = np.r_[first[1], t[keep]]
        self._last = (bins[keep[-1]], pos[keep[-1]].copy(), t[keep[-1]])
        index = [rr.TimeColumn("sim_time", duration=np.asarray(times_ns, dtype=np.int64)[keep].astype("timedelta64[ns]"))]
        segments = np.stack([pts[:-1], pts[1:]], axis=1)  # (n, 2, 3): previous point → this one
        ones = np.ones(len(keep), dtype=int)
        v = self.v
        if self.path:
            self.rec.send_columns(f"/world/{v}_path", indexes=index,
                                  columns=rr.LineStrips3D.columns(strips=list(segments)).partition(ones))
        if self.km:
            self.rec.send_columns(f"/trajectory_km/{v}/path", indexes=index,
                                  columns=rr.LineStrips3D.columns(strips=list(segments * 1e-3 - self._origin_km)).partition(ones))
            self.rec.send_columns(f"/trajectory_km/{v}/now", indexes=index,
                                  columns=rr.Points3D.columns(positions=pts[1:] * 1e-3 - self._origin_km).partition(ones))
        if self.velocity:
            dt = np.maximum(np.diff(ts), 1e-12)[:, None]
            vel = np.diff(pts, axis=0) / dt
            if len(vel) and ts[0] == ts[1]:  # the run's first point: no difference yet
                vel[0] = vel[1] if len(vel) > 1 else 0.0
            speed = np.linalg.norm(vel, axis=1, keepdims=True)
            arrows = np.where(speed > 0, vel / np.maximum(speed, 1e-12), 0.0) * 1.6 * self.size
            self.rec.send_columns(f"/world/{v}_frame/velocity", indexes=index,
                                  columns=rr.Arrows3D.columns(vectors=arrows).partition(ones))
