"""The 3-D view is data too: a recording read back with rerun.chunk.RrdReader, its nested entity transforms
composed, equals MuJoCo's forward kinematics (d.xpos / d.xquat, d.geom_xpos / d.geom_xmat) at every
sample, for every vehicle; and a capsule's logged geometry spans MuJoCo's centred segment.

The logged transforms are composed here with scipy's rotations from Rerun's xyzw quaternions (nothing of
mjatt.rotations), so a w-first quaternion left at the logging boundary, a wrong hinge composition or a
missing offset fails.  Rerun stores transforms in float32: the tolerances are that precision (a rotation
matrix to 1e-6, a position to 1e-6 relative), orders below what any of those errors gives (O(1)).

The quaternion mutation "xyzw left as wxyz" was tried: every body rotation then differs by O(1) and
``test_logged_body_transforms_equal_mujoco_xpos_xquat`` fails for every vehicle."""

from __future__ import annotations

import sys
from collections import defaultdict
from pathlib import Path

import mujoco
import numpy as np
import pytest
import rerun as rr
from scipy.spatial.transform import Rotation

from mjatt import visuals
from mjatt.runner import prepare_plant, simulate
from mjatt.scenario import load_scenario

ROT_TOL = 1e-6
POS_RTOL, POS_ATOL = 1e-6, 1e-6
CASES = {"satellite": ("satellite-pd", 0.5), "crazyflie": ("crazyflie-pd-square", 0.5),
         "winged_cone": ("hypersonic-ippdsc-platform", 0.1)}


def _rows(column) -> list:
    out = []
    for v in column.to_pylist():
        while isinstance(v, list) and len(v) == 1 and isinstance(v[0], list):
            v = v[0]
        out.append(v)
    return out


def _read(path):
    """entity → {"static": {component: value}, "temporal": {component: [values by sim_time]}, "t": [ns]}."""
    ents = defaultdict(lambda: {"static": {}, "temporal": defaultdict(list), "t": []})
    for ch in rr.chunk.RrdReader(str(path)).stream().to_chunks():
        ent = str(ch.entity_path)
        if not ent.startswith("/world"):
            continue
        batch = ch.to_record_batch()
        cols = {f.name: batch.column(i) for i, f in enumerate(batch.schema)}
        if "sim_time" in cols:
            t = cols["sim_time"].cast("int64").to_numpy()
            order = np.argsort(t, kind="stable")
            ents[ent]["t"].extend(t[order].tolist())
            for k, c in cols.items():
                if not k.startswith("rerun.") and k != "sim_time":
                    vals = _rows(c)
                    ents[ent]["temporal"][k].extend(vals[i] for i in order)
        else:
            for k, c in cols.items():
                if not k.startswith("rerun."):
                    ents[ent]["static"][k] = _rows(c)[-1]
    return ents


def _local(ent: dict, k: int):
    """(R, t) of an entity's own transform (parent ← child) at sample k: temporal where logged, else static."""
    def comp(name):
        tmp = ent["temporal"].get(f"Transform3D:{name}")
        if tmp:
            return tmp[k]
        return ent["static"].get(f"Transform3D:{name}")

    q, t = comp("quaternion"), comp("translation")
    R = np.eye(3) if q is None else Rotation.from_quat(q).as_matrix()   # scipy: xyzw, Rerun's order
    return R, np.zeros(3) if t is None else np.asarray(t, float)


def _world(ents, path: str, k: int):
    R, t = np.eye(3), np.zeros(3)
    parts = path.strip("/").split("/")
    for i in range(1, len(parts) + 1):
        p = "/" + "/".join(parts[:i])
        if p in ents:
            Rl, tl = _local(ents[p], k)
            R, t = R @ Rl, R @ tl + t
    return R, t


