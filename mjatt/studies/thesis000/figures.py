"""Paper 000 (Chakrabarti 2019 thesis): the figures — per law the thesis's case-1 set (angular velocity,
quaternion, control torque, sliding variable for the SMC laws) and overlays across laws and variants.
"""

from __future__ import annotations

import math

import numpy as np

from mjatt.studies.thesis000 import published as TT

__all__ = ["figures"]


def figures(runs, ctx, saver) -> str:
    """The figures, saved through ``saver`` (the pipeline calls this only when matplotlib imports)."""
    from matplotlib.figure import Figure

    save, laws = saver.save, ctx.laws
    axes_lbl = ("x (1)", "y (2)", "z (3)")
    for law in laws:
        r = runs.get(f"{law}/nominal")
        if r is None or r["signals"] is None:
            continue
        s, t = r["signals"], r["times"]
        panels = 4 if "sliding" in s else 3
        fig = Figure(figsize=(10, 2.6 * panels), layout="constrained")
        ax = fig.subplots(panels, 1, sharex=True)
        for i in range(3):
            ax[0].plot(t, s["omega"][:, i], label=f"ω_{axes_lbl[i]}")
        ax[0].set_ylabel("ω [rad/s]")
        ax[0].set_title("angular velocity (body frame)")
        for i, c in enumerate("wxyz"):
            ax[1].plot(t, s["quat"][:, i], label=f"q_{c}" + (" (scalar)" if c == "w" else ""))
        ax[1].set_ylabel("q [-]")
        ax[1].set_title("attitude quaternion (w, x, y, z; thesis q4, q1, q2, q3)")
        for i in range(3):
            ax[2].plot(t, s["torque_cmd"][:, i], lw=0.7, label=f"T_{axes_lbl[i]}")
        ax[2].set_ylabel("T [N m]")
        ax[2].set_title("control torque command (body frame, before the 0.1 s wheel lag)")
        if panels == 4:
            for i in range(3):
                ax[3].plot(t, s["sliding"][:, i], lw=0.8, label=f"S_{axes_lbl[i]}")
            ax[3].set_ylabel("S [-]")
            ax[3].set_title("sliding variable")
        for a in ax:
            a.grid(alpha=0.3)
            a.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
        ax[-1].set_xlabel("time [s]")
        fig.suptitle(f"{TT.LAW_LABELS[law]} — case 1 nominal ({r['scenario']})")
        save(fig, f"fig_{law}_nominal.png")

    def overlay(items, name, title, loglog=False):
        items = [(lbl, runs[rid]) for lbl, rid in items if rid in runs and runs[rid]["signals"] is not None]
        if not items:
            return
        fig = Figure(figsize=(10, 5), layout="constrained")
        a = fig.subplots()
        for lbl, r in items:
            t, ang = r["times"], np.degrees(r["signals"]["error_angle"])
            keep = t > 0 if loglog else slice(None)
            a.plot(t[keep], np.maximum(ang[keep], 1e-12), label=lbl, lw=1.0)
        a.set_yscale("log")
        if loglog:
            a.set_xscale("log")
        a.set_xlabel("time [s]" + (" (log)" if loglog else ""))
        a.set_ylabel("attitude-error angle [deg] (log)")
        r0 = items[0][1]
        band = 0.02 * math.degrees(r0["signals"]["error_angle"][0])
        a.axhline(band, color="k", ls="--", lw=0.8, label=f"2 % band ({band:.3g}°)")
        a.set_title(title)
        a.grid(alpha=0.3, which="both")
        a.legend(fontsize=8)
        save(fig, name)

    for case, title in (("nominal", "case 1 nominal"), ("disturbance", "case 2, torque noise 60–120 s"),
                        ("saturation", "case 4, torque limited to ±1 N m"),
                        ("inertia160", "case 5, plant J +60 %")):
        overlay([(TT.LAW_LABELS[law], f"{law}/{case}") for law in laws], f"cmp_error_angle_{case}.png",
                f"Attitude-error angle, all laws — {title}")
    sens = [("GL full memory (shipped)", "pd_beta/nominal"), ("GL 10 s memory", "pd_beta/gl-memory10"),
            ("GL 50 s memory", "pd_beta/gl-memory50"), ("Oustaloup", "pd_beta/oustaloup"),
            ("PD (integer order)", "pd/nominal")]
    overlay(sens, "pd_beta_sensitivity.png", "PD^β: fractional operator choice (log–log: a power-law tail is a "
            "straight line)", loglog=True)
    overlay([("PD^β-SMC, GL D^β (shipped)", "pd_beta_smc/nominal"),
             ("PD^β-SMC, Caputo D^β", "pd_beta_smc/caputo")], "pd_beta_smc_caputo.png",
            "PD^β-SMC: Grünwald–Letnikov vs Caputo D^β ω_e in S")
    # chattering: torque on axis 1 over the last 2 s
    items = [(f"{TT.LAW_LABELS[law]}{' + sat(S/φ)' if case == 'boundary' else ''}", f"{law}/{case}")
             for law, case in (("pd_smc", "nominal"), ("pd_smc", "boundary"), ("pd_smc_rl", "nominal"),
                               ("pd_beta_smc", "nominal"), ("pd_beta_smc", "boundary"),
                               ("pd_beta_smc_rl", "nominal"))]
    items = [(lbl, runs[rid]) for lbl, rid in items if rid in runs and runs[rid]["signals"] is not None]
    if items:
        fig = Figure(figsize=(10, 5), layout="constrained")
        ax = fig.subplots(2, 1, sharex=True)
        for lbl, r in items:
            t = r["times"]
            sel = t >= t[-1] - 2.0
            a = ax[0] if "β" not in lbl else ax[1]
            a.step(t[sel], r["signals"]["torque_cmd"][sel, 0], where="post", lw=0.8, label=lbl)
        for a in ax:
            a.set_ylabel("T_x [N m]")
            a.grid(alpha=0.3)
            a.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        ax[0].set_title("Chattering: torque command about x over the last 2 s (sgn vs sat(S/φ) vs power rate)")
        ax[-1].set_xlabel("time [s]")
        save(fig, "chattering.png")
    return ""
