"""Paper 002 (Fang & Wen 2025): the figures — Euler angles against the commands, tracking errors, torques,
ω against ω_c, the sliding variables s1 / s2, and the ±50 N m case.
"""

from __future__ import annotations

import numpy as np

from mjatt.studies.dual_loop002.study import AXES_BODY, AXES_EULER, LAWS, euler_tracking

__all__ = ["figures"]


def figures(runs, ctx, saver) -> str:
    """The figures, saved through ``saver`` (the pipeline calls this only when matplotlib imports)."""
    from matplotlib.figure import Figure

    save = saver.save
    colours = {"ismc": "tab:blue", "smc": "tab:green", "pd": "black"}

    main = {law: runs.get(f"{law}/nominal") for law in LAWS}
    main = {k: r for k, r in main.items() if r is not None and r["signals"] is not None and r["metrics"]}
    if not main:
        return "no completed run to draw"
    some = next(iter(main.values()))
    tw = some["metrics"]["t_window"]

    # Euler angles vs commands, and the tracking errors
    fig = Figure(figsize=(10, 8), layout="constrained")
    ax = fig.subplots(3, 1, sharex=True)
    for law, r in main.items():
        th, th_d, _ = euler_tracking(r["times"], r["signals"]["quat"], r["reference"])
        for i in range(3):
            if law == next(iter(main)):
                ax[i].plot(r["times"], th_d[:, i], color="tab:red", lw=2.0, label="command Θ_d")
            ax[i].plot(r["times"], th[:, i], color=colours[law], lw=1.0,
                       ls="--" if law == "pd" else "-", label=LAWS[law][1])
    for i, name in enumerate(AXES_EULER):
        ax[i].set_ylabel(f"{name} [rad]")
        ax[i].grid(alpha=0.3)
        ax[i].legend(loc="upper right", fontsize=8)
    ax[-1].set_xlabel("time [s]")
    fig.suptitle("Euler angles vs command (paper 002 Fig 2; reconstructed scenario)")
    save(fig, "fig_euler_tracking.png")

    fig = Figure(figsize=(10, 8), layout="constrained")
    ax = fig.subplots(3, 1, sharex=True)
    for law, r in main.items():
        _, _, e = euler_tracking(r["times"], r["signals"]["quat"], r["reference"])
        for i in range(3):
            ax[i].semilogy(r["times"], np.maximum(np.abs(e[:, i]), 1e-12), color=colours[law], lw=0.8,
                           label=LAWS[law][1])
    for i, name in enumerate(AXES_EULER):
        ax[i].axvline(tw, color="grey", ls=":", lw=1)
        ax[i].set_ylabel(f"|e_{name}| [rad]")
        ax[i].grid(alpha=0.3, which="both")
        ax[i].legend(loc="upper right", fontsize=8)
    ax[-1].set_xlabel("time [s]")
    fig.suptitle(f"tracking error |Θ − Θ_d| (window for the metrics: t ≥ {tw:g} s)")
    save(fig, "fig_tracking_error.png")

    # torques: whole run (symlog) and the window
    for name, sel, title in (("fig_torque.png", None, "torque command, whole run (symlog scale)"),
                             ("fig_torque_window.png", tw, f"torque command, t ≥ {tw:g} s")):
        fig = Figure(figsize=(10, 8), layout="constrained")
        ax = fig.subplots(3, 1, sharex=True)
        traces = [(LAWS[law][1], r, colours[law], "--" if law == "pd" else "-") for law, r in main.items()]
        r02 = runs.get("ismc/tau0.02")
        if r02 is not None and r02["signals"] is not None and r02["status"] == "completed":
            traces.append((LAWS["ismc"][1] + ", τ_w = 0.02 s", r02, "tab:orange", ":"))
        for label, r, colour, ls in traces:
            t, u = r["times"], r["signals"]["torque_cmd"]
            keep = slice(None) if sel is None else t >= sel
            for i in range(3):
                ax[i].plot(t[keep], u[keep, i], color=colour, lw=0.8, ls=ls, label=label)
        for i, a in enumerate(AXES_BODY):
            if sel is None:
                ax[i].set_yscale("symlog", linthresh=20.0)
            ax[i].set_ylabel(f"u_{a} [N m]")
            ax[i].grid(alpha=0.3)
            ax[i].legend(loc="upper right", fontsize=8)
        ax[-1].set_xlabel("time [s]")
        fig.suptitle(title + " (paper 002 Figs 3–4)")
        save(fig, name)

    r = main.get("ismc")
    if r is not None and "omega_c" in r["signals"]:
        t, s = r["times"], r["signals"]
        fig = Figure(figsize=(10, 8), layout="constrained")
        ax = fig.subplots(3, 1, sharex=True)
        for i, a in enumerate(AXES_BODY):
            ax[i].plot(t, s["omega_c"][:, i], color="tab:red", lw=1.8, label="ω_c (outer-loop command)")
            ax[i].plot(t, s["omega"][:, i], color="tab:blue", lw=0.9, label="ω")
            ax[i].set_ylabel(f"ω_{a} [rad/s]")
            ax[i].grid(alpha=0.3)
            ax[i].legend(loc="upper right", fontsize=8)
        ax[-1].set_xlabel("time [s]")
        fig.suptitle("dual-loop ISMC: body rate vs the outer loop's command")
        save(fig, "fig_omega_vs_omega_c.png")

        fig = Figure(figsize=(10, 6), layout="constrained")
        ax = fig.subplots(2, 1, sharex=True)
        for i, a in enumerate(AXES_EULER):
            ax[0].plot(t, s["s1"][:, i], lw=0.9, label=f"s1 ({a})")
        for i, a in enumerate(AXES_BODY):
            ax[1].plot(t, s["s2"][:, i], lw=0.9, label=f"s2 ({a})")
        ax[0].set_ylabel("s1 [rad]")
        ax[1].set_ylabel("s2 [rad/s]")
        ax[1].set_yscale("symlog", linthresh=1e-3)
        for a in ax:
            a.grid(alpha=0.3)
            a.legend(loc="upper right", fontsize=8, ncol=3)
        ax[-1].set_xlabel("time [s]")
        fig.suptitle("dual-loop ISMC sliding variables: outer s1 = e + C1∫e, inner s2 = ω̃ + C2∫ω̃")
        save(fig, "fig_sliding.png")

    lim = {law: runs.get(f"{law}/limit50") for law in LAWS}
    lim = {k: v for k, v in lim.items() if v is not None and v["signals"] is not None and len(v["times"]) > 1}
    if lim:
        fig = Figure(figsize=(10, 5), layout="constrained")
        a = fig.subplots()
        for law, r in lim.items():
            _, _, e = euler_tracking(r["times"], r["signals"]["quat"], r["reference"])
            a.semilogy(r["times"], np.maximum(np.abs(e).max(axis=1), 1e-12), color=colours[law], lw=0.9,
                       label=LAWS[law][1] + ("" if r["status"] == "completed" else f" ({r['status']})"))
        a.set_xlabel("time [s]")
        a.set_ylabel("max_i |e_i| [rad]")
        a.grid(alpha=0.3, which="both")
        a.legend(fontsize=8)
        a.set_title("torque limited to ±50 N m (ours)")
        save(fig, "fig_limit50_error.png")
    return ""
