"""Paper 001's Crazyflie 2.0, as printed (Table II, eq 4, eq 22–24): the vehicle's physical constants and
the gain the paper published for it.  Pure numpy.

``models_xml/crazyflie.xml`` compiles to exactly these values (tests/test_published_constants.py); the
adapter recognises that model by them (:func:`mjatt.vehicles.crazyflie.geometry.published_constants`) and
only then hands the laws :data:`LAW_CONSTANTS` and :data:`PUBLISHED_K`.  Any other model flies with what its
compiled MJCF says.
"""

from __future__ import annotations

import numpy as np

__all__ = ["MASS", "INERTIA", "INERTIA_PRODUCTS", "ARM_LENGTH", "ARM", "KF", "KAPPA", "T_ROT", "OMEGA_MAX",
           "OMEGA_MIN", "U1_RANGE", "TORQUE_MAX", "GRAVITY", "HOVER_THRUST", "THRUST_MAX", "PUBLISHED_K",
           "PUBLISHED_POLES", "LAW_CONSTANTS", "paper_vehicle"]

# ---- Table II ---------------------------------------------------------------------------------------
MASS = 0.028                                       #: m [kg]
INERTIA = (16.571710e-6, 16.655602e-6, 29.261652e-6)  #: I_x, I_y, I_z [kg m²] (diagonal form)
INERTIA_PRODUCTS = (0.830806e-6, 0.718277e-6, 1.800197e-6)  #: identified I_xy, I_xz, I_yz [kg m²] (option)
ARM_LENGTH = 0.065                                 #: l [m], adjacent-rotor spacing
ARM = 0.046                                        #: a = l/√2 rounded as the paper does: eq 4's moment arm [m]
KF = 1.61e-8                                       #: K_F [N s²]: f = K_F Ω²
KAPPA = 0.006                                      #: κ [m]: τ_i = κ f_i
T_ROT = 0.05                                       #: rotor time constant [s] (eq 6)
OMEGA_MAX = 3050.0                                 #: [rad/s]
OMEGA_MIN = 0.0                                    #: [rad/s]
U1_RANGE = (0.07, 0.71)                            #: total-thrust clip [N]
TORQUE_MAX = 1e-3                                  #: |U2..U4| clip [N m]
GRAVITY = 9.81                                     #: [m/s²]
HOVER_THRUST = MASS * GRAVITY / 4.0                #: m g / 4 = 0.06867 N per rotor
THRUST_MAX = KF * OMEGA_MAX ** 2                   #: K_F Ω_max² = 0.14977 N per rotor

#: Published LQR gain, eq 22–24 verbatim (rows: rotors 1–4; columns: x y z ẋ ẏ ż φ θ ψ φ̇ θ̇ ψ̇).
PUBLISHED_K = np.array([
    [-0.0157, 0.0158, 0.0223, -0.0090, 0.0091, 0.0177, -0.0259, -0.0254, -0.0220, -0.0027, -0.0025, -0.0080],
    [0.0157, 0.0155, 0.0223, 0.0089, 0.0086, 0.0177, -0.0230, 0.0249, 0.0224, -0.0017, 0.0024, 0.0077],
    [0.0156, -0.0155, 0.0223, 0.0088, -0.0087, 0.0177, 0.0234, 0.0242, -0.0226, 0.0018, 0.0021, -0.0076],
    [-0.0156, -0.0158, 0.0223, -0.0087, -0.0090, 0.0177, 0.0254, -0.0237, 0.0222, 0.0026, -0.0020, 0.0079],
])
PUBLISHED_K.setflags(write=False)
#: closed-loop poles of PUBLISHED_K on the hover linearisation (computed from paper 001's K, 2 decimals)
PUBLISHED_POLES = (-10.37 + 7.92j, -10.37 - 7.92j, -9.78 + 8.68j, -9.78 - 8.68j, -3.25 + 2.84j, -3.25 - 2.84j,
                   -2.21 + 2.24j, -2.21 - 2.24j, -2.21 + 2.24j, -2.21 - 2.24j, -1.26 + 1.26j, -1.26 - 1.26j)

#: the quadrotor laws' vehicle parameters on paper 001's vehicle (Table II; names of the laws' PARAMS)
LAW_CONSTANTS = {"mass": MASS, "inertia": INERTIA, "arm": ARM, "kappa": KAPPA, "kf": KF, "omega_min": OMEGA_MIN,
                 "omega_max": OMEGA_MAX, "gravity": GRAVITY, "u1_range": U1_RANGE, "torque_max": TORQUE_MAX}


def paper_vehicle():
    """The paper's vehicle as a :class:`mjatt.multirotor.MultirotorModel` (what the compiled shipped model
    gives; for laws built without a model, e.g. in studies and tests)."""
    from mjatt.controllers.quadrotor import mixer_matrix
    from mjatt.multirotor import MultirotorModel

    return MultirotorModel(mass=MASS, inertia=np.diag(INERTIA), allocation=mixer_matrix(ARM, KAPPA),
                           ctrl_range=np.array([[0.0, 0.14977]] * 4), gravity=GRAVITY,
                           names=("rotor1", "rotor2", "rotor3", "rotor4"),
                           published={"constants": dict(LAW_CONSTANTS), "K": PUBLISHED_K})
