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

from collections import defaultdict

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
