"""Attitude-control laws of the mjatt papers: plain numpy/scipy, no simulator imports.

``REGISTRY`` maps the names used in scenario files to the law classes; see
:mod:`mjatt.controllers.base` for the protocol (``reset()``, ``compute(t, state)``, ``telemetry``).
"""

import importlib
import importlib.util
from collections.abc import Iterator, Mapping

from mjatt.controllers.base import Controller, Param, ParamError


class _Registry(Mapping):
    """name → (class, description), each law's module imported when its entry is first read: a run of one
    vehicle does not import the others' laws (the winged cone's laws import numba, the fractional ones
    scipy.signal: ~2 s of start-up together, measured).  ``name in REGISTRY`` and iterating the names import
    nothing; reading an entry (``REGISTRY[name]``, ``.items()``) imports its module."""

    def __init__(self, entries: dict[str, tuple[str, str, str]]):
        self._entries: dict[str, tuple] = dict(entries)  # name → (module, class name, description) or (class, description)

    def __getitem__(self, name: str) -> tuple[type, str]:
        entry = self._entries[name]
        if len(entry) == 3:
            module, cls, description = entry
            entry = self._entries[name] = (getattr(importlib.import_module(f"mjatt.controllers.{module}"), cls),
                                           description)
        return entry

    def __setitem__(self, name: str, entry: tuple[type, str]) -> None:
        self._entries[name] = entry

    def __contains__(self, name) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)


#: scenario name → (class, one-line description with the paper reference).  A law flies the vehicle
#: named by its class attribute ``VEHICLE`` (default "satellite").
REGISTRY = _Registry({
    # paper 000 (Chakrabarti 2019), satellite with reaction wheels
    "pd": ("pd", "QuaternionPD", "quaternion PD, thesis eq 18 (paper 000)"),
    "pd_beta": ("pdbeta", "PDBeta", "fractional PD^β, thesis eq 20 (paper 000)"),
    "pd_smc": ("smc", "PDSMC", "PD sliding mode (sgn or boundary layer φ), thesis eq 21–28 (paper 000)"),
    "pd_smc_rl": ("smc", "PDSMCPowerRate", "PD-SMC with power-rate reaching law, thesis eq 29–30 (paper 000)"),
    "pd_beta_smc": ("smc", "PDBetaSMC", "PD^β sliding mode, thesis eq 31–34 (paper 000)"),
    "pd_beta_smc_rl": ("smc", "PDBetaSMCPowerRate",
                       "PD^β-SMC with power-rate reaching law, thesis eq 35–36 (paper 000)"),
    # paper 002 (Fang & Wen 2025), Euler-angle tracking
    "dual_loop_ismc": ("dual_loop", "DualLoopISMC",
                       "dual-loop integral SMC, outer ω_c / inner ISMC (paper 002, reconstructed)"),
    "dual_loop_smc": ("dual_loop", "EulerSMC", "single-loop SMC s = ė + Λe on Euler angles, section 3.1 (paper 002)"),
    "dual_loop_pd": ("dual_loop", "EulerRatePD", "rate-space Euler PD, the comparison law of paper 002 section 4"),
    # paper 003 (Show et al. 2003)
    "hinf": ("hinf", "NonlinearHinf",
             "nonlinear H∞ quaternion feedback u = −(aω + b1ε + b2ηε)/(2ρ²), eq 10 (paper 003)"),
    "dalsmo_egeland": ("hinf", "DalsmoEgeland",
                       "Dalsmo–Egeland linear quaternion H∞ feedback u = −(aω + bε)/(2ρ²) (paper 003 baseline)"),
    "open_loop": ("open_loop", "OpenLoopTorque", "open-loop sinusoidal body torque (cross-checks)"),
    # paper 001, Crazyflie 2.0 (rotor thrusts out)
    "quad_lqr": ("quadrotor", "QuadLQR", "LQR on the 12-state hover linearisation, eq 7–9 / 22–24 (paper 001)"),
    "quad_pd": ("quadrotor", "QuadPD", "PD cascade, eq 10–14, Table III (paper 001)"),
    "quad_smc": ("quadrotor", "QuadSMC", "sliding mode, eq 15–21 (I_z in eq 21 corrected), Table IV (paper 001)"),
    "quad_open_loop": ("quadrotor", "OpenLoopThrust", "open-loop sinusoidal rotor thrusts (cross-checks)"),
    # paper 004, winged-cone hypersonic vehicle (surface deflections out)
    "ippdsc_ndo": ("hypersonic", "IPPDSC_NDO",
                   "prescribed-performance DSC, adaptive scaling (Alg. 1), NDOs, eq 13-39 (paper 004)"),
    "ppdsc_ndo": ("hypersonic", "PPDSC_NDO",
                  "prescribed-performance DSC with NDOs, no scaling (paper 004, Fig. 7 baseline)"),
    "dsc_ndo": ("hypersonic", "DSC_NDO", "dynamic surface control with NDOs, no prescribed performance (paper 004 baseline)"),
    "ppsmc": ("hypersonic", "PPSMC", "prescribed-performance sliding mode, no NDO (paper 004 baseline, reconstructed)"),
})

#: the law classes importable from this package (``from mjatt.controllers import QuadLQR``), each from its module
_CLASSES = {cls: module for module, cls, _ in REGISTRY._entries.values()}


def __getattr__(name: str):
    """A law class or a submodule (``controllers.pd.THESIS_KP``), imported on first use."""
    if name in _CLASSES:
        return getattr(importlib.import_module(f"{__name__}.{_CLASSES[name]}"), name)
    if not name.startswith("_") and importlib.util.find_spec(f"{__name__}.{name}") is not None:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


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
