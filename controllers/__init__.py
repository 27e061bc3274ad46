"""Attitude-control laws of the mjatt papers: plain numpy/scipy, no simulator imports.

``REGISTRY`` maps the names used in scenario files to the law classes; see
:mod:`mjatt.controllers.base` for the protocol (``reset()``, ``compute(t, state)``, ``telemetry``).
"""

from mjatt.controllers.base import Controller, Param, ParamError
from mjatt.controllers.dual_loop import DualLoopISMC, EulerRatePD, EulerSMC
from mjatt.controllers.hinf import DalsmoEgeland, NonlinearHinf
from mjatt.controllers.hypersonic import DSC_NDO, IPPDSC_NDO, PPDSC_NDO, PPSMC
from mjatt.controllers.open_loop import OpenLoopTorque
from mjatt.controllers.pd import QuaternionPD
from mjatt.controllers.pdbeta import PDBeta
from mjatt.controllers.quadrotor import OpenLoopThrust, QuadLQR, QuadPD, QuadSMC
from mjatt.controllers.smc import PDSMC, PDBetaSMC, PDBetaSMCPowerRate, PDSMCPowerRate

#: scenario name → (class, one-line description with the paper reference).  A law flies the vehicle
#: named by its class attribute ``VEHICLE`` (default "satellite").
REGISTRY = {
    # paper 000 (Chakrabarti 2019), satellite with reaction wheels
    "pd": (QuaternionPD, "quaternion PD, thesis eq 18 (paper 000)"),
    "pd_beta": (PDBeta, "fractional PD^β, thesis eq 20 (paper 000)"),
    "pd_smc": (PDSMC, "PD sliding mode (sgn or boundary layer φ), thesis eq 21–28 (paper 000)"),
    "pd_smc_rl": (PDSMCPowerRate, "PD-SMC with power-rate reaching law, thesis eq 29–30 (paper 000)"),
    "pd_beta_smc": (PDBetaSMC, "PD^β sliding mode, thesis eq 31–34 (paper 000)"),
    "pd_beta_smc_rl": (PDBetaSMCPowerRate, "PD^β-SMC with power-rate reaching law, thesis eq 35–36 (paper 000)"),
    # paper 002 (Fang & Wen 2025), Euler-angle tracking
    "dual_loop_ismc": (DualLoopISMC, "dual-loop integral SMC, outer ω_c / inner ISMC (paper 002, reconstructed)"),
    "dual_loop_smc": (EulerSMC, "single-loop SMC s = ė + Λe on Euler angles, section 3.1 (paper 002)"),
    "dual_loop_pd": (EulerRatePD, "rate-space Euler PD, the comparison law of paper 002 section 4"),
    # paper 003 (Show et al. 2003)
    "hinf": (NonlinearHinf, "nonlinear H∞ quaternion feedback u = −(aω + b1ε + b2ηε)/(2ρ²), eq 10 (paper 003)"),
    "dalsmo_egeland": (DalsmoEgeland, "Dalsmo–Egeland linear quaternion H∞ feedback u = −(aω + bε)/(2ρ²) (paper 003 baseline)"),
    "open_loop": (OpenLoopTorque, "open-loop sinusoidal body torque (cross-checks)"),
    # paper 001, Crazyflie 2.0 (rotor thrusts out)
    "quad_lqr": (QuadLQR, "LQR on the 12-state hover linearisation, eq 7–9 / 22–24 (paper 001)"),
    "quad_pd": (QuadPD, "PD cascade, eq 10–14, Table III (paper 001)"),
    "quad_smc": (QuadSMC, "sliding mode, eq 15–21 (I_z in eq 21 corrected), Table IV (paper 001)"),
    "quad_open_loop": (OpenLoopThrust, "open-loop sinusoidal rotor thrusts (cross-checks)"),
    # paper 004, winged-cone hypersonic vehicle (surface deflections out)
    "ippdsc_ndo": (IPPDSC_NDO, "prescribed-performance DSC, adaptive scaling (Alg. 1), NDOs, eq 13-39 (paper 004)"),
    "ppdsc_ndo": (PPDSC_NDO, "prescribed-performance DSC with NDOs, no scaling (paper 004, Fig. 7 baseline)"),
    "dsc_ndo": (DSC_NDO, "dynamic surface control with NDOs, no prescribed performance (paper 004 baseline)"),
    "ppsmc": (PPSMC, "prescribed-performance sliding mode, no NDO (paper 004 baseline, reconstructed)"),
}


def register(name: str, cls: type, description: str) -> None:
    """Add a law (e.g. one a plug-in vehicle brings) under ``name``; its class's ``VEHICLE`` says what it
    flies.  A name that is taken by another class is refused."""
    if name in REGISTRY and REGISTRY[name][0] is not cls:
        raise ValueError(f"controller name {name!r} is already registered")
    REGISTRY[name] = (cls, description)


def vehicle_of(name: str) -> str:
    """The vehicle a registered law flies."""
    return getattr(REGISTRY[name][0], "VEHICLE", "satellite")


__all__ = ["REGISTRY", "Controller", "Param", "ParamError", "QuaternionPD", "PDBeta", "PDSMC", "PDSMCPowerRate",
           "PDBetaSMC", "PDBetaSMCPowerRate", "DualLoopISMC", "EulerSMC", "EulerRatePD", "NonlinearHinf",
           "DalsmoEgeland", "OpenLoopTorque", "IPPDSC_NDO", "PPDSC_NDO", "DSC_NDO", "PPSMC", "QuadLQR", "QuadPD",
           "QuadSMC", "OpenLoopThrust", "make", "register", "vehicle_of"]


def make(name: str, reference=None, sample_time: float | None = None, **params):
    """Construct the law registered as ``name`` with validated ``params``.

    ``sample_time`` [s] (the control period) is passed to laws with memory (``SAMPLED = True``:
    fractional operators need a fixed step) and ignored by the others.
    """
    try:
        cls = REGISTRY[name][0]
    except KeyError:
        raise ParamError(f"unknown controller {name!r}; allowed: {', '.join(sorted(REGISTRY))}") from None
    if getattr(cls, "SAMPLED", False):
        return cls(reference=reference, sample_time=sample_time, **params)
    return cls(reference=reference, **params)
