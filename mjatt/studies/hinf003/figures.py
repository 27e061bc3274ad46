"""Paper 003 (Show, Juang, Jan, Lin 2003): the figures — per shipped scenario ε, η, ω, u and V; per ρ an
overlay of the three laws.
"""

from __future__ import annotations

import numpy as np

from mjatt.studies.hinf003.study import GROUPS, SCENARIOS, SPEC_TORQUE

__all__ = ["figures"]


def figures(runs, ctx, saver) -> str:
    """The figures, saved through ``saver`` (the pipeline calls this only when matplotlib imports)."""
    from matplotlib.figure import Figure

    save = saver.save
    comp = ("x", "y", "z")

    for key, (name, label) in SCENARIOS.items():
        r = runs.get(f"{key}/shipped")
        if r is None or r["signals"] is None:
            continue
        s, t = r["signals"], r["times"]
        fig = Figure(figsize=(10, 13), layout="constrained")
        ax = fig.subplots(5, 1, sharex=True)
        for i in range(3):
            ax[0].plot(t, s["eps"][:, i], label=f"ε_{comp[i]}")
        ax[0].set_ylabel("ε [-]")
        ax[0].set_title("attitude-error quaternion, vector part ε (paper's convention)")
        ax[1].plot(t, s["eta"][:, 0], label="η")
        ax[1].set_ylabel("η [-]")
        ax[1].set_title("scalar part η")
        for i in range(3):
            ax[2].plot(t, np.degrees(s["omega"][:, i]), label=f"ω_{comp[i]}")
        ax[2].set_ylabel("ω [deg/s]")
        ax[2].set_title("body rate")
        for i in range(3):
            ax[3].step(t, s["torque_cmd"][:, i], where="post", lw=0.8, label=f"u_{comp[i]}")
        ax[3].axhline(SPEC_TORQUE, color="k", ls="--", lw=0.6)
        ax[3].axhline(-SPEC_TORQUE, color="k", ls="--", lw=0.6)
        ax[3].set_ylabel("u [N m]")
        ax[3].set_title("torque command after the ±1 N m limit (before the 0.02 s wheel lag)")
        ax[4].semilogy(t, np.maximum(s["V"][:, 0], 1e-16), label="V")
        ax[4].set_ylabel("V (log)")
        ax[4].set_title("storage function V (eq 7)")
        for a in ax:
            a.grid(alpha=0.3)
            a.legend(loc="upper right", fontsize=8, ncol=3)
        ax[-1].set_xlabel("time [s]")
        fig.suptitle(f"{label} — {name}")
        save(fig, f"fig_{key}.png")

    for rho, keys in GROUPS.items():
        items = [(SCENARIOS[k][1], runs.get(f"{k}/shipped")) for k in keys]
        items = [(lbl, r) for lbl, r in items if r is not None and r["signals"] is not None]
        if not items:
            continue
        fig = Figure(figsize=(10, 12), layout="constrained")
        ax = fig.subplots(4, 1, sharex=True)
        for lbl, r in items:
            s, t = r["signals"], r["times"]
            ax[0].semilogy(t, np.maximum(np.degrees(s["error_angle"]), 1e-9), label=lbl)
            ax[1].semilogy(t, np.maximum(np.degrees(np.linalg.norm(s["omega"], axis=1)), 1e-9), label=lbl)
            ax[2].plot(t, np.abs(s["torque_cmd"]).max(axis=1), lw=0.8, label=lbl)
            ax[3].semilogy(t, np.maximum(s["V"][:, 0], 1e-16), label=lbl)
        ax[0].axhline(0.1, color="k", ls="--", lw=0.8, label="0.1 deg")
        ax[1].axhline(0.1, color="k", ls="--", lw=0.8, label="0.1 deg/s")
        ax[0].set_ylabel("error angle [deg]")
        ax[1].set_ylabel("‖ω‖ [deg/s]")
        ax[2].set_ylabel("max_i |u_i| [N m]")
        ax[3].set_ylabel("V")
        for a in ax:
            a.grid(alpha=0.3, which="both")
            a.legend(fontsize=8, loc="upper right")
        ax[-1].set_xlabel("time [s]")
        fig.suptitle(f"Paper 003, ρ = {rho:g}: proposed vs Dalsmo–Egeland (shipped runs, ±1 N m)")
        save(fig, f"cmp_rho{int(rho)}.png")
    return ""
