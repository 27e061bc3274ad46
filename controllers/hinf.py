"""Nonlinear H∞ quaternion feedback of paper 003 (Show, Juang, Jan, Lin, Asian J. Control 5(3), 2003) and
the Dalsmo–Egeland baseline it generalises (IEEE TAC 42(8), 1997).

The printed text lost every "1", "2", "T", fraction and superscript; what follows is the
our reconstruction from the surviving text of paper 003, re-derived and checked numerically
(tests/test_hinf.py).

**Model (eq 4–6)**, x = (ω, ε, η)::

    J ω̇ = −[ω×] J ω + u + d,     ε̇ = ½ (η ω + [ε×] ω),     η̇ = −½ εᵀ ω

so g1 = g2 = [J⁻¹; 0; 0] (d and u enter alike), performance output z = [ρ1 ω; ρ2 ε; ρ u], and the
goal is an L2 gain from d to z below γ.

**Storage function (eq 7)** with k = 1/γ² − 1/ρ² (< 0 iff γ > ρ)::

    V = ½ a ωᵀJω + (b1 + b2 η) εᵀJω + (1 − η)(c1 + c2 η),    c2 = −a b2 k / 2,   c1 = c2 − a b1 k

c1 and c2 (eq 9a–b) are exactly what cancels the εᵀω cross terms of the Hamiltonian
(V_η η̇ against (k/4)·2aβ εᵀω, β = b1 + b2 η); they enter V only, never the law.

**Control law (eq 10)** from u = −(1/(2ρ²)) g2ᵀ ∂Vᵀ/∂x = −(1/(2ρ²)) J⁻¹ ∂V/∂ω and
∂V/∂ω = a J ω + (b1 + b2 η) J ε — J cancels, so the law needs no inertia::

    u = −(1/(2ρ²)) (a ω + b1 ε + b2 η ε)                                   (eq 10)

**Dalsmo–Egeland** (ref [5] of the paper): b2 = c2 = 0, i.e. u_DE = −(1/(2ρ²)) (a ω + b ε) with
V_DE = ½ a ωᵀJω + b εᵀJω + (1 − η) c1, c1 = −a b k.  The natural baseline is b = b1 (the paper's
"set b2 and c2 to zero"); b = b1 + b2 is the DE law with the *same linearisation* at η = 1 as the
proposed law (a fairer test of what the nonlinear η term itself buys).

**Sufficient conditions (corollary, eq 11a–c)**, independent of η; :func:`check_design` evaluates them::

    (11a)  a² (1/ρ² − 1/γ²) b1 I − (b1 + b2)² J > 0          (V positive definite, via eq 8)
    (11b)  ρ1² + (a²/4)(1/γ² − 1/ρ²) + ((b1 + b2)/2) ‖J‖ < 0   (ω terms of the Hamiltonian)
    (11c)  ρ2² + ((b1 − b2)²/4)(1/γ² − 1/ρ²) < 0               (ε terms, worst η = −1)

They need γ > ρ and b1 > b2.  Two findings of ours (not the paper's), both checked in tests/test_hinf.py:

* with b1 > b2, (11b) implies (11a): (11b) gives a²(1/ρ² − 1/γ²) > 2 (b1 + b2) ‖J‖, and
  (b1 + b2)/b1 < 2, so a²(1/ρ² − 1/γ²) b1 > (b1 + b2)² ‖J‖.  (11a) can only fail together with b1 > b2
  or (11b).
* with c1, c2 of eq 9 the Hamiltonian has no ε–ω cross terms:
  H_V = ωᵀ Q(ε, η) ω + (ρ1² + (a²/4) k) ‖ω‖² + (ρ2² + (k/4) β²) ‖ε‖², with
  Q = ½ (β J (ηI − [ε×]) − b2 J ε εᵀ).  Deriving (11b) the paper bounds ωᵀQω by ½ (b1 + b2) ‖J‖ ‖ω‖²
  after dropping −½ b2 (ωᵀJε)(εᵀω) as if it were ≤ 0 — true for a spherical J only (J = diag(4, 4, 7),
  ε = (1, 0, 1)/2, ω = (1, 0, −0.7) makes it positive).  The bound itself survives: the exact
  max over the unit quaternion of λ_max(sym Q) is attained at η = 1 (where Q = ½ (b1 + b2) J) for every
  J we tried, so (11b) is then also *necessary* for H_V ≤ 0.  :func:`check_design` reports this numerical
  maximum as ``11b_exact`` (informational).

**Conventions in mjatt.**  The paper's (ε, η) is the attitude of the body relative to the (constant)
target, propagated by the body rate: q_p = q_r⁻¹ ⊗ q_s with q̇_p = ½ q_p ⊗ (0, ω) — exactly eq 5–6.
mjatt's error quaternion is q_er = q_s⁻¹ ⊗ q_r = q_p⁻¹ (:func:`mjatt.rotations.attitude_error`), so

    η = w_er,   ε = −q_e (minus the vector part of q_er),   ω = ω_s − ω_r = −ω_e

(with the paper's reference at rest, ω_r = 0 and ω_e = −ω).  The sign matters: with ε = +q_e the law
would push away from the target.  In mjatt's error terms eq 10 reads
u = (1/(2ρ²)) (a ω_e + (b1 + b2 w_er) q_e) — the same sign structure as the thesis PD law
T = 2 K_P q_e + K_D ω_e.  Checked in tests/test_hinf.py: ε̇ and η̇ of this ε, η obey eq 5–6 along mjatt's
kinematics.

**Departures from the paper** (all stated in the report):

* short way: :func:`~mjatt.rotations.attitude_error` flips q_er to w ≥ 0, so η ≥ 0 always.  The term
  b2 η ε is invariant under the flip, b1 ε is not; V's (1 − η) is not either (V jumps at the flip).
  The paper's law targets η = +1 and is silent on the other equilibrium; from the shipped initial
  states (60°, η = 0.87) the flip never occurs.
* the plant is the mjatt satellite: three reaction wheels behind a first-order lag (the scenarios use
  τ_w = 0.02 s), ±1 N m saturation when the scenario enforces it, and the gyroscopic term
  −ω × (Jω + h_w) of a wheeled bus.  The paper's plant has thrusters (an external torque, no lag, no
  h_w).  The law ignores h_w and the lag, as the paper's does.
* J in V (telemetry only) is the parameter ``inertia`` (the nominal J, diagonal); the law never uses it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mjatt.controllers.base import DeclaredParams, Param
from mjatt.rotations import attitude_error, components
from mjatt.spacecraft import AttitudeState, ConstantAttitude

__all__ = [
    "NonlinearHinf", "DalsmoEgeland", "check_design", "DesignReport", "Condition", "storage_constants",
    "storage_function", "storage_gradient", "hamiltonian", "omega_quadratic", "omega_quadratic_max",
    "paper_quaternion", "hinf_law", "RECONSTRUCTED_INERTIA", "DECODED",
]

#: RECONSTRUCTION (ours): ROCSAT-3-like ~60 kg disc-shaped microsatellite, J = diag(4, 4, 7) kg m².
#: The paper's matrix did not survive extraction.
RECONSTRUCTED_INERTIA = (4.0, 4.0, 7.0)
#: Design values decoded from paper 003's text, whose extraction lost every digit 1 and 2 (so a printed
#: "80" may be 80, 180, ...): medium confidence for γ, a, b1, b2; ρ, ρ1, ρ2 low confidence (2 possible).
DECODED = {"gamma": 8.0, "rho": 1.0, "rho1": 1.0, "rho2": 1.0, "a": 80.0, "b1": 20.0, "b2": 10.0}


# ------------------------------------------------------------------ pure functions
def paper_quaternion(q_s: np.ndarray, q_r: np.ndarray) -> tuple[np.ndarray, float | np.ndarray]:
    """(ε, η) of the paper from the measured attitude q_s and the reference q_r (both w-first): a (3,)
    array and a float, or over a case axis ((N, 4) attitudes) (N, 3) and (N,).

    q_er = q_s⁻¹ ⊗ q_r made short-way (w ≥ 0); the paper's quaternion is its inverse q_r⁻¹ ⊗ q_s, so
    η = w_er and ε = −(vector part of q_er).
    """
    q_er = attitude_error(q_s, q_r)
    return -q_er[..., 1:], (float(q_er[0]) if q_er.ndim == 1 else q_er[..., 0])


def hinf_law(omega, eps, eta, a, b1, b2, rho) -> np.ndarray:
    """Eq 10: u = −(1/(2ρ²)) (a ω + b1 ε + b2 η ε) [N m] (b2 = 0: Dalsmo–Egeland with b = b1).  One
    sample ((3,) ω and ε, a float η) or a case axis ((N, 3), (N,) η; the weights floats or (N, 1))."""
    eta = np.asarray(eta, float)[..., None]  # (1,) or (N, 1): against the (..., 3) vectors
    return -(a * np.asarray(omega, float) + (b1 + b2 * eta) * np.asarray(eps, float)) / (2.0 * rho * rho)


def storage_constants(gamma: float, rho: float, a: float, b1: float, b2: float) -> tuple[float, float, float]:
    """(k, c1, c2) of eq 9: k = 1/γ² − 1/ρ², c2 = −a b2 k / 2, c1 = c2 − a b1 k."""
    k = 1.0 / gamma ** 2 - 1.0 / rho ** 2
    c2 = -a * b2 * k / 2.0
    return k, c2 - a * b1 * k, c2


def _as_matrix(J) -> np.ndarray:
    J = np.asarray(J, float)
    return np.diag(J) if J.shape == (3,) else J


def storage_function(J, omega, eps, eta, a, b1, b2, c1, c2) -> float | np.ndarray:
    """Eq 7: V = ½ a ωᵀJω + (b1 + b2 η) εᵀJω + (1 − η)(c1 + c2 η), on components: a float for one sample
    ((3,) ω and ε, a float η; J (3,) diagonal or (3, 3)), (N,) over a case axis ((N, 3) ω and ε, (N,) η,
    the other scalars floats or (N,); J also (N, 3, 3), one per case)."""
    J = _as_matrix(J)
    w, e = components(omega), components(eps)
    Jw = [J[..., i, 0] * w[0] + J[..., i, 1] * w[1] + J[..., i, 2] * w[2] for i in range(3)]
    wJw = w[0] * Jw[0] + w[1] * Jw[1] + w[2] * Jw[2]
    eJw = e[0] * Jw[0] + e[1] * Jw[1] + e[2] * Jw[2]
    V = 0.5 * a * wJw + (b1 + b2 * eta) * eJw + (1.0 - eta) * (c1 + c2 * eta)
    return float(V) if np.ndim(V) == 0 else V


def storage_gradient(J, omega, eps, eta, a, b1, b2, c1, c2) -> tuple[np.ndarray, np.ndarray, float]:
    """(∂V/∂ω, ∂V/∂ε, ∂V/∂η), treating ω, ε, η as independent coordinates (the flow is tangent to
    η² + ‖ε‖² = 1): a Jω + β Jε,  β Jω,  b2 εᵀJω + c2 − c1 − 2 c2 η  with β = b1 + b2 η."""
    J = _as_matrix(J)
    omega = np.asarray(omega, float)
    eps = np.asarray(eps, float)
    beta = b1 + b2 * eta
    return (a * J @ omega + beta * J @ eps, beta * J @ omega,
            float(b2 * eps @ J @ omega + c2 - c1 - 2.0 * c2 * eta))


def _drift(J, omega, eps, eta):
    """f(x) of eq 4–6: (ω̇ without u, d; ε̇; η̇)."""
    J = _as_matrix(J)
    w_dot = np.linalg.solve(J, -np.cross(omega, J @ omega))
    return w_dot, 0.5 * (eta * omega + np.cross(eps, omega)), float(-0.5 * eps @ omega)


def hamiltonian(J, gamma, rho, rho1, rho2, a, b1, b2, omega, eps, eta) -> float:
    """H_V of the Hamilton–Jacobi inequality (paper eq 3) at one state, with c1, c2 of eq 9:

        H_V = V_x f + (1/4)(1/γ² − 1/ρ²) ‖J⁻¹ V_ω‖² + ρ1² ‖ω‖² + ρ2² ‖ε‖²

    (g1 = g2 = [J⁻¹; 0; 0]).  H_V ≤ 0 everywhere gives the dissipation inequality
    V̇ ≤ γ² ‖d‖² − ‖z‖² under the law of eq 10.
    """
    J = _as_matrix(J)
    omega = np.asarray(omega, float)
    eps = np.asarray(eps, float)
    k, c1, c2 = storage_constants(gamma, rho, a, b1, b2)
    Vw, Ve, Vn = storage_gradient(J, omega, eps, eta, a, b1, b2, c1, c2)
    w_dot, e_dot, n_dot = _drift(J, omega, eps, eta)
    g = np.linalg.solve(J, Vw)
    return float(Vw @ w_dot + Ve @ e_dot + Vn * n_dot + 0.25 * k * g @ g
                 + rho1 ** 2 * omega @ omega + rho2 ** 2 * eps @ eps)


def _skew(e) -> np.ndarray:
    return np.array([[0.0, -e[2], e[1]], [e[2], 0.0, -e[0]], [-e[1], e[0], 0.0]])


def omega_quadratic(J, b1, b2, eps, eta) -> np.ndarray:
    """Q(ε, η) = ½ (β J (ηI − [ε×]) − b2 J ε εᵀ), β = b1 + b2 η: the ω-quadratic part of H_V (V_x f),
    not symmetrised."""
    J = _as_matrix(J)
    eps = np.asarray(eps, float)
    return 0.5 * ((b1 + b2 * eta) * J @ (eta * np.eye(3) - _skew(eps)) - b2 * J @ np.outer(eps, eps))


def omega_quadratic_max(J, b1, b2, samples: int = 3000, seed: int = 0) -> tuple[float, np.ndarray]:
    """max over unit quaternions (η, ε) of λ_max(sym Q(ε, η)) and where (w-first): random samples on S³
    plus η = ±1, then Nelder–Mead from the three best.  Deterministic for a given ``seed``."""
    from scipy.optimize import minimize

    J = _as_matrix(J)
    key = (tuple(J.ravel().tolist()), float(b1), float(b2), int(samples), int(seed))
    if key in _QMAX_CACHE:
        best, arg = _QMAX_CACHE[key]
        return best, arg.copy()

    def lam(q):
        q = np.asarray(q, float) / np.linalg.norm(q)
        Q = omega_quadratic(J, b1, b2, q[1:], q[0])
        return float(np.linalg.eigvalsh(0.5 * (Q + Q.T)).max())

    qs = np.vstack([np.random.default_rng(seed).normal(size=(samples, 4)), [[1, 0, 0, 0], [-1, 0, 0, 0]]])
    vals = np.array([lam(q) for q in qs])
    best, arg = float(vals.max()), qs[int(np.argmax(vals))]
    for i in np.argsort(vals)[-3:]:
        r = minimize(lambda q: -lam(q), qs[i], method="Nelder-Mead",
                     options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 4000})
        if -r.fun > best:
            best, arg = float(-r.fun), r.x
    arg = np.asarray(arg, float) / np.linalg.norm(arg)
    _QMAX_CACHE[key] = (best, arg)
    return best, arg.copy()


_QMAX_CACHE: dict = {}  # omega_quadratic_max is deterministic: (J, b1, b2, samples, seed) → result


# ------------------------------------------------------------------ design checker
@dataclass
class Condition:
    """One test of the corollary: ``value`` must be ``> 0`` or ``< 0`` (``sense``); ``margin`` is how far
    inside (positive) or outside (negative) the allowed side it lies."""

    name: str
    formula: str
    value: float
    sense: str  # ">0" or "<0"
    passed: bool
    margin: float
    informational: bool = False

    def text(self) -> str:
        verdict = "holds" if self.passed else f"FAILS by {-self.margin:.6g}"
        extra = " (informational, ours)" if self.informational else ""
        return f"({self.name}) {self.formula}: {self.value:.6g} {self.sense[0]} 0 — {verdict}{extra}"


@dataclass
class DesignReport:
    """:func:`check_design`'s verdict; ``passed`` covers the printed corollary (11a–c, γ > ρ, b1 > b2)."""

    params: dict
    conditions: list[Condition] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.conditions if not c.informational)

    @property
    def failures(self) -> list[str]:
        """Names of the failing (non-informational) conditions."""
        return [c.name for c in self.conditions if not c.passed and not c.informational]

    def condition(self, name: str) -> Condition:
        return next(c for c in self.conditions if c.name == name)

    def as_dict(self) -> dict:
        return {"params": dict(self.params), "passed": self.passed, "failures": self.failures,
                "conditions": [{"name": c.name, "formula": c.formula, "value": c.value, "sense": c.sense,
                                "passed": c.passed, "margin": c.margin, "informational": c.informational}
                               for c in self.conditions]}

    def __str__(self) -> str:
        p = self.params
        head = (f"design check γ = {p['gamma']:g}, ρ = {p['rho']:g}, ρ1 = {p['rho1']:g}, ρ2 = {p['rho2']:g}, "
                f"a = {p['a']:g}, b1 = {p['b1']:g}, b2 = {p['b2']:g}: "
                + ("PASS" if self.passed else "FAIL (" + ", ".join(self.failures) + ")"))
        return "\n".join([head] + ["  " + c.text() for c in self.conditions])


