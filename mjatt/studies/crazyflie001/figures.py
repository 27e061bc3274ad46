"""Paper 001 (Crazyflie 2.0): the figures — per law the square without and with noise (trajectory, errors,
rotor forces, angles for the cascades, as the paper's Figs 5–17) and overlays of the laws.
"""

from __future__ import annotations

import numpy as np

from mjatt.vehicles.crazyflie.paper import HOVER_THRUST, TORQUE_MAX
from mjatt.studies.crazyflie001.study import ACCEPT_RMS, CASES, LAWS, _label, _stat

__all__ = ["figures"]

# ------------------------------------------------------------------ figures
_LAW_COLOURS = {"pd": "tab:blue", "smc": "tab:green", "lqr": "tab:red", "lqr_riccati": "tab:purple",
                "pd_noclip": "tab:cyan"}


def figures(runs, ctx, saver) -> str:
    """The figures, saved through ``saver`` (the pipeline calls this only when matplotlib imports)."""
    from matplotlib.figure import Figure

    save, summary = saver.save, ctx.analysis["summary"]

    def kept(law, case):
        for rid in (f"{law}/{case}",) + tuple(k for k in runs if k.startswith(f"{law}/{case}/seed")):
            r = runs.get(rid)
            if r is not None and r.get("signals") is not None and r["times"] is not None and len(r["times"]) > 1:
                return r
        return None

    for law in LAWS:
        for case in ("square", "square_noise"):
            r = kept(law, case)
            if r is None:
                continue
            s, t = r["signals"], r["times"]
            tag = CASES[case][3] + (f", seed {r['seed']}" if r["seed"] is not None else "")
            title = f"{_label(law)} — {tag}"
            # trajectory (Fig. 5 / 8 / 13)
            fig = Figure(figsize=(13, 6), layout="constrained")
            gs = fig.add_gridspec(3, 2, width_ratios=[1, 1.3])
            a = fig.add_subplot(gs[:, 0])
            a.plot(s["ref_pos"][:, 0], s["ref_pos"][:, 1], "k--", lw=1.2, label="reference")
            a.plot(s["pos"][:, 0], s["pos"][:, 1], color=_LAW_COLOURS[law], lw=1.0, label="flown")
            a.plot(s["pos"][0, 0], s["pos"][0, 1], "ko", ms=4)
            a.set_aspect("equal", adjustable="datalim")
            a.set_xlabel("x [m]")
            a.set_ylabel("y [m]")
            a.set_title("horizontal plane")
            a.grid(alpha=0.3)
            a.legend(loc="best", fontsize=9)
            for i, ax_name in enumerate("xyz"):
                b = fig.add_subplot(gs[i, 1])
                b.plot(t, s["ref_pos"][:, i], "k--", lw=1.0, label=f"{ax_name}_d")
                b.plot(t, s["pos"][:, i], color=_LAW_COLOURS[law], lw=1.0, label=ax_name)
                b.set_ylabel(f"{ax_name} [m]")
                b.grid(alpha=0.3)
                b.legend(loc="upper right", fontsize=8, ncol=2)
                if i == 2:
                    b.set_xlabel("time [s]")
            fig.suptitle(f"trajectory tracking: {title}")
            save(fig, f"fig_{law}_{case}_trajectory.png")
            # errors (Fig. 6 / 9 / 14)
            fig = Figure(figsize=(11, 7), layout="constrained")
            ax = fig.subplots(2, 1, sharex=True)
            for i, ax_name in enumerate("xyz"):
                ax[0].plot(t, 100 * s["pos_error"][:, i], lw=0.9, label=f"e_{ax_name}")
            ax[0].set_ylabel("position error p − p_d [cm]")
            ax[0].legend(loc="upper right", fontsize=8, ncol=3)
            ax[1].plot(t, np.degrees(s["tilt"]), lw=0.9, label="tilt")
            ax[1].plot(t, np.degrees(s["yaw_error"]), lw=0.9, label="ψ − ψ_d")
            ax[1].set_ylabel("attitude [deg]")
            ax[1].legend(loc="upper right", fontsize=8, ncol=2)
            ax[1].set_xlabel("time [s]")
            for b in ax:
                b.grid(alpha=0.3)
            fig.suptitle(f"tracking errors: {title}")
            save(fig, f"fig_{law}_{case}_errors.png")
            # forces and torques (Fig. 7 / 12 / 17)
            fig = Figure(figsize=(11, 10), layout="constrained")
            ax = fig.subplots(3, 1, sharex=True)
            for i in range(4):
                ax[0].plot(t, s["thrust_cmd"][:, i], lw=0.8, label=f"f{i + 1}")
            ax[0].axhline(HOVER_THRUST, color="k", ls=":", lw=0.8, label="m g / 4")
            ax[0].set_ylabel("rotor thrust command [N]")
            ax[0].legend(loc="upper right", fontsize=8, ncol=5)
            ax[1].plot(t, s["wrench_cmd"][:, 0], lw=0.9, color="k", label="U1")
            ax[1].set_ylabel("U1 total thrust [N]")
            ax[1].legend(loc="upper right", fontsize=8)
            for i, nm in enumerate(("U2 (roll)", "U3 (pitch)", "U4 (yaw)")):
                ax[2].plot(t, 1e3 * s["wrench_cmd"][:, 1 + i], lw=0.8, label=nm)
            ax[2].set_ylabel("torques [mN m]")
            ax[2].legend(loc="upper right", fontsize=8, ncol=3)
            lim = 1e3 * TORQUE_MAX
            if np.abs(s["wrench_cmd"][:, 1:]).max() * 1e3 > 0.5 * lim:
                ax[2].axhline(lim, color="k", ls="--", lw=0.6)
                ax[2].axhline(-lim, color="k", ls="--", lw=0.6)
            ax[2].set_xlabel("time [s]")
            for b in ax:
                b.grid(alpha=0.3)
            fig.suptitle(f"rotor forces, total thrust and torques (U = M f of the held command)\n{title}")
            save(fig, f"fig_{law}_{case}_forces.png")
            # desired angles and responses (Fig. 10–11 / 15–16): cascades only
            if "euler_des" in s:
                fig = Figure(figsize=(11, 9), layout="constrained")
                ax = fig.subplots(3, 2, sharex=True)
                for i, nm in enumerate(("φ", "θ", "ψ")):
                    ax[i, 0].plot(t, np.degrees(s["euler_des"][:, i]), "k--", lw=0.9, label=f"{nm}_d")
                    ax[i, 0].plot(t, np.degrees(s["euler"][:, i]), lw=0.9, color=_LAW_COLOURS[law], label=nm)
                    ax[i, 0].set_ylabel(f"{nm} [deg]")
                    ax[i, 0].legend(loc="upper right", fontsize=8, ncol=2)
                    err = np.angle(np.exp(1j * (s["euler_des"][:, i] - s["euler"][:, i])))
                    ax[i, 1].plot(t, np.degrees(err), lw=0.8, color=_LAW_COLOURS[law])
                    ax[i, 1].set_ylabel(f"{nm}_d − {nm} [deg]")
                for b in ax.ravel():
                    b.grid(alpha=0.3)
                ax[2, 0].set_xlabel("time [s]")
                ax[2, 1].set_xlabel("time [s]")
                ax[0, 0].set_title("desired angles and responses")
                ax[0, 1].set_title("desired-angle tracking errors")
                fig.suptitle(f"attitude loop: {title}")
                save(fig, f"fig_{law}_{case}_angles.png")

    # overlays across the laws
    for case in ("square", "square_noise"):
        items = [(law, kept(law, case)) for law in (*LAWS, "lqr_riccati", "pd_noclip")]
        items = [(k, r) for k, r in items if r is not None]
        if not items:
            continue
        fig = Figure(figsize=(13, 6), layout="constrained")
        ax = fig.subplots(1, 2)
        ref = items[0][1]["signals"]["ref_pos"]
        ax[0].plot(ref[:, 0], ref[:, 1], "k--", lw=1.2, label="reference")
        for k, r in items:
            if k == "pd_noclip":
                continue
            ax[0].plot(r["signals"]["pos"][:, 0], r["signals"]["pos"][:, 1], lw=0.9, color=_LAW_COLOURS[k], label=_label(k))
        ax[0].set_aspect("equal", adjustable="datalim")
        ax[0].set_xlabel("x [m]")
        ax[0].set_ylabel("y [m]")
        ax[0].legend(fontsize=8, loc="best")
        ax[0].set_title("horizontal plane")
        for k, r in items:
            ax[1].semilogy(r["times"], np.maximum(np.linalg.norm(r["signals"]["pos_error"], axis=1), 1e-6), lw=0.8,
                           color=_LAW_COLOURS[k], label=_label(k))
        ax[1].set_xlabel("time [s]")
        ax[1].set_ylabel("‖p − p_d‖ [m]")
        ax[1].set_title("3-D position error")
        ax[1].legend(fontsize=8, loc="lower right")
        for b in ax:
            b.grid(alpha=0.3, which="both")
        seed = next((r["seed"] for _, r in items if r["seed"] is not None), None)
        fig.suptitle(f"all laws — {CASES[case][3]}" + (f", seed {seed}" if seed is not None else ""))
        save(fig, f"cmp_{case}.png")
    for case in ("hover", "step"):
        items = [(law, kept(law, case)) for law in LAWS]
        items = [(k, r) for k, r in items if r is not None]
        if not items:
            continue
        fig = Figure(figsize=(11, 9), layout="constrained")
        ax = fig.subplots(4, 1, sharex=True)
        for k, r in items:
            s, t = r["signals"], r["times"]
            for i in range(3):
                ax[i].plot(t, s["pos"][:, i], lw=1.0, color=_LAW_COLOURS[k], label=_label(k))
            ax[3].semilogy(t, np.maximum(np.linalg.norm(s["pos_error"], axis=1), 1e-7), lw=0.9, color=_LAW_COLOURS[k],
                           label=_label(k))
        s0, t0 = items[0][1]["signals"], items[0][1]["times"]
        for i, nm in enumerate("xyz"):
            ax[i].plot(t0, s0["ref_pos"][:, i], "k--", lw=0.9, label="reference")
            ax[i].set_ylabel(f"{nm} [m]")
        ax[0].legend(fontsize=8, loc="lower right")
        ax[3].set_ylabel("‖p − p_d‖ [m]")
        ax[3].set_xlabel("time [s]")
        for b in ax:
            b.grid(alpha=0.3, which="both")
        fig.suptitle(f"all laws — {CASES[case][3]}")
        save(fig, f"cmp_{case}.png")
    # yaw step: roll and pitch (decoupling)
    items = [(k, kept(k, "yaw_step")) for k in ("pd", "smc", "lqr", "lqr_riccati")]
    items = [(k, r) for k, r in items if r is not None]
    if items:
        fig = Figure(figsize=(11, 7), layout="constrained")
        ax = fig.subplots(2, 1, sharex=True)
        for k, r in items:
            s, t = r["signals"], r["times"]
            ax[0].plot(t, np.degrees(s["euler"][:, 2]), lw=1.0, color=_LAW_COLOURS[k], label=_label(k))
            rp = np.degrees(np.abs(s["euler"][:, :2]).max(axis=1))
            ax[1].semilogy(t, np.maximum(rp, 1e-14), lw=1.0, color=_LAW_COLOURS[k], label=_label(k))
        ax[0].set_ylabel("ψ [deg]")
        ax[1].set_ylabel("max(|φ|, |θ|) [deg] (floor 1e-14)")
        ax[1].set_xlabel("time [s]")
        ax[0].legend(fontsize=8, loc="lower right")
        for b in ax:
            b.grid(alpha=0.3, which="both")
        fig.suptitle("pure yaw step 0 → 0.5 rad: yaw response and the roll/pitch it leaks")
        save(fig, "cmp_yaw_step.png")
    # bar chart: nominal vs noise RMS error, mean ± std over the seeds
    laws = [k for k in (*LAWS, "lqr_riccati", "pd_noclip") if k in summary]
    if laws:
        fig = Figure(figsize=(11, 5), layout="constrained")
        a = fig.subplots(1, 1)
        x = np.arange(len(laws))
        for off, case, col in ((-0.2, "square", "tab:gray"), (0.2, "square_noise", "tab:orange")):
            m = [_stat(summary, k, case, "rms_pos_error") for k in laws]
            sd = [_stat(summary, k, case, "rms_pos_error", "std") for k in laws]
            sd = [0.0 if not np.isfinite(v) else v for v in sd]
            a.bar(x + off, [0.0 if not np.isfinite(v) else v for v in m], 0.38, yerr=sd, capsize=4, color=col,
                  label=CASES[case][3])
        a.axhline(ACCEPT_RMS, color="k", ls="--", lw=0.8, label=f"acceptance bound {ACCEPT_RMS:g} m")
        a.set_yscale("log")
        lows = [v for k in laws for c in ("square", "square_noise")
                if np.isfinite(v := _stat(summary, k, c, "rms_pos_error")) and v > 0]
        if lows:
            a.set_ylim(bottom=0.3 * min(lows))
        a.set_xticks(x, [_label(k) for k in laws], fontsize=8, rotation=10)
        a.set_ylabel("RMS ‖p − p_d‖ [m] (log)")
        a.legend(fontsize=8)
        a.grid(alpha=0.3, axis="y", which="both")
        fig.suptitle("RMS 3-D position error on the square: nominal vs moment noise (mean ± std over the seeds)")
        save(fig, "cmp_rms_bars.png")
    return ""
