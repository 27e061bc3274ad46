"""Paper 002 — Fang & Wen, PLOS ONE 2025, dual-loop spacecraft attitude control: the integral sliding-mode
dual-loop law against single-loop SMC and PD (nominal, ±50 N m limit, wheel-lag sensitivity), MuJoCo
against the analytic model.
"""

from mjatt.studies.descriptor import StudyInfo

STUDY = StudyInfo(
    name="dual-loop", paper="002",
    title="Fang & Wen 2025: dual-loop integral SMC spacecraft attitude control vs SMC and PD",
    module="mjatt.studies.dual_loop002.study",
    run_function="compare_dual_loop", format_function="format_dual_loop")
