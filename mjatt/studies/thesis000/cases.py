"""Paper 000 (Chakrabarti 2019 thesis, satellite PD / PD^β / SMC): the runs of the comparison — the
thesis's five test cases per law, plus the sensitivity runs that test our readings of it.
"""

from __future__ import annotations

from mjatt.studies.pipeline import Case

#: case key → (scenario-name suffix, thesis case number, description)
CASES = {
    "nominal": ("", 1, "nominal (Table 1 state, no disturbance)"),
    "disturbance": ("-disturbance", 2, "random torque noise 60–120 s"),
    "boundary": ("-boundary", 3, "sgn replaced by the saturation function sat(S/φ), eq 28"),
    "saturation": ("-saturation", 4, "wheel torque limited to ±1 N m"),
    "inertia140": ("-inertia140", 5, "plant J +40 %, law keeps the nominal J"),
    "inertia160": ("-inertia160", 5, "plant J +60 %, law keeps the nominal J"),
}
#: the laws that have a boundary-layer (case 3) scenario: Table 4's "with saturation function" column
#: has values for these two only
BOUNDARY_LAWS = ("pd_smc", "pd_beta_smc")
SMC_LAWS = ("pd_smc", "pd_smc_rl", "pd_beta_smc", "pd_beta_smc_rl")
SGN_LAWS = ("pd_smc", "pd_beta_smc")

#: extra runs: id → (law, base scenario, overrides, description)
EXTRA_RUNS = {
    "pd_beta/gl-memory10": ("pd_beta", "satellite-pd-beta", ["controller.memory=10.0"],
                            "GL, 10 s short memory"),
    "pd_beta/gl-memory50": ("pd_beta", "satellite-pd-beta", ["controller.memory=50.0"],
                            "GL, 50 s short memory"),
    "pd_beta/oustaloup": ("pd_beta", "satellite-pd-beta", ['controller.method="oustaloup"'],
                          "Oustaloup"),
    "pd_beta_smc/caputo": ("pd_beta_smc", "satellite-pd-beta-smc", ["controller.caputo=true"],
                           "Caputo D^β ω_e in S (caputo = true)"),
    # the thesis's input-saturation numbers for the sgn laws sit next to its saturation-function ones:
    # test whether case 4 was run with the boundary layer on
    "pd_smc/boundary+saturation": ("pd_smc", "satellite-pd-smc-boundary", ["saturation=true"],
                                   "sat(S/φ) and ±1 N m together"),
    "pd_beta_smc/boundary+saturation": ("pd_beta_smc", "satellite-pd-beta-smc-boundary", ["saturation=true"],
                                        "sat(S/φ) and ±1 N m together"),
}

#: the independent simulation of eq 11 with the PD gains quoted in the thesis-reproduction spec ("Known
#: discrepancy"); shown beside our PD run as a cross-check
SPEC_INDEPENDENT_PD = {"itae_omega": 23.1, "control_effort": 1045.0, "ise_omega": 0.354, "itae_q": 64.8,
                       "settling_time": 29.8}

INDEX_LABELS = {
    "itae_omega": "ITAE_ω", "control_effort": "effort", "ise_omega": "ISE_ω", "itae_q": "ITAE_q",
    "reaching_time": "T_reach",
}
# signals kept in memory per run for the figures
_KEEP = ("omega", "quat", "error_angle", "torque_cmd", "sliding")


def scenario_name(law: str, case: str) -> str:
    return "satellite-" + law.replace("_", "-") + CASES[case][0]


def wanted_runs(laws) -> list[tuple[str, str, str, list[str], str]]:
    """(run id, law, scenario name, overrides, description) for every run, in order."""
    runs = []
    for law in laws:
        for case in CASES:
            if case == "boundary" and law not in BOUNDARY_LAWS:
                continue
            runs.append((f"{law}/{case}", law, scenario_name(law, case), [], CASES[case][2]))
    for rid, (law, base, overrides, desc) in EXTRA_RUNS.items():
        if law in laws:
            runs.append((rid, law, base, list(overrides), desc))
    return runs


def plan(ctx) -> list[Case]:
    """Every run as a pipeline case; ``ctx.duration`` (tests only) shortens them all."""
    d = ctx.duration
    return [Case(rid, name, list(overrides) + ([f"duration={d:g}"] if d is not None else []),
                 {"law": law, "description": desc, "overrides": overrides})
            for rid, law, name, overrides, desc in wanted_runs(ctx.laws)]
