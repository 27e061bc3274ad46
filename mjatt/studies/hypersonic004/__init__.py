"""Paper 004 — winged-cone hypersonic vehicle: IPPDSC-NDO against DSC-NDO, PPSMC and PPDSC-NDO in the
small and large uncertainty cases, the eq 51 NDO test, the paper's claims tested.
"""

from mjatt.studies.descriptor import StudyInfo

STUDY = StudyInfo(
    name="hypersonic", paper="004",
    title="winged-cone hypersonic vehicle: IPPDSC-NDO vs DSC-NDO, PPSMC, PPDSC-NDO",
    module="mjatt.studies.hypersonic004.study",
    run_function="compare_hypersonic", format_function="format_compare_hypersonic")
