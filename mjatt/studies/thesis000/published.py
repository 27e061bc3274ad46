"""The published satellite results of the thesis (paper 000, Chakrabarti 2019), as plain data.

Source: the thesis slides (Chakrabarti 2019) — "Comparison of Different Controllers" (Table 3),
"Effect of Control Law Modification on Control Effort" (Table 4) and "... on Reaching Time" (Table 5),
and the settling times T_s in the "Observations" slide of each law.  The numbers are copied as printed; ``None`` is the thesis's "Not Applicable" (or a cell it leaves empty).

Keys are the law names of our scenario files / :data:`controllers.REGISTRY`:

=================  ==========================  =========================
key                thesis name                 equations
=================  ==========================  =========================
``pd``             PD                          eq 18
``pd_beta``        PD^β                        eq 20
``pd_smc``         PD-SMC                      eq 21–28
``pd_smc_rl``      PD-SMC modified             eq 29–30 (power-rate)
``pd_beta_smc``    PD^β-SMC                    eq 31–34
``pd_beta_smc_rl`` PD^β-SMC modified           eq 35–36 (power-rate)
=================  ==========================  =========================

The thesis does not define the indices beyond their names (ITAE_ω, control effort, ISE_ω, ITAE_q,
reaching time) and the tuning cost of eq 37; it prints no horizon, band or integration rule.  What
*our* numbers mean is in :mod:`mjatt.metrics`; :mod:`mjatt.studies.thesis000` puts the two side by
side.
"""

from __future__ import annotations

__all__ = ["CONDITIONS", "LAWS", "LAW_LABELS", "SETTLING", "SOURCE", "TABLE3", "TABLE3_INDICES", "TABLE4",
           "TABLE5"]

SOURCE = "thesis slides (paper 000, Chakrabarti 2019: Tables 3-5 and the 'Observations' slides)"

#: the six laws, in the thesis's order
LAWS = ("pd", "pd_beta", "pd_smc", "pd_smc_rl", "pd_beta_smc", "pd_beta_smc_rl")

#: law key → the thesis's name for it
LAW_LABELS = {
    "pd": "PD",
    "pd_beta": "PD^β",
    "pd_smc": "PD-SMC",
    "pd_smc_rl": "PD-SMC modified",
    "pd_beta_smc": "PD^β-SMC",
    "pd_beta_smc_rl": "PD^β-SMC modified",
}

#: Table 3 columns, in the thesis's order, as our metric names (mjatt.metrics)
TABLE3_INDICES = ("itae_omega", "control_effort", "ise_omega", "itae_q", "reaching_time")

#: Table 3 "Comparison of Performance of Different Controllers" (case 1, nominal)
TABLE3 = {
    "pd": {"itae_omega": 7.582, "control_effort": 403.1, "ise_omega": 0.1382, "itae_q": 22.657,
           "reaching_time": None},
    "pd_beta": {"itae_omega": 18.86, "control_effort": 455.7, "ise_omega": 0.1381, "itae_q": 102.81,
                "reaching_time": None},
    "pd_smc": {"itae_omega": 21.24, "control_effort": 314.4, "ise_omega": 0.1082, "itae_q": 137.27,
               "reaching_time": 23.74},
    "pd_smc_rl": {"itae_omega": 11.64, "control_effort": 39.18, "ise_omega": 0.1159, "itae_q": 43.639,
                  "reaching_time": 15.93},
    "pd_beta_smc": {"itae_omega": 20.96, "control_effort": 284.8, "ise_omega": 0.1216, "itae_q": 120.09,
                    "reaching_time": 23.315},
    "pd_beta_smc_rl": {"itae_omega": 12.230, "control_effort": 42.53, "ise_omega": 0.1214, "itae_q": 43.829,
                       "reaching_time": 15.8},
}

#: the three conditions of Tables 4 and 5: nominal; sgn replaced by sat(S/φ) (eq 28, case 3);
#: torque limited to ±1 N m (case 4)
CONDITIONS = ("normal", "saturation_function", "input_saturation")

#: Table 4 "Effect of Control Law Modification on Control Effort"
TABLE4 = {
    "pd": {"normal": 403.1, "saturation_function": None, "input_saturation": 40.03},
    "pd_beta": {"normal": 455.7, "saturation_function": None, "input_saturation": 41.36},
    "pd_smc": {"normal": 314.4, "saturation_function": 18.37, "input_saturation": 17.09},
    "pd_smc_rl": {"normal": 39.18, "saturation_function": None, "input_saturation": 27.56},
    "pd_beta_smc": {"normal": 284.8, "saturation_function": 14.19, "input_saturation": 14.06},
    "pd_beta_smc_rl": {"normal": 42.53, "saturation_function": None, "input_saturation": 29.04},
}

#: Table 5 "Effect of Control Law Modification on Reaching Time" [s] (sliding-mode laws only)
TABLE5 = {
    "pd_smc": {"normal": 23.74, "saturation_function": 44.0, "input_saturation": 44.78},
    "pd_smc_rl": {"normal": 15.93, "saturation_function": None, "input_saturation": 21.11},
    "pd_beta_smc": {"normal": 23.315, "saturation_function": 54.5, "input_saturation": 54.607},
    "pd_beta_smc_rl": {"normal": 15.8, "saturation_function": None, "input_saturation": 20.756},
}

#: settling times T_s [s] of the "Observations" slides: nominal, and with the ±1 N m torque limit
SETTLING = {
    "pd": {"nominal": 9.748, "saturation": 27.36},
    "pd_beta": {"nominal": 9.272, "saturation": 25.37},
    "pd_smc": {"nominal": 24.36, "saturation": 25.29},
    "pd_smc_rl": {"nominal": 12.54, "saturation": 18.03},
    "pd_beta_smc": {"nominal": 22.98, "saturation": 22.72},
    "pd_beta_smc_rl": {"nominal": 12.57, "saturation": 17.68},
}
