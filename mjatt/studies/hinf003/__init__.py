"""Paper 003 — Show, Juang, Jan, Lin 2003, nonlinear H∞ quaternion attitude control: the proposed law
against the Dalsmo–Egeland baselines, the L2-gain claim, the HJB inequality sampled, MuJoCo against the
analytic model.
"""

from mjatt.studies.descriptor import StudyInfo

STUDY = StudyInfo(
    name="hinf", paper="003",
    title="Show et al. 2003: nonlinear H∞ quaternion attitude control vs Dalsmo–Egeland",
    module="mjatt.studies.hinf003.study",
    run_function="compare_hinf", format_function="format_hinf")
