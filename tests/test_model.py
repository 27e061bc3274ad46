"""The shipped MJCF models: what models_xml/satellite.xml must contain (paper 000, thesis Table 1)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mjatt.models import load_model
from mjatt.resources import models_dir
from mjatt.vehicles.satellite.adapter import DISTURBANCES, WHEELS, SatelliteAdapter

I_S = 0.7259e-4  # wheel spin inertia, thesis Table 1 [kg m^2]
J_THESIS = np.diag([50.0, 75.0, 100.0])  # thesis Table 1 [kg m^2]
TAU_W = 0.1  # wheel time constant [s]


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return load_model("satellite")


def _id(m, kind, name):
    i = mujoco.mj_name2id(m, kind, name)
    assert i >= 0, f"no {kind} named {name!r}"
    return i


# ---- every shipped model ---------------------------------------------------------------------------

@pytest.mark.parametrize("path", sorted(models_dir().glob("*.xml")), ids=lambda p: p.name)
def test_every_model_compiles_and_steps(path):
    """Every shipped MJCF compiles and takes 100 steps without NaN or MuJoCo warnings."""
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    if m.nkey:
        mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_step(m, d, 100)
    for name in ("qpos", "qvel", "act", "qacc", "sensordata"):
        assert np.all(np.isfinite(getattr(d, name))), f"{path.name}: non-finite {name}"
    assert all(w.number == 0 for w in d.warning), f"{path.name}: MuJoCo warnings {list(d.warning)}"


def test_there_is_a_satellite_model():
    """The satellite model is among the shipped files the loop above covers."""
    assert (models_dir() / "satellite.xml").is_file()


# ---- satellite: structure --------------------------------------------------------------------------

def test_options_rk4_1ms_zero_gravity(model):
    """The plant is integrated with RK4 at h = 1 ms, with no gravity."""
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert model.opt.timestep == pytest.approx(1e-3, abs=0)
    assert np.all(model.opt.gravity == 0.0)


def test_bus_has_free_joint(model):
    """Body 'bus' floats on a free joint and is a child of the world."""
    bus = _id(model, mujoco.mjtObj.mjOBJ_BODY, "bus")
    assert model.body_parentid[bus] == 0
    assert model.body_jntnum[bus] == 1
    assert model.jnt_type[model.body_jntadr[bus]] == mujoco.mjtJoint.mjJNT_FREE


@pytest.mark.parametrize("k, name", list(enumerate(WHEELS)))
def test_wheel_joint_along_bus_axis(model, k, name):
    """Wheel joint i is an ideal hinge about bus axis e_i on a child body of the bus."""
    bus = _id(model, mujoco.mjtObj.mjOBJ_BODY, "bus")
    j = _id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
    b = model.jnt_bodyid[j]
    assert model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
    assert model.body_parentid[b] == bus
    np.testing.assert_array_equal(model.body_quat[b], [1, 0, 0, 0])  # joint axis is in the bus frame
    np.testing.assert_allclose(model.jnt_axis[j], np.eye(3)[k], atol=1e-15)
    assert model.dof_damping[model.jnt_dofadr[j]] == 0.0
    assert model.dof_armature[model.jnt_dofadr[j]] == 0.0
    assert model.dof_frictionloss[model.jnt_dofadr[j]] == 0.0


@pytest.mark.parametrize("k, name", list(enumerate(WHEELS)))
def test_wheel_inertia_and_com(model, k, name):
    """Wheel i has spin inertia I_s = 0.7259e-4 about its axis, I_s/2 transverse, CoM at the bus origin."""
    b = model.jnt_bodyid[_id(model, mujoco.mjtObj.mjOBJ_JOINT, name)]
    expected = np.full(3, I_S / 2)
    expected[k] = I_S
    np.testing.assert_allclose(model.body_inertia[b], expected, rtol=1e-12)
    np.testing.assert_array_equal(model.body_iquat[b], [1, 0, 0, 0])
    np.testing.assert_array_equal(model.body_pos[b] + model.body_ipos[b], np.zeros(3))


def test_adapter_spin_inertia(model):
    """The adapter reads I_s = 0.7259e-4 for each wheel."""
    np.testing.assert_allclose(SatelliteAdapter(model).spin_inertia, np.full(3, I_S), rtol=1e-12)


def test_inertia_is_thesis_J(model):
    """J (bus + wheel transverse inertia, without spin inertia) = diag(50, 75, 100) to 1e-9."""
    J = SatelliteAdapter(model).inertia()
    np.testing.assert_allclose(J, J_THESIS, rtol=0, atol=1e-9)


def test_system_com_at_bus_origin(model):
    """All centres of mass sit at the bus origin (eq 11 takes the bus origin as the system CoM)."""
    d = mujoco.MjData(model)
    mujoco.mj_forward(model, d)
    bus = _id(model, mujoco.mjtObj.mjOBJ_BODY, "bus")
    np.testing.assert_allclose(d.subtree_com[bus], np.zeros(3), atol=1e-15)


@pytest.mark.parametrize("name", WHEELS)
def test_wheel_actuator_is_lagged_torque(model, name):
    """Wheel actuator: joint torque through a first-order lag τ_w = 0.1 s ('filter': RK4-integrated
    under the RK4 integrator, see tests/test_physics.py), ctrlrange ±1 N m."""
    a = _id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
    assert model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
    assert model.actuator_trnid[a, 0] == _id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
    np.testing.assert_array_equal(model.actuator_gear[a], [1, 0, 0, 0, 0, 0])
    assert model.actuator_dyntype[a] == mujoco.mjtDyn.mjDYN_FILTER
    assert model.actuator_dynprm[a, 0] == TAU_W
    assert model.actuator_gaintype[a] == mujoco.mjtGain.mjGAIN_FIXED
    assert model.actuator_gainprm[a, 0] == 1.0
    assert model.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_NONE
    assert model.actuator_ctrllimited[a]
    np.testing.assert_array_equal(model.actuator_ctrlrange[a], [-1.0, 1.0])
    assert model.actuator_actnum[a] == 1


@pytest.mark.parametrize("k, name", list(enumerate(DISTURBANCES)))
def test_disturbance_actuator_is_body_torque(model, k, name):
    """Disturbance actuator k: unlimited, lag-free torque about bus axis k through site 'imu'."""
    a = _id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
    site = _id(model, mujoco.mjtObj.mjOBJ_SITE, "imu")
    assert model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_SITE
    assert model.actuator_trnid[a, 0] == site
    assert model.site_bodyid[site] == _id(model, mujoco.mjtObj.mjOBJ_BODY, "bus")
    np.testing.assert_array_equal(model.site_quat[site], [1, 0, 0, 0])  # site frame = bus frame
    gear = np.zeros(6)
    gear[3 + k] = 1.0
    np.testing.assert_array_equal(model.actuator_gear[a], gear)
    assert model.actuator_dyntype[a] == mujoco.mjtDyn.mjDYN_NONE
    assert not model.actuator_ctrllimited[a]


@pytest.mark.parametrize(
    "name, kind",
    [
        ("bus_gyro", mujoco.mjtSensor.mjSENS_GYRO),
        ("bus_quat", mujoco.mjtSensor.mjSENS_FRAMEQUAT),
        ("wheel_x_speed", mujoco.mjtSensor.mjSENS_JOINTVEL),
        ("wheel_y_speed", mujoco.mjtSensor.mjSENS_JOINTVEL),
        ("wheel_z_speed", mujoco.mjtSensor.mjSENS_JOINTVEL),
        ("angmom", mujoco.mjtSensor.mjSENS_SUBTREEANGMOM),
    ],
)
def test_sensor_exists(model, name, kind):
    """The named sensor exists with the expected type."""
    s = _id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)
    assert model.sensor_type[s] == kind


def test_adapter_accepts_model(model):
    """SatelliteAdapter finds everything it needs in the shipped model."""
    SatelliteAdapter(model)


# ---- satellite: the thesis keyframe ----------------------------------------------------------------

def test_thesis_keyframe(model):
    """Keyframe 'thesis': q = (0.5, 0.5, 0.5, 0.5), ω = (0.02, −0.07, 0.05) rad/s, h_w = 0, at rest."""
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, _id(model, mujoco.mjtObj.mjOBJ_KEY, "thesis"))
    mujoco.mj_forward(model, d)
    ad = SatelliteAdapter(model)
    np.testing.assert_array_equal(ad.quat(d), [0.5, 0.5, 0.5, 0.5])
    np.testing.assert_array_equal(ad.omega(d), [0.02, -0.07, 0.05])
    np.testing.assert_allclose(ad.wheel_momentum(d), np.zeros(3), atol=1e-20)
    np.testing.assert_array_equal(d.act, np.zeros(model.na))
    np.testing.assert_array_equal(d.qpos[:3], np.zeros(3))
    np.testing.assert_array_equal(d.qvel[:3], np.zeros(3))
    # the sensors read the same state
    np.testing.assert_allclose(d.sensor("bus_gyro").data, ad.omega(d), atol=1e-15)
    np.testing.assert_allclose(d.sensor("bus_quat").data, ad.quat(d), atol=1e-15)
    np.testing.assert_allclose(
        [d.sensor(f"{w}_speed").data[0] for w in WHEELS], ad.wheel_speed(d), atol=1e-15)
    # with h_w = 0 the total momentum is the bus's, R J ω in the world frame
    R = d.xmat[ad.bus].reshape(3, 3)
    np.testing.assert_allclose(d.sensor("angmom").data, R @ J_THESIS @ ad.omega(d), atol=1e-12)
