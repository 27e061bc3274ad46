"""The studies: one folder per paper, all on the one pipeline of :mod:`mjatt.studies.pipeline`.

=================  =====  =======================================================================
folder             paper  what
=================  =====  =======================================================================
``thesis000``      000    Chakrabarti 2019 thesis: satellite PD / PD^β / SMC, tuning, Tables 3–5
``crazyflie001``   001    Crazyflie quadrotor: PD, SMC and LQR position control
``dual_loop002``   002    dual-loop (ISMC) spacecraft attitude control against SMC and PD
``hinf003``        003    nonlinear H∞ spacecraft attitude control against the DE baselines
``hypersonic004``  004    winged-cone hypersonic vehicle: IPPDSC-NDO against DSC-NDO, PPSMC, PPDSC-NDO
=================  =====  =======================================================================

:data:`REGISTRY` maps every CLI study name (and alias) to its folder's :class:`StudyInfo`; ``mjatt
compare`` and its help text are generated from it.
"""

from __future__ import annotations

import importlib

from mjatt.studies.descriptor import StudyInfo

__all__ = ["FOLDERS", "REGISTRY", "STUDIES", "StudyInfo"]

#: the paper folders, in the order `mjatt compare` has always listed its studies
FOLDERS = ("thesis000", "dual_loop002", "hinf003", "crazyflie001", "hypersonic004")

#: the studies, in that order
STUDIES: tuple[StudyInfo, ...] = tuple(importlib.import_module(f"{__name__}.{f}").STUDY for f in FOLDERS)

#: CLI name or alias → descriptor
REGISTRY: dict[str, StudyInfo] = {n: s for s in STUDIES for n in (s.name, *s.aliases)}
