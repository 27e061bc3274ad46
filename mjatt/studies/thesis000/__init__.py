"""Paper 000 — Chakrabarti 2019 thesis: satellite attitude control by PD, PD^β and sliding-mode laws.

``study`` runs the thesis's five test cases per law and writes the report against its Tables 3–5
(``published``); ``tuning`` is the frequency-domain PD / PD^β design (eq 13–19) and ``tuning_cost`` the
eq-37 time-domain tuning used by ``mjatt tune``.
"""

from mjatt.studies.descriptor import StudyInfo

STUDY = StudyInfo(
    name="satellite", paper="000",
    title="Chakrabarti 2019 thesis: satellite PD / PD^β / SMC",
    module="mjatt.studies.thesis000.study",
    run_function="compare_satellite", format_function="format_compare")
