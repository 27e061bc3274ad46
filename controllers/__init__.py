"""Attitude-control laws of the mjatt papers: plain numpy/scipy, no simulator imports.

``REGISTRY`` maps the names used in scenario files to the law classes; see
:mod:`controllers.base` for the protocol (``reset()``, ``compute(t, state)``, ``telemetry``).
"""

from controllers.base import Controller, Param, ParamError
from controllers.open_loop import OpenLoopTorque
from controllers.pd import QuaternionPD
from controllers.pdbeta import PDBeta
from controllers.smc import PDSMC, PDBetaSMC, PDBetaSMCPowerRate, PDSMCPowerRate

#: scenario name → (class, one-line description with the paper reference)
REGISTRY = {
    "pd": (QuaternionPD, "quaternion PD, thesis eq 18 (paper 000)"),
    "pd_beta": (PDBeta, "fractional PD^β, thesis eq 20 (paper 000)"),
    "pd_smc": (PDSMC, "PD sliding mode (sgn or boundary layer φ), thesis eq 21–28 (paper 000)"),
    "pd_smc_rl": (PDSMCPowerRate, "PD-SMC with power-rate reaching law, thesis eq 29–30 (paper 000)"),
    "pd_beta_smc": (PDBetaSMC, "PD^β sliding mode, thesis eq 31–34 (paper 000)"),
    "pd_beta_smc_rl": (PDBetaSMCPowerRate, "PD^β-SMC with power-rate reaching law, thesis eq 35–36 (paper 000)"),
    # paper 002 (Fang & Wen 2025), Euler-angle tracking; the module is imported here so that this block
    # stands alone (it may move to the imports above)
    "dual_loop_ismc": ((_dual_loop := __import__("controllers.dual_loop", fromlist=["DualLoopISMC"])).DualLoopISMC,
                       "dual-loop integral SMC, outer ω_c / inner ISMC, eq 15–25 (paper 002, reconstructed)"),
    "dual_loop_smc": (_dual_loop.EulerSMC, "single-loop SMC s = ė + Λe on Euler angles, section 3.1 (paper 002)"),
    "dual_loop_pd": (_dual_loop.EulerRatePD, "rate-space Euler PD, the comparison law of paper 002 section 4"),
    "open_loop": (OpenLoopTorque, "open-loop sinusoidal body torque (cross-checks)"),
    # paper 003 (controllers/hinf.py), imported inline so that its registration stays one block
    "hinf": (__import__("controllers.hinf", fromlist=["NonlinearHinf"]).NonlinearHinf,
             "nonlinear H∞ quaternion feedback u = −(aω + b1ε + b2ηε)/(2ρ²), eq 10 (paper 003)"),
    "dalsmo_egeland": (__import__("controllers.hinf", fromlist=["DalsmoEgeland"]).DalsmoEgeland,
                       "Dalsmo–Egeland linear quaternion H∞ feedback u = −(aω + bε)/(2ρ²) (paper 003 baseline)"),
}

__all__ = ["REGISTRY", "Controller", "Param", "ParamError", "QuaternionPD", "PDBeta", "PDSMC", "PDSMCPowerRate",
           "PDBetaSMC", "PDBetaSMCPowerRate", "OpenLoopTorque", "make"]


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
