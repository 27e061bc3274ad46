"""Paper 004's winged cone as **data**: Table 1 and the Keshmiri hypersonic polynomials (M > 4) as
coefficient tables, for the independent analytic model (:mod:`mjatt.vehicles.winged_cone.analytic`).

This is a second transcription of the paper's database, written separately from
:mod:`mjatt.vehicles.winged_cone.aero` (the MuJoCo side's hand-written functions) and in another form:
every polynomial is a table of monomials ``c · A^i · M^j · X^k`` (``TERMS``), evaluated by one generic
routine; A = the polynomials' α argument [deg], M = Mach, X = the polynomial's deflection [deg] (the
elevon's for ``*_E``, the rudder's for ``*_RUD``).  Terms printed as products raised to a power are
expanded into exponents: (A·M)² → (2, 2, 0), (A·M²)² → (2, 4, 0), (A·M·δ)² → (2, 2, 2).
``COMPOSITION`` says how the six coefficients are made of the parts (signs of the left elevon,
β and rate multipliers).  Nothing here imports the MuJoCo side; ``tests/test_aero_data.py`` checks these
tables against the printed sanity figures of the paper's database and against ``aero``.
"""

from __future__ import annotations

__all__ = ["MASS", "JX", "JY", "JZ", "S_REF", "C_REF", "B_REF", "X_CG", "G0", "R_E", "RHO0", "H_SCALE", "V_TRIM",
           "H_TRIM", "DELTA_MAX_DEG", "RATE_LIMIT", "T_20KM", "LAPSE", "SOUND_K", "TERMS", "COMPOSITION", "UNCERTAIN_FACTORS"]

# ---- Table 1 of paper 004 (and its flight condition) ---------------------------------------------------
MASS = 63500.0          # m0 [kg]
JX = 637234.0           # [kg m²]
JY = 6101181.0          # [kg m²]
JZ = 6101181.0          # [kg m²]
S_REF = 334.73          # S [m²]
C_REF = 24.38           # c [m]
B_REF = 18.29           # b [m]
X_CG = 4.467            # x_cg [m]
G0 = 9.8                # [m/s²]
R_E = 6356766.0         # [m]
RHO0 = 1.226            # [kg/m³]
H_SCALE = 7315.2        # ρ = ρ0 exp(−H / H_SCALE) [m]
V_TRIM = 4590.0         # V [m/s]
H_TRIM = 33000.0        # H [m]
DELTA_MAX_DEG = 20.0    # |δ| ≤ 20°
RATE_LIMIT = 10.0       # surface rate limit of the source platform's actuator model [rad/s]
# the source platform's atmosphere above 20 km (spec): T = 216.65 + 0.001 (H − 20000) K, a = 20.0468 √T
T_20KM, LAPSE, SOUND_K = 216.65, 0.001, 20.0468

