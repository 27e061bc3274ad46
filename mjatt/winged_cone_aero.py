"""Winged-cone aerodynamics, atmosphere and frames (paper 004).

Pure numpy (the hypersonic controllers and the winged-cone vehicle import this neutral module, also known as
:mod:`mjatt.vehicles.winged_cone.aero`; it never imports mujoco).  **Every frame
and sign convention of the hypersonic vehicle is written here, once.**

Frames
------
* **Aerospace body axes (FRD)**: x forward through the nose, y out of the right wing, z down.  The
  aerodynamic angles, the rates (p, q, r), the moments (l, m, n) and the deflections of the paper are
  all in these axes.  α > 0 is nose up (relative wind from below), β > 0 is wind from the right.
* **MuJoCo body frame (FLU)** of ``models_xml/winged_cone.xml``: x forward through the nose, y out of the
  *left* wing, z up through the canopy.  ``v_FRD = T v_FLU`` with ``T = diag(1, −1, −1)`` (its own
  inverse): p = ω_x, q = −ω_y, r = −ω_z of MuJoCo's body-frame angular velocity (free-joint qvel[3:6]).
* **Local level (NED)** and MuJoCo's world (x north, y west, z up): ``v_NED = T v_world`` with the same
  T; the altitude H is world z.  The Earth is flat and non-rotating (as in eq 1), gravity is
  g(H) = g0 (R_e / (R_e + H))² along −z_world.
* **Wind axes**: x_w along the airspeed (no atmospheric wind: airspeed = inertial velocity), z_w in the
  body x–z plane, the lift L along −z_w, the drag D along −x_w, the side force Y along +y_w.
  ``v_body = C_bw(α, β) v_wind`` (:func:`wind_to_body`); the wind axes' attitude in NED is the
  yaw–pitch–roll sequence (χ heading, γ flight-path angle, μ bank): ``R_nw = R_z(χ) R_y(γ) R_x(μ)``,
  so the body attitude is ``R_nb = R_nw C_bwᵀ`` (:func:`attitude_from_flight`).

Aerodynamics
------------
The Keshmiri hypersonic polynomials (:func:`coefficients`, every coefficient of the database in full,
float64, not simplified), arguments ``alpha_deg`` = the polynomials' α argument (see α scale below),
deflections in **degrees**, β in **radians**, rates non-dimensionalised with b/2V, c/2V.  Positive
elevon = trailing edge up (C_Lδ < 0, C_mδ > 0); U = (δe, δa, δr) = (left elevon, right elevon, rudder):
the polynomials' LE = δe, RE = δa, RUD = δr.

* **α scale** (:class:`AeroConfig.alpha_scale`): the polynomials are evaluated at A = scale · α[rad].
  Physical: 180/π (:data:`PHYSICAL`, the default).  The authors' platform feeds 5 · α[rad]
  (:data:`PLATFORM`; a comment there calls it a temporary factor): with the paper's transfer term
  α = 0.14 rad is untrimmable within ±20° in true degrees (δ ≈ −45°) and trims at δ ≈ −6° with 5.
* **Transfer term** (:class:`AeroConfig.transfer`): eq 1 adds + x_cg (D sin α + L cos α) to the pitching
  moment and − x_cg Y to the yawing moment.  ``"site"`` (default): the aerodynamic force acts at a point
  x_cg **ahead** of the centre of mass (the MJCF site ``aero_centre``); r × F then gives exactly eq 1's
  pitch term, and + x_cg F_y in yaw — eq 1's yaw sign is the opposite, which no single point of
  application can give (a pressure centre ahead of the CoM is destabilising in pitch *and* in yaw).
  ``"eq1"``: both of eq 1's terms verbatim (force at the CoM, moments added by hand).  ``"none"``: the
  moments about the CoM are the database's (force at the CoM).
* **Uncertainty** (:class:`Uncertainty`): relative biases and multiplicative time-varying
  disturbances on C_L, C_D, C_Y, the airframe parts of C_l, C_m, C_n, the control effectiveness, ρ and J,
  and an additive external moment, inside a time window.  Table 4 of the paper was not recoverable:
  :data:`SMALL` and :data:`LARGE` are **our reconstruction** (labelled as such).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

__all__ = [
    "MASS", "CHORD", "SPAN", "AREA", "JX", "JY", "JZ", "INERTIA_FRD", "X_CG", "G0", "R_EARTH", "RHO0",
    "SCALE_HEIGHT", "V0", "H0", "GAMMA0", "DELTA_MAX_DEG", "DELTA_MAX", "RATE_LIMIT", "DEG", "T_FLU",
    "PHYSICAL_ALPHA_SCALE", "PLATFORM_ALPHA_SCALE", "TRANSFER_MODES",
    "AeroConfig", "PHYSICAL", "PLATFORM", "PRESETS", "Uncertainty", "NO_UNCERTAINTY", "SMALL", "LARGE",
    "UNCERTAINTY_CASES", "UNCERTAIN_KEYS", "disturbance_wave", "smoothstep",
    "density", "temperature", "speed_of_sound", "mach", "gravity", "dynamic_pressure",
    "coefficients", "coefficient_parts", "PART_NAMES", "control_jacobian", "Coefficients",
    "wind_to_body", "rot_x", "rot_y", "rot_z", "airspeed_angles", "attitude_from_flight", "flight_from_attitude",
    "aero_wrench", "Wrench",
]

# ---- Table 1 -----------------------------------------------------------------------------------------
MASS = 63_500.0            #: m0 [kg]
CHORD = 24.38              #: c, reference aerodynamic chord [m]
SPAN = 18.29               #: b [m]
AREA = 334.73              #: S [m²]
JX = 637_234.0             #: roll inertia [kg m²]
JY = 6_101_181.0           #: pitch inertia [kg m²]
JZ = 6_101_181.0           #: yaw inertia [kg m²]
INERTIA_FRD = (JX, JY, JZ)  #: principal inertia about the FRD axes (= MuJoCo FLU axes: T J T = J)
X_CG = 4.467               #: distance from the pressure centre to the mass centre [m]
G0 = 9.8                   #: [m/s²]
R_EARTH = 6_356_766.0      #: polar Earth radius [m]
RHO0 = 1.226               #: [kg/m³]
SCALE_HEIGHT = 7315.2      #: H0 of ρ = ρ0 exp(−H/H0) [m]
V0 = 4590.0                #: flight speed [m/s]
H0 = 33_000.0              #: flight altitude [m]
GAMMA0 = 0.0               #: flight-path angle [rad]
DELTA_MAX_DEG = 20.0       #: |δ| limit [deg]
DELTA_MAX = math.radians(DELTA_MAX_DEG)  #: |δ| limit [rad]
RATE_LIMIT = 10.0          #: surface rate limit of the source platform's actuator model [rad/s]
DEG = 180.0 / math.pi      #: degrees per radian
T_FLU = np.diag([1.0, -1.0, -1.0])  #: FLU ↔ FRD (and world ↔ NED); its own inverse

PHYSICAL_ALPHA_SCALE = DEG  #: α[rad] → polynomial argument, true degrees
PLATFORM_ALPHA_SCALE = 5.0  #: the authors' platform's factor (α[rad] · 5 fed as "degrees")
TRANSFER_MODES = ("site", "eq1", "none")


@dataclass(frozen=True)
class AeroConfig:
    """How the polynomials are evaluated and where the force acts (see the module docstring).

    alpha_scale: polynomial argument per radian of α (180/π physical, 5 the authors' platform).
    transfer: ``"site"`` (force at x_cg ahead of the CoM), ``"eq1"`` (eq 1's terms by hand) or ``"none"``.
    x_cg: the lever [m].
    offsets: additive (ΔC_L, ΔC_D, ΔC_Y, ΔC_l, ΔC_m, ΔC_n) on the plant's coefficients, at every deflection —
    a deliberate modelling error for the cross-check's tests (``[plant] aero_offsets``; e.g. ΔC_m = +1.92e-3
    is Cma's constant term −2.192e-2 → −2.0e-2).  Zero (the default) leaves every number untouched.
    """

    alpha_scale: float = PHYSICAL_ALPHA_SCALE
    transfer: str = "site"
    x_cg: float = X_CG
    offsets: tuple = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    def __post_init__(self):
        object.__setattr__(self, "offsets", tuple(float(v) for v in self.offsets))
        if len(self.offsets) != 6 or not all(math.isfinite(v) for v in self.offsets):
            raise ValueError(f"offsets = {self.offsets!r}: expected 6 finite numbers (ΔC_L, ΔC_D, ΔC_Y, ΔC_l, ΔC_m, ΔC_n)")
        if self.transfer not in TRANSFER_MODES:
            raise ValueError(f"transfer = {self.transfer!r}: expected one of {', '.join(TRANSFER_MODES)}")
        if not (math.isfinite(self.alpha_scale) and self.alpha_scale > 0):
            raise ValueError(f"alpha_scale = {self.alpha_scale!r}: expected a number > 0")

    @property
    def label(self) -> str:
        scale = ("physical degrees" if abs(self.alpha_scale - DEG) < 1e-9 else
                 "platform factor 5" if self.alpha_scale == PLATFORM_ALPHA_SCALE else f"α × {self.alpha_scale:g}")
        off = "" if not any(self.offsets) else ", coefficient offsets " + " ".join(
            f"Δ{k}={v:+g}" for k, v in zip(("CL", "CD", "CY", "Cl", "Cm", "Cn"), self.offsets) if v)
        return f"{scale}, transfer {self.transfer}{off}"

    @property
    def site_lever(self) -> float:
        """x of the point of application of the force ahead of the CoM [m] (0 unless ``"site"``)."""
        return self.x_cg if self.transfer == "site" else 0.0


PHYSICAL = AeroConfig()                                    #: default: true degrees, force at the site
PLATFORM = AeroConfig(alpha_scale=PLATFORM_ALPHA_SCALE)    #: the authors' platform's α factor 5
PRESETS = {"physical": PHYSICAL, "platform": PLATFORM}


# ---- atmosphere -----------------------------------------------------------------------------------------
def density(H: float) -> float:
    """ρ = ρ0 exp(−H/H0) [kg/m³]."""
    return RHO0 * math.exp(-H / SCALE_HEIGHT)


def temperature(H: float) -> float:
    """T = 216.65 + 0.001 (H − 20000) [K] (the source platform's, above 20 km)."""
    return 216.65 + 0.001 * (H - 20000.0)


def speed_of_sound(H: float) -> float:
    """a = 20.0468 √T [m/s]."""
    return 20.0468 * math.sqrt(temperature(H))


def mach(V: float, H: float) -> float:
    return V / speed_of_sound(H)


def gravity(H: float) -> float:
    """g(H) = g0 (R_e / (R_e + H))² [m/s²]."""
    return G0 * (R_EARTH / (R_EARTH + H)) ** 2


def dynamic_pressure(V: float, H: float) -> float:
    """q̄ = ½ ρ(H) V² [Pa]."""
    return 0.5 * density(H) * V * V


# ---- the polynomials (hypersonic branch, M > 4) ------------------------------------------------------------
def _cl_elevon(A, M, E):
    return (-1.45E-05 + 1.01E-04 * A + 7.10E-06 * M - 4.14E-04 * E - 3.51E-06 * A * E + 4.70E-06 * A * M
            + 8.72E-06 * M * E - 1.70E-07 * A * M * E)


def _cd_elevon(A, M, E):
    AME = A * M * E
    return (4.5548E-04 + 2.5411E-05 * A - 1.1436E-04 * M - 3.6417E-05 * E - 5.3015E-07 * A * M * E
            + 3.2187E-06 * A * A + 3.0140E-06 * M * M + 6.9629E-06 * E * E + 2.1026E-12 * (AME * AME))


def _cy_elevon(A, M, E):
    AME = A * M * E
    return (-1.02E-06 - 1.12E-07 * A + 4.48E-07 * M + 2.27E-07 * E + 4.11E-09 * A * M * E + 2.82E-09 * A * A
            - 2.36E-08 * M * M - 5.04E-08 * E * E + 4.50E-14 * (AME * AME))


def _croll_elevon(A, M, E):
    AME = A * M * E
    return (3.570E-04 - 9.569E-05 * A - 3.598E-05 * M + 1.170E-04 * E + 2.794E-08 * A * M * E + 4.950E-06 * A * A
            + 1.411E-06 * M * M - 1.160E-06 * E * E - 4.641E-11 * (AME * AME))


def _cm_elevon(A, M, E):
    return (-5.67E-05 - 6.59E-05 * A - 1.51E-06 * M + 2.89E-04 * E + 4.48E-06 * A * E - 4.46E-06 * A * M
            - 5.87E-06 * M * E + 9.72E-08 * A * M * E)


def _cn_elevon(A, M, E):
    AME = A * M * E
    return (2.10E-04 + 1.83E-05 * A - 3.56E-05 * M - 1.30E-05 * E - 8.93E-08 * A * M * E - 6.39E-07 * A * A
            + 8.16E-07 * M * M + 1.97E-06 * E * E + 1.41E-11 * (AME * AME))


#: the names of :func:`coefficient_parts`'s polynomials, in the order :func:`_parts` returns them
PART_NAMES = ("CLa", "CL_RE", "CL_LE", "CDa", "CD_RE", "CD_LE", "CD_RUD", "CYb", "CY_RE", "CY_LE", "CY_RUD", "Clb",
              "Cl_RE", "Cl_LE", "Cl_RUD", "Clp", "Clr", "Cma", "Cm_RE", "Cm_LE", "Cm_RUD", "Cmq", "Cnb", "Cn_RE",
              "Cn_LE", "Cn_RUD", "Cnp", "Cnr")


def coefficient_parts(alpha_deg: float, M: float, le_deg: float = 0.0, re_deg: float = 0.0,
                      rud_deg: float = 0.0) -> dict[str, float]:
    """Every named polynomial of the database at (A, M, LE, RE, RUD): CLa, CL_RE, CL_LE, CDa, …, Cnr.

    CYb, Clb, Cnb are per radian of β; the *_LE entries of CY, Cl, Cn carry the database's leading minus.
    """
    return dict(zip(PART_NAMES, _parts(float(alpha_deg), float(M), le_deg, re_deg, float(rud_deg))))


def _parts(A, M, le, re, R):
    """The polynomials of :data:`PART_NAMES` at A, M (floats), LE, RE, RUD = R [deg], as a tuple.

    Plain scalar arithmetic only (no numpy, no dict): :mod:`mjatt.vehicles.winged_cone.compiled` compiles
    this very function (and the ``_*_elevon`` helpers) with numba, so both backends share one source.
    """
    # integer powers as products, never pow(): IEEE multiplication is the same bits on every CPU and C
    # library (glibc picks its pow by CPU feature), in Python and compiled alike, and ~3x faster compiled
    A2, M2, R2 = A * A, M * M, R * R
    A3, A4, M3, M4, R4 = A2 * A, A2 * A2, M2 * M, M2 * M2, R2 * R2
    A5, A6, M5, M6, R5, R6 = A4 * A, A3 * A3, M4 * M, M3 * M3, R4 * R, R4 * R2
    A7, M7, R7 = A6 * A, M6 * M, R6 * R
    AM = A * M
    AM2 = AM * AM
    AM3, AM4 = AM2 * AM, AM2 * AM2
    AM5 = AM4 * AM
    A_M2, A2_M, A2_M2, AMR = A * M2, A2 * M, A2 * M2, AM * R
    CLa = (-8.19E-02 + 4.70E-02 * M + 1.86E-02 * A - 4.73E-04 * AM - 9.19E-03 * M2 - 1.52E-04 * A2
                + 5.99E-07 * AM2 + 7.74E-04 * M3 + 4.08E-06 * A3 - 2.93E-05 * M4 - 3.91E-07 * A4
                + 4.12E-07 * M5 + 1.30E-08 * A5)
    CL_RE = _cl_elevon(A, M, re)
    CL_LE = _cl_elevon(A, M, le)
    CDa = (8.717E-02 - 3.307E-02 * M + 3.179E-03 * A - 1.250E-04 * AM + 5.036E-03 * M2 - 1.100E-03 * A2
                + 1.405E-07 * AM2 - 3.658E-04 * M3 + 3.175E-04 * A3 + 1.274E-05 * M4 - 2.985E-05 * A4
                - 1.705E-07 * M5 + 9.766E-07 * A5)
    CD_RE = _cd_elevon(A, M, re)
    CD_LE = _cd_elevon(A, M, le)
    CD_RUD = (7.50E-04 - 2.29E-05 * A - 9.69E-05 * M - 1.83E-06 * R + 9.13E-09 * AM * R + 8.76E-07 * A2
                   + 2.70E-06 * M2 + 1.97E-06 * R2 - 1.77E-11 * (AMR * AMR))
    CYb = (-2.9253E-01 * M + 2.8803E-03 * A - 2.8943E-04 * AM + 5.4822E-02 * M2 + 7.3535E-04 * A2
                - 4.6490E-09 * (A_M2 * A_M2) - 2.0675E-08 * (A2_M * A2_M) + 4.6205E-06 * AM2
                + 2.6144E-11 * (A2_M2 * A2_M2) - 4.3203E-03 * M3 - 3.7405E-04 * A3 + 1.5495E-04 * M4
                + 2.8183E-05 * A4 - 2.0829E-06 * M5 - 5.2083E-07 * A5)
    CY_RE = _cy_elevon(A, M, re)
    CY_LE = -_cy_elevon(A, M, le)
    CY_RUD = (-1.43E-18 + 4.86E-20 * A + 1.86E-19 * M + 3.84E-04 * R - 1.17E-05 * A * R - 1.07E-05 * M * R
                   + 2.60E-07 * AM * R)
    Clb = (-1.402E-01 + 3.326E-02 * M - 7.590E-04 * A + 8.596E-06 * AM - 3.794E-03 * M2 + 2.354E-06 * A2
                - 1.044E-08 * AM2 + 2.219E-04 * M3 - 8.964E-18 * A3 - 6.462E-06 * M4 + 3.803E-19 * A4
                + 7.419E-08 * M5 - 3.353E-21 * A5)
    Cl_RE = _croll_elevon(A, M, re)
    Cl_LE = -_croll_elevon(A, M, le)
    Cl_RUD = (-5.0103E-19 + 6.2723E-20 * A + 2.3418E-20 * M + 1.1441E-04 * R - 2.6824E-06 * A * R
                   - 3.4201E-21 * AM - 3.5496E-06 * M * R + 5.5547E-08 * AM * R)
    Clp = (-2.99E-01 + 7.47E-02 * M + 1.38E-03 * A - 8.78E-05 * AM - 9.13E-03 * M2 - 2.04E-04 * A2
                - 1.52E-07 * AM2 + 5.73E-04 * M3 - 3.86E-05 * A3 - 1.79E-05 * M4 + 4.21E-06 * A4
                + 2.20E-07 * M5 - 1.15E-07 * A5)
    Clr = (3.82E-01 - 1.06E-01 * M + 1.94E-03 * A - 8.15E-05 * AM + 1.45E-02 * M2 - 9.76E-06 * A2
                + 4.49E-08 * AM2 - 1.02E-03 * M3 - 2.70E-07 * A3 + 3.56E-05 * M4 + 3.19E-08 * A4
                - 4.81E-07 * M5 - 1.06E-09 * A5)
    Cma = (-2.192E-02 + 7.739E-03 * M - 2.260E-03 * A + 1.808E-04 * AM - 8.849E-04 * M2 + 2.616E-04 * A2
                - 2.880E-07 * AM2 + 4.617E-05 * M3 - 7.887E-05 * A3 - 1.143E-06 * M4 + 8.288E-06 * A4
                + 1.082E-08 * M5 - 2.789E-07 * A5)
    Cm_RE = _cm_elevon(A, M, re)
    Cm_LE = _cm_elevon(A, M, le)
    Cm_RUD = (-2.79E-05 * A - 5.89E-08 * A2 + 1.58E-03 * M2 + 6.42E-08 * A3 - 6.69E-04 * M3 - 2.10E-08 * A4
                   + 1.05E-04 * M4 + 1.43E-07 * R4 + 3.14E-09 * A5 - 7.74E-06 * M5 - 4.77E-22 * R5
                   - 2.18E-10 * A6 + 2.70E-07 * M6 - 3.38E-10 * R6 + 5.74E-12 * A7
                   - 3.58E-09 * M7 + 2.63E-24 * R7)
    Cmq = (-1.36 + 3.86E-01 * M + 7.85E-04 * A + 1.40E-04 * AM - 5.42E-02 * M2 + 2.36E-03 * A2
                - 1.95E-06 * AM2 + 3.80E-03 * M3 - 1.48E-03 * A3 - 1.30E-04 * M4 + 1.69E-04 * A4
                + 1.71E-06 * M5 - 5.93E-06 * A5)
    Cnb = (6.9980E-04 * A + 5.9115E-02 * M - 7.5250E-05 * AM + 2.5160E-04 * A2 - 1.4824E-02 * M2
                - 2.1924E-07 * AM2 - 1.0777E-04 * A3 + 1.2692E-03 * M3 + 1.0707E-08 * AM3
                + 9.4989E-06 * A4 - 4.7098E-05 * M4 - 5.5472E-11 * AM4 - 2.5953E-07 * A5
                + 6.4284E-07 * M5 + 8.5863E-14 * AM5)
    Cn_RE = _cn_elevon(A, M, re)
    Cn_LE = -_cn_elevon(A, M, le)
    Cn_RUD = (2.85E-18 - 3.59E-19 * A - 1.26E-19 * M - 5.28E-04 * R + 1.39E-05 * A * R + 1.57E-20 * AM
                   + 1.65E-05 * M * R - 3.13E-07 * AM * R)
    Cnp = (3.68E-01 - 9.79E-02 * M + 7.61E-16 * A + 1.24E-02 * M2 - 4.64E-16 * A2 - 8.05E-04 * M3
                + 1.01E-16 * A3 + 2.57E-05 * M4 - 9.18E-18 * A4 - 3.20E-07 * M5 + 2.96E-19 * A5)
    Cnr = (-2.41 + 5.96E-01 * M - 2.74E-03 * A + 2.09E-04 * AM - 7.57E-02 * M2 + 1.15E-03 * A2
                - 6.53E-08 * AM2 + 4.90E-03 * M3 - 3.87E-04 * A3 - 1.57E-04 * M4 + 3.60E-05 * A4
                + 1.96E-06 * M5 - 1.18E-06 * A5)
    return (CLa, CL_RE, CL_LE, CDa, CD_RE, CD_LE, CD_RUD, CYb, CY_RE, CY_LE, CY_RUD, Clb, Cl_RE, Cl_LE, Cl_RUD,
            Clp, Clr, Cma, Cm_RE, Cm_LE, Cm_RUD, Cmq, Cnb, Cn_RE, Cn_LE, Cn_RUD, Cnp, Cnr)



@dataclass(frozen=True, slots=True)
class Coefficients:
    """The six total coefficients (force: wind axes L, D, Y; moments: FRD body axes l, m, n)."""

    CL: float
    CD: float
    CY: float
    Cl: float
    Cm: float
    Cn: float


def coefficients(alpha_deg: float, M: float, beta: float, de_deg: float = 0.0, da_deg: float = 0.0,
                 dr_deg: float = 0.0, p_hat: float = 0.0, q_hat: float = 0.0, r_hat: float = 0.0) -> Coefficients:
    """C_L, C_D, C_Y, C_l, C_m, C_n of the database's composition (how paper 004 sums the parts).

    Args:
        alpha_deg: the polynomials' α argument A (= alpha_scale · α[rad]).
        M: Mach number.  beta: β [rad].
        de_deg, da_deg, dr_deg: left elevon (LE), right elevon (RE), rudder (RUD) [deg].
        p_hat, q_hat, r_hat: p b/2V, q c/2V, r b/2V.
    """
    c = coefficient_parts(alpha_deg, M, de_deg, da_deg, dr_deg)
    return Coefficients(
        CL=c["CLa"] + c["CL_RE"] + c["CL_LE"],
        CD=c["CDa"] + c["CD_RE"] + c["CD_LE"] + c["CD_RUD"],
        CY=c["CYb"] * beta + c["CY_RE"] + c["CY_LE"] + c["CY_RUD"],
        Cl=c["Clb"] * beta + c["Cl_RE"] + c["Cl_LE"] + c["Cl_RUD"] + c["Clp"] * p_hat + c["Clr"] * r_hat,
        Cm=c["Cma"] + c["Cm_RE"] + c["Cm_LE"] + c["Cm_RUD"] + c["Cmq"] * q_hat,
        Cn=c["Cnb"] * beta + c["Cn_RE"] + c["Cn_LE"] + c["Cn_RUD"] + c["Cnp"] * p_hat + c["Cnr"] * r_hat,
    )


def _control_derivatives(A, M):
    """The per-degree derivatives of :func:`control_jacobian` as scalars (plain arithmetic: compiled from this
    source by :func:`mjatt.jit.aero_functions` for the laws' kernels): the elevons' cl_e, cd_e, cy_e, croll_e,
    cm_e, cn_e, then the rudder's CD, CY, Cl, Cn entries."""
    AM = A * M
    cl_e = -4.14E-04 - 3.51E-06 * A + 8.72E-06 * M - 1.70E-07 * AM
    cd_e = -3.6417E-05 - 5.3015E-07 * AM
    cy_e = 2.27E-07 + 4.11E-09 * AM
    croll_e = 1.170E-04 + 2.794E-08 * AM
    cm_e = 2.89E-04 + 4.48E-06 * A - 5.87E-06 * M + 9.72E-08 * AM
    cn_e = -1.30E-05 - 8.93E-08 * AM
    cd_r = -1.83E-06 + 9.13E-09 * AM
    cy_r = 3.84E-04 - 1.17E-05 * A - 1.07E-05 * M + 2.60E-07 * AM
    cl_r = 1.1441E-04 - 2.6824E-06 * A - 3.5496E-06 * M + 5.5547E-08 * AM
    cn_r = -5.28E-04 + 1.39E-05 * A + 1.65E-05 * M - 3.13E-07 * AM
    return cl_e, cd_e, cy_e, croll_e, cm_e, cn_e, cd_r, cy_r, cl_r, cn_r


def control_jacobian(alpha_deg: float, M: float) -> dict[str, np.ndarray]:
    """Per-**degree** derivatives of each total coefficient with respect to (δe, δa, δr) at δ = 0: the
    linear coefficients of the deflection polynomials (the source platform's affine control model;
    e.g. ∂CL_RE/∂RE = −4.14e-4 − 3.51e-6 A + 8.72e-6 M − 1.7e-7 A M).  Keys CL, CD, CY, Cl, Cm, Cn → (3,)."""
    cl_e, cd_e, cy_e, croll_e, cm_e, cn_e, cd_r, cy_r, cl_r, cn_r = _control_derivatives(float(alpha_deg), float(M))
    return {
        "CL": np.array([cl_e, cl_e, 0.0]),
        "CD": np.array([cd_e, cd_e, cd_r]),
        "CY": np.array([-cy_e, cy_e, cy_r]),
        "Cl": np.array([-croll_e, croll_e, cl_r]),
        "Cm": np.array([cm_e, cm_e, 0.0]),
        "Cn": np.array([-cn_e, cn_e, cn_r]),
    }


# ---- uncertainty (Table 4 lost: reconstruction) ------------------------------------------------------------
#: relative factors: CL, CD, CY multiply the total force coefficients; Cl, Cm, Cn the airframe
#: (deflection-independent) part of the moment coefficients; control the deflection-dependent parts of all
#: six; rho the density (q̄); J every principal inertia of the plant
UNCERTAIN_KEYS = ("CL", "CD", "CY", "Cl", "Cm", "Cn", "control", "rho", "J")


def disturbance_wave(t: float) -> float:
    """w(t) = sin 0.5t + sin t + sin 1.5t + sin 2t (the shape of the paper's eq 51 test disturbance;
    on 20–30 s it peaks at −3.23 (t = 24.10 s) and +3.23 (t = 26.17 s))."""
    return math.sin(0.5 * t) + math.sin(t) + math.sin(1.5 * t) + math.sin(2.0 * t)


def smoothstep(x: float) -> float:
    """0 for x ≤ 0, 1 for x ≥ 1, 10x³ − 15x⁴ + 6x⁵ between (C², the window edges)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    return x * x * x * (10.0 - 15.0 * x + 6.0 * x * x)


@dataclass(frozen=True)
class Uncertainty:
    """Plant uncertainty and external disturbance active on ``start ≤ t ≤ stop`` (nothing outside):

    * factor_k(t) = 1 + s(t) (bias_k + amplitude_k · w(t)) for k in :data:`UNCERTAIN_KEYS`;
    * an additive external moment (l, m, n)(t) = s(t) · moment · w(t) [N m], FRD body axes (eq 1's d_p,
      d_q, d_r times the inertias);
    * s(t) = smoothstep((t − start)/ramp) · smoothstep((stop − t)/ramp): the window's edges are C²
      ramps of ``ramp`` = 0.1 s inside the window (a step would be integrated to first order only by
      any fixed-step method whose last stage lands on the edge — MuJoCo's RK4 included).

    C_x = f_x (C_x,0 + f_control ΔC_x) for the forces (x = L, D, Y) and C_x = f_x C_x,0 + f_control ΔC_x
    for the moments (x = l, m, n), where C_x,0 is the coefficient at zero deflection and ΔC_x = C_x − C_x,0
    (a factor on the *total* moment coefficient would do almost nothing: at trim the control balances it).
    The controller never sees any of it.
    """

    name: str = "none"
    bias: dict = field(default_factory=dict)
    amplitude: dict = field(default_factory=dict)
    moment: tuple = (0.0, 0.0, 0.0)
    start: float = 20.0
    stop: float = 30.0
    ramp: float = 0.1

    def __post_init__(self):
        for k in list(self.bias) + list(self.amplitude):
            if k not in UNCERTAIN_KEYS:
                raise ValueError(f"uncertainty key {k!r}: expected one of {', '.join(UNCERTAIN_KEYS)}")

    @property
    def active_any(self) -> bool:
        return (any(v != 0 for v in self.bias.values()) or any(v != 0 for v in self.amplitude.values())
                or any(v != 0 for v in self.moment))

    def factors(self, t: float) -> dict | None:
        """{key: factor, "moment": (l, m, n) [N m]} at time t, or None when nothing is active."""
        if not (self.start < t < self.stop) or not self.active_any:
            return None
        env = smoothstep((t - self.start) / self.ramp) * smoothstep((self.stop - t) / self.ramp)
        w = disturbance_wave(t)
        out = {k: 1.0 + env * (self.bias.get(k, 0.0) + self.amplitude.get(k, 0.0) * w) for k in UNCERTAIN_KEYS}
        ew = env * w
        out["moment"] = (self.moment[0] * ew, self.moment[1] * ew, self.moment[2] * ew)
        return out

    def scaled(self, gain: float) -> "Uncertainty":
        """The same case with every bias, amplitude and moment multiplied by ``gain``."""
        return replace(self, bias={k: gain * v for k, v in self.bias.items()},
                       amplitude={k: gain * v for k, v in self.amplitude.items()},
                       moment=tuple(gain * v for v in self.moment))

    def window(self, start: float, stop: float) -> "Uncertainty":
        if not stop - start >= 2 * self.ramp:
            raise ValueError(f"uncertainty window [{start:g}, {stop:g}] s is shorter than its two {self.ramp:g} s ramps")
        return replace(self, start=float(start), stop=float(stop))


NO_UNCERTAINTY = Uncertainty()
#: RECONSTRUCTION (ours; the paper's Table 4 was not recoverable), active 20–30 s: 10 % biases (lift −,
#: drag +, density +, inertia +, airframe moments +, control effectiveness −), 5 % · w(t) on the lift and
#: the airframe moments, and an external moment (0.02, 0.2, 0.04) MN m · w(t) (roll, pitch, yaw).  Holding
#: the default command in the window (α = 0.12 rad, platform α factor) then needs 3.6°–9.3° of nose-down
#: elevon on both sides quasi-statically (nominal trim 5.8°).
SMALL = Uncertainty("small", bias={"CL": -0.10, "CD": 0.10, "rho": 0.10, "J": 0.10, "Cm": 0.10, "Cl": 0.10,
                                   "Cn": 0.10, "control": -0.10},
                    amplitude={"CL": 0.05, "Cm": 0.05, "Cl": 0.05, "Cn": 0.05}, moment=(2.0e4, 2.0e5, 4.0e4))
#: RECONSTRUCTION (ours): three times the small case in every part (30 % biases, 0.15 · w(t), external
#: moment (0.06, 0.6, 0.12) MN m · w(t)): holding α = 0.12 rad then needs −0.3° to 19.2° of nose-down
#: elevon quasi-statically — just inside the 20° limit (the peak at t ≈ 26.2 s, where w(t) = +3.23;
#: 1.2 × this case would exceed it).
LARGE = replace(SMALL.scaled(3.0), name="large")
UNCERTAINTY_CASES = {"none": NO_UNCERTAINTY, "small": SMALL, "large": LARGE}


# ---- frames ------------------------------------------------------------------------------------------------
def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def wind_to_body(alpha: float, beta: float) -> np.ndarray:
    """C_bw: v_body = C_bw v_wind (FRD body, wind axes).  Its first column is the airspeed direction."""
    ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    return np.array([[ca * cb, -ca * sb, -sa],
                     [sb, cb, 0.0],
                     [sa * cb, -sa * sb, ca]])


def airspeed_angles(v_frd) -> tuple[float, float, float]:
    """(V, α, β) from the airspeed vector in FRD body axes: α = atan2(w, u), β = asin(v / V)."""
    u, v, w = float(v_frd[0]), float(v_frd[1]), float(v_frd[2])
    V = math.sqrt(u * u + v * v + w * w)
    return V, math.atan2(w, u), math.asin(max(-1.0, min(1.0, v / V)))


def attitude_from_flight(alpha: float, beta: float, mu: float, gamma: float = 0.0, chi: float = 0.0) -> np.ndarray:
    """R_nb (FRD body → NED): R_z(χ) R_y(γ) R_x(μ) C_bw(α, β)ᵀ."""
    return rot_z(chi) @ rot_y(gamma) @ rot_x(mu) @ wind_to_body(alpha, beta).T


def flight_from_attitude(R_nb: np.ndarray, v_ned) -> dict[str, float]:
    """V, α, β (airspeed in body axes), γ, χ (velocity in NED) and μ (bank of the wind axes) from the
    attitude R_nb (FRD → NED) and the velocity in NED."""
    v_ned = np.asarray(v_ned, float)
    V, alpha, beta = airspeed_angles(R_nb.T @ v_ned)
    gamma = math.asin(max(-1.0, min(1.0, -v_ned[2] / V)))
    chi = math.atan2(v_ned[1], v_ned[0])
    R_nw = R_nb @ wind_to_body(alpha, beta)
    mu = math.atan2(R_nw[2, 1], R_nw[2, 2])
    return {"V": V, "alpha": alpha, "beta": beta, "gamma": gamma, "chi": chi, "mu": mu}


# ---- the wrench ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Wrench:
    """Aerodynamic force and moments, FRD body axes.

    force: F_b (3,) [N]; moment_ref: the database's moments (l, m, n) about the moment reference [N m]
    (the CoM for ``"none"``; for ``"site"`` the point of application of F); moment_cg: about the CoM,
    transfer included [N m]; L, D, Y [N]; qbar [Pa]; mach; coeffs the (uncertain) coefficients.
    """

    force: np.ndarray
    moment_ref: np.ndarray
    moment_cg: np.ndarray
    L: float
    D: float
    Y: float
    qbar: float
    mach: float
    coeffs: Coefficients


def _offset(c: Coefficients, off) -> Coefficients:
    return Coefficients(c.CL + off[0], c.CD + off[1], c.CY + off[2], c.Cl + off[3], c.Cm + off[4], c.Cn + off[5])


def aero_wrench(alpha: float, beta: float, V: float, H: float, pqr, deflection, config: AeroConfig = PHYSICAL,
                factors: dict | None = None) -> Wrench:
    """The aerodynamic wrench on the vehicle at (α, β [rad], V [m/s], H [m], (p, q, r) [rad/s], deflections
    (δe, δa, δr) [rad]) with ``config`` and optional uncertainty ``factors`` (:meth:`Uncertainty.factors`)."""
    rho = density(H) * (factors["rho"] if factors else 1.0)
    qbar = 0.5 * rho * V * V
    M = V / speed_of_sound(H)
    p, q, r = float(pqr[0]), float(pqr[1]), float(pqr[2])
    half_v = 0.5 / V
    A, ph, qh, rh = config.alpha_scale * alpha, p * SPAN * half_v, q * CHORD * half_v, r * SPAN * half_v
    c = coefficients(A, M, beta, DEG * deflection[0], DEG * deflection[1], DEG * deflection[2], ph, qh, rh)
    off = config.offsets
    if any(off):
        c = _offset(c, off)
    if factors:
        z = coefficients(A, M, beta, 0.0, 0.0, 0.0, ph, qh, rh)
        if any(off):
            z = _offset(z, off)
        fc = factors["control"]
        c = Coefficients(factors["CL"] * (z.CL + fc * (c.CL - z.CL)), factors["CD"] * (z.CD + fc * (c.CD - z.CD)),
                         factors["CY"] * (z.CY + fc * (c.CY - z.CY)), factors["Cl"] * z.Cl + fc * (c.Cl - z.Cl),
                         factors["Cm"] * z.Cm + fc * (c.Cm - z.Cm), factors["Cn"] * z.Cn + fc * (c.Cn - z.Cn))
    qs = qbar * AREA
    L, D, Y = c.CL * qs, c.CD * qs, c.CY * qs
    ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    # F_b = C_bw (−D, Y, −L)
    fx = -ca * cb * D - ca * sb * Y + sa * L
    fy = -sb * D + cb * Y
    fz = -sa * cb * D - sa * sb * Y - ca * L
    force = np.array([fx, fy, fz])
    ml, mm, mn = c.Cl * qs * SPAN, c.Cm * qs * CHORD, c.Cn * qs * SPAN
    moment_ref = np.array([ml, mm, mn])
    x = config.x_cg
    if config.transfer == "site":      # r × F with r = (x_cg, 0, 0)
        moment_cg = np.array([ml, mm - x * fz, mn + x * fy])
    elif config.transfer == "eq1":     # eq 1 verbatim
        moment_cg = np.array([ml, mm + x * (D * sa + L * ca), mn - x * Y])
    else:
        moment_cg = moment_ref.copy()
    if factors:   # the external moment of the uncertainty case (about the CoM)
        ext = np.asarray(factors["moment"], float)
        moment_ref, moment_cg = moment_ref + ext, moment_cg + ext
    return Wrench(force, moment_ref, moment_cg, L, D, Y, qbar, M, c)