def check_design(J, gamma, rho, rho1, rho2, a, b1, b2, exact: bool = True) -> DesignReport:
    """Evaluate the corollary's sufficient conditions (eq 11a–c) plus γ > ρ and b1 > b2.

    ``J``: 3 diagonal entries or a symmetric 3×3 [kg m²]; ‖J‖ is the spectral norm.  Each condition's
    ``margin`` is positive when it holds, negative (the amount it fails by) when not; (11a) uses the
    smallest eigenvalue of its matrix.  ``11b_exact`` (informational, ours) replaces (11b)'s bound
    ½ (b1 + b2) ‖J‖ by the numerical worst case of the ω-quadratic (module docstring); ``exact=False``
    skips it (it takes ~0.1 s).
    """
    J = _as_matrix(J)
    if not np.allclose(J, J.T):
        raise ValueError("J must be symmetric")
    nJ = float(np.linalg.eigvalsh(J).max())
    k = 1.0 / gamma ** 2 - 1.0 / rho ** 2
    rep = DesignReport({"J": J.tolist(), "gamma": gamma, "rho": rho, "rho1": rho1, "rho2": rho2,
                        "a": a, "b1": b1, "b2": b2, "k": k, "norm_J": nJ})

    def add(name, formula, value, sense, informational=False):
        margin = value if sense == ">0" else -value
        rep.conditions.append(Condition(name, formula, float(value), sense, bool(margin > 0), float(margin),
                                        informational))

    add("gamma>rho", "γ − ρ", gamma - rho, ">0")
    add("b1>b2", "b1 − b2", b1 - b2, ">0")
    m11a = a * a * (1.0 / rho ** 2 - 1.0 / gamma ** 2) * b1 * np.eye(3) - (b1 + b2) ** 2 * J
    add("11a", "λ_min[a²(1/ρ² − 1/γ²) b1 I − (b1 + b2)² J]", float(np.linalg.eigvalsh(m11a).min()), ">0")
    add("11b", "ρ1² + (a²/4)(1/γ² − 1/ρ²) + ((b1 + b2)/2)‖J‖", rho1 ** 2 + a * a / 4.0 * k + (b1 + b2) / 2.0 * nJ,
        "<0")
    add("11c", "ρ2² + ((b1 − b2)²/4)(1/γ² − 1/ρ²)", rho2 ** 2 + (b1 - b2) ** 2 / 4.0 * k, "<0")
    if not exact:
        return rep
    qmax, _ = omega_quadratic_max(J, b1, b2)
    add("11b_exact",
        "ρ1² + (a²/4)(1/γ² − 1/ρ²) + max_{ε,η} λ_max[sym ½(βJ(ηI − [ε×]) − b2 Jεεᵀ)] (numerical)",
        rho1 ** 2 + a * a / 4.0 * k + qmax, "<0", informational=True)
    return rep