# exponent bases shared by many polynomials: (i, j) of A^i M^j
_QUINTIC = ((0, 0), (0, 1), (1, 0), (1, 1), (0, 2), (2, 0), (2, 2), (0, 3), (3, 0), (0, 4), (4, 0), (0, 5), (5, 0))
_NO_CROSS = ((0, 0), (0, 1), (1, 0), (0, 2), (2, 0), (0, 3), (3, 0), (0, 4), (4, 0), (0, 5), (5, 0))
# elevon polynomials: (i, j, k) of A^i M^j δ^k
_E_LIFT = ((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 0), (0, 1, 1), (1, 1, 1))
_E_QUAD = ((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 1), (2, 0, 0), (0, 2, 0), (0, 0, 2), (2, 2, 2))
_RUD_LIN = ((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (0, 1, 1), (1, 1, 1))


def _ij(basis, coefs):
    assert len(basis) == len(coefs)
    return tuple((c, i, j, 0) for (i, j), c in zip(basis, coefs))


def _ijk(basis, coefs):
    assert len(basis) == len(coefs)
    return tuple((c, i, j, k) for (i, j, k), c in zip(basis, coefs))


#: polynomial name → ((coefficient, i, j, k), ...): c · A^i M^j X^k
TERMS = {
    # ---- lift
    "CLa": _ij(_QUINTIC, (-8.19e-2, 4.70e-2, 1.86e-2, -4.73e-4, -9.19e-3, -1.52e-4, 5.99e-7, 7.74e-4, 4.08e-6,
                          -2.93e-5, -3.91e-7, 4.12e-7, 1.30e-8)),
    "CL_E": _ijk(_E_LIFT, (-1.45e-5, 1.01e-4, 7.10e-6, -4.14e-4, -3.51e-6, 4.70e-6, 8.72e-6, -1.70e-7)),
    # ---- drag
    "CDa": _ij(_QUINTIC, (8.717e-2, -3.307e-2, 3.179e-3, -1.250e-4, 5.036e-3, -1.100e-3, 1.405e-7, -3.658e-4,
                          3.175e-4, 1.274e-5, -2.985e-5, -1.705e-7, 9.766e-7)),
    "CD_E": _ijk(_E_QUAD, (4.5548e-4, 2.5411e-5, -1.1436e-4, -3.6417e-5, -5.3015e-7, 3.2187e-6, 3.0140e-6,
                           6.9629e-6, 2.1026e-12)),
    "CD_RUD": _ijk(_E_QUAD, (7.50e-4, -2.29e-5, -9.69e-5, -1.83e-6, 9.13e-9, 8.76e-7, 2.70e-6, 1.97e-6, -1.77e-11)),
    # ---- side force (CYb per rad of β)
    "CYb": _ij(((0, 1), (1, 0), (1, 1), (0, 2), (2, 0), (2, 4), (4, 2), (2, 2), (4, 4), (0, 3), (3, 0), (0, 4),
                (4, 0), (0, 5), (5, 0)),
               (-2.9253e-1, 2.8803e-3, -2.8943e-4, 5.4822e-2, 7.3535e-4, -4.6490e-9, -2.0675e-8, 4.6205e-6,
                2.6144e-11, -4.3203e-3, -3.7405e-4, 1.5495e-4, 2.8183e-5, -2.0829e-6, -5.2083e-7)),
    "CY_E": _ijk(_E_QUAD, (-1.02e-6, -1.12e-7, 4.48e-7, 2.27e-7, 4.11e-9, 2.82e-9, -2.36e-8, -5.04e-8, 4.50e-14)),
    "CY_RUD": _ijk(_RUD_LIN, (-1.43e-18, 4.86e-20, 1.86e-19, 3.84e-4, -1.17e-5, -1.07e-5, 2.60e-7)),
    # ---- rolling moment (Clb per rad of β)
    "Clb": _ij(_QUINTIC, (-1.402e-1, 3.326e-2, -7.590e-4, 8.596e-6, -3.794e-3, 2.354e-6, -1.044e-8, 2.219e-4,
                          -8.964e-18, -6.462e-6, 3.803e-19, 7.419e-8, -3.353e-21)),
    "Cl_E": _ijk(_E_QUAD, (3.570e-4, -9.569e-5, -3.598e-5, 1.170e-4, 2.794e-8, 4.950e-6, 1.411e-6, -1.160e-6,
                           -4.641e-11)),
    "Cl_RUD": _ijk(((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 0), (0, 1, 1), (1, 1, 1)),
                   (-5.0103e-19, 6.2723e-20, 2.3418e-20, 1.1441e-4, -2.6824e-6, -3.4201e-21, -3.5496e-6, 5.5547e-8)),
    "Clp": _ij(_QUINTIC, (-2.99e-1, 7.47e-2, 1.38e-3, -8.78e-5, -9.13e-3, -2.04e-4, -1.52e-7, 5.73e-4, -3.86e-5,
                          -1.79e-5, 4.21e-6, 2.20e-7, -1.15e-7)),
    "Clr": _ij(_QUINTIC, (3.82e-1, -1.06e-1, 1.94e-3, -8.15e-5, 1.45e-2, -9.76e-6, 4.49e-8, -1.02e-3, -2.70e-7,
                          3.56e-5, 3.19e-8, -4.81e-7, -1.06e-9)),
    # ---- pitching moment
    "Cma": _ij(_QUINTIC, (-2.192e-2, 7.739e-3, -2.260e-3, 1.808e-4, -8.849e-4, 2.616e-4, -2.880e-7, 4.617e-5,
                          -7.887e-5, -1.143e-6, 8.288e-6, 1.082e-8, -2.789e-7)),
    "Cm_E": _ijk(_E_LIFT, (-5.67e-5, -6.59e-5, -1.51e-6, 2.89e-4, 4.48e-6, -4.46e-6, -5.87e-6, 9.72e-8)),
    "Cm_RUD": _ijk(((1, 0, 0), (2, 0, 0), (0, 2, 0), (3, 0, 0), (0, 3, 0), (4, 0, 0), (0, 4, 0), (0, 0, 4),
                    (5, 0, 0), (0, 5, 0), (0, 0, 5), (6, 0, 0), (0, 6, 0), (0, 0, 6), (7, 0, 0), (0, 7, 0), (0, 0, 7)),
                   (-2.79e-5, -5.89e-8, 1.58e-3, 6.42e-8, -6.69e-4, -2.10e-8, 1.05e-4, 1.43e-7, 3.14e-9, -7.74e-6,
                    -4.77e-22, -2.18e-10, 2.70e-7, -3.38e-10, 5.74e-12, -3.58e-9, 2.63e-24)),
    "Cmq": _ij(_QUINTIC, (-1.36, 3.86e-1, 7.85e-4, 1.40e-4, -5.42e-2, 2.36e-3, -1.95e-6, 3.80e-3, -1.48e-3,
                          -1.30e-4, 1.69e-4, 1.71e-6, -5.93e-6)),
    # ---- yawing moment (Cnb per rad of β)
    "Cnb": _ij(((1, 0), (0, 1), (1, 1), (2, 0), (0, 2), (2, 2), (3, 0), (0, 3), (3, 3), (4, 0), (0, 4), (4, 4),
                (5, 0), (0, 5), (5, 5)),
               (6.9980e-4, 5.9115e-2, -7.5250e-5, 2.5160e-4, -1.4824e-2, -2.1924e-7, -1.0777e-4, 1.2692e-3,
                1.0707e-8, 9.4989e-6, -4.7098e-5, -5.5472e-11, -2.5953e-7, 6.4284e-7, 8.5863e-14)),
    "Cn_E": _ijk(_E_QUAD, (2.10e-4, 1.83e-5, -3.56e-5, -1.30e-5, -8.93e-8, -6.39e-7, 8.16e-7, 1.97e-6, 1.41e-11)),
    "Cn_RUD": _ijk(((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 0), (0, 1, 1), (1, 1, 1)),
                   (2.85e-18, -3.59e-19, -1.26e-19, -5.28e-4, 1.39e-5, 1.57e-20, 1.65e-5, -3.13e-7)),
    "Cnp": _ij(_NO_CROSS, (3.68e-1, -9.79e-2, 7.61e-16, 1.24e-2, -4.64e-16, -8.05e-4, 1.01e-16, 2.57e-5, -9.18e-18,
                           -3.20e-7, 2.96e-19)),
    "Cnr": _ij(_QUINTIC, (-2.41, 5.96e-1, -2.74e-3, 2.09e-4, -7.57e-2, 1.15e-3, -6.53e-8, 4.90e-3, -3.87e-4,
                          -1.57e-4, 3.60e-5, 1.96e-6, -1.18e-6)),
}

#: coefficient → ((sign, polynomial, deflection input, multiplier), ...).  Deflection input: "LE" (δe,
#: left elevon), "RE" (δa, right elevon), "RUD" (δr) or None; multiplier: None, "beta" [rad], "p_hat"
#: (p b/2V), "q_hat" (q c/2V), "r_hat" (r b/2V).  The left elevon's side force and roll/yaw moments
#: carry the paper's leading minus.
COMPOSITION = {
    "CL": ((1, "CLa", None, None), (1, "CL_E", "RE", None), (1, "CL_E", "LE", None)),
    "CD": ((1, "CDa", None, None), (1, "CD_E", "RE", None), (1, "CD_E", "LE", None), (1, "CD_RUD", "RUD", None)),
    "CY": ((1, "CYb", None, "beta"), (1, "CY_E", "RE", None), (-1, "CY_E", "LE", None), (1, "CY_RUD", "RUD", None)),
    "Cl": ((1, "Clb", None, "beta"), (1, "Cl_E", "RE", None), (-1, "Cl_E", "LE", None), (1, "Cl_RUD", "RUD", None),
           (1, "Clp", None, "p_hat"), (1, "Clr", None, "r_hat")),
    "Cm": ((1, "Cma", None, None), (1, "Cm_E", "RE", None), (1, "Cm_E", "LE", None), (1, "Cm_RUD", "RUD", None),
           (1, "Cmq", None, "q_hat")),
    "Cn": ((1, "Cnb", None, "beta"), (1, "Cn_E", "RE", None), (-1, "Cn_E", "LE", None), (1, "Cn_RUD", "RUD", None),
           (1, "Cnp", None, "p_hat"), (1, "Cnr", None, "r_hat")),
}

#: the uncertainty factors the analytic model applies (the plant's uncertainty case supplies their values)
UNCERTAIN_FACTORS = ("CL", "CD", "CY", "Cl", "Cm", "Cn", "control", "rho", "J")