@pytest.fixture(scope="module", params=list(CASES))
def recorded(request, tmp_path_factory):
    name, duration = CASES[request.param]
    sc = load_scenario(name, overrides=[f"duration={duration}"])
    seen = []
    original = visuals.BodyVisuals.write

    def spy(self, index, qpos):
        seen.append((self, np.array(qpos, copy=True)))
        return original(self, index, qpos)

    mp = pytest.MonkeyPatch()
    mp.setattr(visuals.BodyVisuals, "write", spy)
    out = tmp_path_factory.mktemp(request.param) / "run.rrd"
    try:
        result = simulate(sc, out=str(out), progress=False)
    finally:
        mp.undo()
    assert result.status == "completed" and seen
    vis = seen[0][0]
    qpos = np.concatenate([q for _, q in seen])
    model, _adapter = prepare_plant(sc)
    return request.param, sc, result, vis, qpos, model, _read(out)


def test_logged_body_transforms_equal_mujoco_xpos_xquat(recorded):
    vehicle, sc, result, vis, qpos, model, ents = recorded
    d = mujoco.MjData(model)
    n = len(qpos)
    for b, path in vis._bodies:
        assert len(ents[path]["t"]) == n, (path, len(ents[path]["t"]), n)
    for k in range(0, n, max(1, n // 25)):
        d.qpos[:] = qpos[k]
        mujoco.mj_kinematics(model, d)
        for b, path in vis._bodies:
            R, t = _world(ents, path, k)
            np.testing.assert_allclose(t, d.xpos[b], rtol=POS_RTOL, atol=POS_ATOL, err_msg=f"{path} xpos at sample {k}")
            np.testing.assert_allclose(R, d.xmat[b].reshape(3, 3), rtol=0, atol=ROT_TOL,
                                       err_msg=f"{path} xquat at sample {k}")


def test_logged_root_pose_is_the_recorded_state(recorded):
    """The root entity's pose at each sample is the run's own state signal (no offset in time)."""
    vehicle, sc, result, vis, qpos, model, ents = recorded
    root = vis._bodies[0][1]
    quat_key = "quat"
    if quat_key in result.signals:
        for k in range(0, len(qpos), max(1, len(qpos) // 10)):
            R, _t = _world(ents, root, k)
            q = result.signals[quat_key][k]   # w-first
            np.testing.assert_allclose(R, Rotation.from_quat([q[1], q[2], q[3], q[0]]).as_matrix(), atol=ROT_TOL)


def test_logged_geoms_equal_mujoco_geom_poses_and_capsules_span_the_centred_segment(recorded):
    vehicle, sc, result, vis, qpos, model, ents = recorded
    d = mujoco.MjData(model)
    k = len(qpos) - 1
    d.qpos[:] = qpos[k]
    mujoco.mj_kinematics(model, d)
    checked_capsules = 0
    for b, path in vis._bodies:
        for g in range(model.body_geomadr[b], model.body_geomadr[b] + model.body_geomnum[b]):
            gname = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"
            gpath = f"{path}/geom/{gname}"
            if gpath not in ents:
                continue
            R, t = _world(ents, gpath, k)
            np.testing.assert_allclose(t, d.geom_xpos[g], rtol=POS_RTOL, atol=POS_ATOL, err_msg=gpath)
            np.testing.assert_allclose(R, d.geom_xmat[g].reshape(3, 3), atol=ROT_TOL, err_msg=gpath)
            if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE:
                st = ents[gpath]["static"]
                length = float(np.ravel(st["Capsules3D:lengths"])[0])
                offset = np.asarray(st.get("Capsules3D:translations", [0.0, 0.0, 0.0]), float).ravel()[:3]
                ends = [R @ (offset + [0.0, 0.0, s]) + t for s in (0.0, length)]
                half = model.geom_size[g][1]
                axis = d.geom_xmat[g].reshape(3, 3)[:, 2]
                mj_ends = [d.geom_xpos[g] - half * axis, d.geom_xpos[g] + half * axis]
                np.testing.assert_allclose(ends, mj_ends, rtol=POS_RTOL, atol=POS_ATOL, err_msg=f"{gpath}: capsule segment")
                checked_capsules += 1
    if vehicle == "crazyflie":
        assert checked_capsules >= 1   # the arms


# ---- mesh geoms ------------------------------------------------------------------------------------
# Models of our own with inline mesh assets (tests/meshed_models.py): the vertices sit away from the mesh
# origin, so MuJoCo's compiler re-centres and re-orients them and folds that into the geom pose.  The
# logged triangles, carried through the logged transforms, must land on (a) MuJoCo's world-frame mesh
# vertices, geom_xpos + geom_xmat · mesh_vert, and (b) the vertices as the MJCF declares them, placed by
# the declared body and geom poses (scipy, nothing of MuJoCo's compiled frames).  Logging the compiled
# vertices without the geom pose, or the declared ones with it, moves them by O(0.1 m): both fail.

sys.path.insert(0, str(Path(__file__).resolve().parent))
import meshed_models  # noqa: E402


def _mesh_corners(model, g):
    """MuJoCo's own: the world positions of the corners of mesh geom g, face by face (d from the caller)."""
    mesh = model.geom_dataid[g]
    v0, f0, nf = model.mesh_vertadr[mesh], model.mesh_faceadr[mesh], model.mesh_facenum[mesh]
    return model.mesh_vert[v0 + model.mesh_face[f0:f0 + nf]].reshape(-1, 3)


@pytest.fixture(scope="module")
def probe(tmp_path_factory):
    """The probe model's bodies logged by BodyVisuals at a few poses (free-joint pose and hinge angle)."""
    model = mujoco.MjModel.from_xml_string(meshed_models.PROBE_XML)
    path = tmp_path_factory.mktemp("probe") / "probe.rrd"
    rec = rr.RecordingStream("probe", recording_id="probe")
    rec.save(str(path))
    vis = visuals.BodyVisuals(rec, model, "probe", "probe")
    rng = np.random.default_rng(3)
    qpos = np.tile(model.qpos0, (4, 1))
    for k in range(len(qpos)):
        q = rng.normal(size=4)
        qpos[k, :7] = np.r_[rng.normal(size=3), q / np.linalg.norm(q)]
        qpos[k, 7] = rng.uniform(-3, 3)
    vis.write([rr.TimeColumn("sim_time", duration=(np.arange(len(qpos)) * 10**7).astype("timedelta64[ns]"))], qpos)
    rec.flush()
    rec.disconnect()
    return model, vis, qpos, _read(path)


def _declared_world(model, d, gname: str, verts, faces, body_pos=None, geom_pos=(0, 0, 0), geom_euler=(0, 0, 0)):
    """World corners of a mesh geom from what the MJCF declares: the body's world pose (MuJoCo's d.xpos /
    d.xmat of its body), the geom's declared pos/euler (MuJoCo's default xyz intrinsic Euler) and the
    declared vertices and faces."""
    b = model.geom_bodyid[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, gname)]
    R_geom = Rotation.from_euler("XYZ", geom_euler).as_matrix()
    local = np.asarray(geom_pos) + verts[faces].reshape(-1, 3) @ R_geom.T
    return d.xpos[b] + local @ d.xmat[b].reshape(3, 3).T


def test_mesh_geoms_are_logged_in_their_frame_and_land_on_mujocos_world_vertices(probe):
    model, vis, qpos, ents = probe
    d = mujoco.MjData(model)
    meshes = [g for g in range(model.ngeom) if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH]
    assert len(meshes) == 3
    assert np.abs(model.mesh_pos).max() > 0.05  # the compiler did move the frames: the test can tell
    M = meshed_models
    declared = {"hull": (M.BOX_VERTICES, M.BOX_FACES, (0.05, 0.02, -0.01), (0.3, -0.2, 0.5)),
                "painted": (M.TET_VERTICES, M.TET_FACES, (-0.2, 0, 0), (0, 0, 0)),
                "tip": (M.TET_VERTICES, M.TET_FACES, (0, 0, 0), (0, 0, 0))}
    for k in range(len(qpos)):
        d.qpos[:] = qpos[k]
        mujoco.mj_kinematics(model, d)
        for g in meshes:
            gname = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g)
            gpath = next(f"{p}/geom/{gname}" for b, p in vis._bodies if b == model.geom_bodyid[g])
            st = ents[gpath]["static"]
            R, t = _world(ents, gpath, k)
            logged = np.asarray(st["Mesh3D:vertex_positions"], float).reshape(-1, 3) @ R.T + t
            mj = d.geom_xpos[g] + _mesh_corners(model, g) @ d.geom_xmat[g].reshape(3, 3).T
            np.testing.assert_allclose(logged, mj, atol=POS_ATOL * 10, err_msg=f"{gpath}: vs geom_xpos/xmat·mesh_vert")
            verts, faces, gpos, geuler = declared[gname]
            np.testing.assert_allclose(logged, _declared_world(model, d, gname, verts, faces, geom_pos=gpos, geom_euler=geuler),
                                       atol=POS_ATOL * 10, err_msg=f"{gpath}: vs the declared vertices")
            # flat normals, outward (the meshes are convex): each corner's normal points away from the centre
            normals = np.asarray(st["Mesh3D:vertex_normals"], float).reshape(-1, 3) @ R.T
            np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-6)
            assert np.all(np.einsum("ij,ij->i", logged - logged.mean(axis=0), normals) > 0), gpath


def test_mesh_colours_follow_mujoco_and_hidden_groups_are_not_drawn(probe):
    """MuJoCo's setMaterial: a geom's own rgba, or its material's where the geom's is the default
    (0.5 0.5 0.5 1); group 3 (collision shapes in menagerie models) is hidden by MuJoCo's viewer."""
    model, vis, qpos, ents = probe
    colors = {p.rsplit("/", 1)[1]: e["static"].get("Mesh3D:albedo_factor") for p, e in ents.items() if "/geom/" in p}
    def rgba32(rgba):
        r, g, b, a = (round(255 * c) for c in rgba)
        return (r << 24) | (g << 16) | (b << 8) | a
    assert np.ravel(colors["hull"])[0] == rgba32([0.8, 0.3, 0.2, 1])
    assert np.ravel(colors["painted"])[0] == rgba32([0.1, 0.7, 0.3, 1])   # the material's
    assert np.ravel(colors["tip"])[0] == rgba32([0.5, 0.5, 0.5, 1])       # MuJoCo's default grey
    assert not any(k.startswith("Boxes3D") for p, e in ents.items() if p.endswith("/collision") for k in e["static"])


def test_a_meshed_vehicle_flies_as_the_shipped_one_and_reads_as_intact(tmp_path):
    """The shipped Crazyflie with a canopy mesh: the mesh is drawn once (static), the run's metrics equal the
    shipped model's (the mesh is visual only) and `mjatt inspect` reads the recording as intact."""
    from mjatt.inspect import read_recording

    model_file = meshed_models.meshed_crazyflie(tmp_path / "cf_canopy.xml")
    runs = {}
    for label, extra in (("shipped", []), ("meshed", [f'model="{model_file}"'])):
        out = tmp_path / f"{label}.rrd"
        runs[label] = (simulate(load_scenario("crazyflie-pd-hover", overrides=["duration=0.2", *extra]), out=str(out),
                                progress=False), out)
    assert runs["meshed"][0].metrics == runs["shipped"][0].metrics
    rec = read_recording(runs["meshed"][1])
    assert rec.integrity == "intact"
    canopy = [c for c in rr.chunk.RrdReader(str(runs["meshed"][1])).stream().to_chunks()
              if str(c.entity_path) == "/world/crazyflie/geom/canopy"]
    mesh_chunks = [c for c in canopy if "Mesh3D:vertex_positions" in c.to_record_batch().schema.names]
    assert len(mesh_chunks) == 1 and "sim_time" not in mesh_chunks[0].to_record_batch().schema.names
    verts, faces = meshed_models.canopy()
    n = np.asarray(mesh_chunks[0].to_record_batch().column("Mesh3D:vertex_positions").to_pylist()[0]).reshape(-1, 3)
    assert len(n) == 3 * len(faces)