# ------------------------------------------------------------------ the laws
class _QuaternionHinf(DeclaredParams):
    """Shared skeleton: paper quaternion from the state, eq 10 with (b1, b2), telemetry ε, η, V.  Written
    over a case axis: a batch of cases evaluates it once per period (their weights stacked by :meth:`stack`)."""

    TELEMETRY = {"eps": 3, "eta": 1, "V": 1}
    CASE_AXIS = True

    def __init__(self, reference=None, **params):
        self._init_params(params)
        self.reference = reference if reference is not None else ConstantAttitude()
        self.telemetry: dict[str, np.ndarray] = {}
        self._derive()

    def _derive(self) -> None:
        """J of V (a matrix, or (N, 3, 3) for stacked cases whose inertias differ) and eq 9's c1, c2."""
        inertia = np.asarray(self.inertia, float)
        self._J = np.diag(inertia) if inertia.ndim == 1 else inertia[:, :, None] * np.eye(3)
        _, self.c1, self.c2 = storage_constants(self.gamma, self.rho, self.a, *self._b())

    @classmethod
    def stack(cls, laws: list):
        law = super().stack(laws)
        if law is not None:
            law._derive()  # from the stacked weights: each case's own c1, c2 and J
        return law

    def _b(self) -> tuple[float, float]:  # pragma: no cover - abstract
        raise NotImplementedError

    def reset(self) -> None:
        """No internal state."""
        self.telemetry = {}

    def compute(self, t: float, state: AttitudeState) -> np.ndarray:
        q_r, w_r = self.reference(t)
        eps, eta = paper_quaternion(state.quat, q_r)
        omega = state.omega - w_r  # = −ω_e; the paper's ω (reference at rest)
        b1, b2 = self._b()
        weights = (self.a, b1, b2, self.c1, self.c2)
        if np.ndim(eta):  # a case axis: weights that differ per case are (N, 1) columns, V takes them as (N,)
            weights = tuple(np.ravel(w) if np.ndim(w) == 2 else w for w in weights)
        V = storage_function(self._J, omega, eps, eta, *weights)
        self.telemetry = {"eps": eps, "eta": np.reshape(eta, (-1, 1) if np.ndim(eta) else 1),
                          "V": np.reshape(V, (-1, 1) if np.ndim(V) else 1)}
        return hinf_law(omega, eps, eta, self.a, b1, b2, self.rho)

    def design(self) -> DesignReport:
        """:func:`check_design` for this law's parameters and nominal J."""
        return check_design(self._J, self.gamma, self.rho, self.rho1, self.rho2, self.a, *self._b())


_COMMON = {
    "a": Param("float", 80.0, "rate weight a of V and eq 10 (decoded: 80)", low=0.0, strict_low=True),
    "rho": Param("float", 1.0, "control weight ρ of z = [ρ1 ω; ρ2 ε; ρ u] (decoded: 1, low confidence)",
                 low=0.0, strict_low=True),
    "gamma": Param("float", 8.0, "L2-gain bound γ: enters V's c1, c2 only (decoded: 8)", low=0.0,
                   strict_low=True),
    "rho1": Param("float", 1.0, "rate weight ρ1 of z: enters the design check and the metrics only", low=0.0),
    "rho2": Param("float", 1.0, "attitude weight ρ2 of z: enters the design check and the metrics only", low=0.0),
    "inertia": Param("vec3", RECONSTRUCTED_INERTIA, "nominal J diagonal for V (telemetry) and the design "
                     "check [kg m²]; the law itself needs no J (reconstruction: diag(4, 4, 7))", low=0.0,
                     strict_low=True),
}


class NonlinearHinf(_QuaternionHinf):
    """Paper 003 eq 10: u = −(1/(2ρ²)) (a ω + b1 ε + b2 η ε) [N m]; telemetry ε, η and V of eq 7.
    Defaults: the decoded design γ = 8, ρ = ρ1 = ρ2 = 1, a = 80, b1 = 20, b2 = 10."""

    PARAMS = {
        "b1": Param("float", 20.0, "attitude weight b1 (decoded: 20)", low=0.0),
        "b2": Param("float", 10.0, "nonlinear attitude weight b2 of the η ε term (decoded: 10)", low=0.0),
        **_COMMON,
    }

    def _b(self):
        return self.b1, self.b2


class DalsmoEgeland(_QuaternionHinf):
    """Dalsmo–Egeland (1997) linear quaternion feedback, the paper's b2 = c2 = 0 case:
    u = −(1/(2ρ²)) (a ω + b ε) [N m]; V = ½ a ωᵀJω + b εᵀJω + (1 − η) c1, c1 = −a b (1/γ² − 1/ρ²).
    b = b1 = 20 by default; b = b1 + b2 = 30 matches the proposed law's linearisation at η = 1."""

    PARAMS = {
        "b": Param("float", 20.0, "attitude weight b (default b1 = 20; variant b1 + b2 = 30)", low=0.0),
        **_COMMON,
    }

    def _b(self):
        return self.b, 0.0
