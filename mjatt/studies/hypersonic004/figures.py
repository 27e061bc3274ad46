"""Paper 004 (winged cone): the figures in the layout of the paper's Figs 4–7 — the eq 51 NDO test, α
tracking per law in both cases, IPPDSC-NDO's deflections / NDO estimates / PPF, and the large case with and
without adaptive scaling.
"""

from __future__ import annotations

import numpy as np

from mjatt.studies.hypersonic004.study import CONFIGS, FIG_RATE, LAWS, _run_id

__all__ = ["figures"]

# ---- figures ------------------------------------------------------------------------------------------------
COLORS = {"ippdsc": "tab:blue", "dsc": "tab:green", "ppsmc": "tab:red", "ppdsc": "tab:orange"}


def figures(runs, ctx, saver) -> str:
    """The figures, saved through ``saver`` (the pipeline calls this only when matplotlib imports)."""
    import matplotlib
    import matplotlib.pyplot as plt

    ndo, paths = ctx.analysis["ndo"], saver.paths

    def save(fig, name):
        saver.save(fig, name, tight=True)
        plt.close(fig)

    # Fig. 4: the NDO test of eq 51
    fig, ax = plt.subplots(2, 2, figsize=(10, 6.5))
    ax[0, 0].plot(ndo.t, ndo.z_d, "k--", label="z_d = sin t")
    ax[0, 0].plot(ndo.t, ndo.z, "tab:blue", label="z")
    ax[0, 0].set_title("(a) tracking")
    ax[0, 1].plot(ndo.t, ndo.d, "k--", label="d")
    ax[0, 1].plot(ndo.t, ndo.d_hat, "tab:blue", label="d̂")
    ax[0, 1].set_title("(b) disturbance and estimate")
    ax[1, 0].plot(ndo.t, ndo.estimation_error, "tab:red")
    ax[1, 0].set_title("(c) estimation error d̂ − d")
    ax[1, 1].plot(ndo.t, ndo.u, "tab:purple")
    ax[1, 1].set_title("(d) control u")
    for a in ax.flat:
        a.set_xlabel("t [s]")
        a.grid(alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend()
    save(fig, "fig4_ndo_test.png")

    for cfg in CONFIGS:
        for case, fig_no in (("small", 5), ("large", 6)):
            rows = [r for law in ("ippdsc", "dsc", "ppsmc") if (r := runs.get(_run_id(cfg, case, law)))]
            if not rows:
                continue
            prop = runs.get(_run_id(cfg, case, "ippdsc"))
            n = 6 if case == "large" else 5
            fig, ax = plt.subplots(3, 2, figsize=(11, 9.5))
            ax = ax.flat
            ax[0].plot(prop["t"], prop["signals"]["ref_attitude"][:, 0], "k--", label="α_d")
            for law in ("ippdsc", "dsc", "ppsmc"):
                r = runs.get(_run_id(cfg, case, law))
                if r:
                    ax[0].plot(r["t"], r["signals"]["attitude"][:, 0], color=COLORS[law],
                               label=LAWS[law][1] + ("" if r["status"] == "completed" else f" ({r['status']})"))
                    ax[1].plot(r["t"], r["signals"]["attitude_error"][:, 0], color=COLORS[law], label=LAWS[law][1])
            ax[0].set_title("(a) angle of attack α [rad]")
            ax[1].set_title("(b) α tracking error [rad]")
            s = prop["signals"]
            for i, lab in enumerate(("δe", "δa", "δr")):
                ax[2].plot(prop["t"], np.degrees(s["deflection"][:, i]), label=lab)
            ax[2].set_title("(c) IPPDSC-NDO surfaces [deg]")
            if "ndo_outer" in s:
                ax[3].plot(prop["t"], s["ndo_outer"][:, 0], label="Δ̂_s,α [rad/s]")
                ax[3].plot(prop["t"], s["ndo_inner"][:, 0], label="Δ̂_f,q [rad/s²]")
            ax[3].set_title("(d) IPPDSC-NDO disturbance estimates")
            if "epsilon" in s:
                ax[4].plot(prop["t"], s["epsilon"][:, 0], "tab:blue")
            ax[4].set_title("(e) IPPDSC-NDO transformed error ε_α")
            if n == 6 and "ppf_k" in s:
                ax[5].plot(prop["t"], s["ppf_k"][:, 0], "tab:blue", label="k_α")
                ax[5].set_title("(f) IPPDSC-NDO scaling coefficient k")
            else:
                ax[5].plot(prop["t"], s["ppf_upper"][:, 0], "k:", label="PPF U ρ")
                ax[5].plot(prop["t"], s["ppf_lower"][:, 0], "k:")
                ax[5].plot(prop["t"], s["attitude_error"][:, 0], "tab:blue", label="e_α")
                ax[5].set_title("IPPDSC-NDO error in its PPF [rad]")
            for a in ax:
                a.set_xlabel("t [s]")
                a.grid(alpha=0.3)
                a.axvspan(20, 30, color="0.9", zorder=0)
                if a.get_legend_handles_labels()[0]:
                    a.legend(fontsize=7)
            fig.suptitle(f"Fig. {fig_no} layout — {case} case, {cfg} ({CONFIGS[cfg][2]})", fontsize=10)
            save(fig, f"fig{fig_no}_{case}_{cfg}.png")
        # Fig. 7: with and without scaling, large case
        a_run, b_run = runs.get(_run_id(cfg, "large", "ippdsc")), runs.get(_run_id(cfg, "large", "ppdsc"))
        if a_run and b_run:
            fig, ax = plt.subplots(2, 1, figsize=(10, 7))
            for r, law, ls in ((a_run, "ippdsc", "-"), (b_run, "ppdsc", "-")):
                lab = LAWS[law][1] + ("" if r["status"] == "completed" else f" ({r['status']})")
                ax[0].plot(r["t"], r["signals"]["attitude_error"][:, 0], color=COLORS[law], ls=ls, label=lab)
                if "ppf_upper" in r["signals"]:
                    ax[0].plot(r["t"], r["signals"]["ppf_upper"][:, 0], color=COLORS[law], ls=":", lw=0.9)
                    ax[0].plot(r["t"], r["signals"]["ppf_lower"][:, 0], color=COLORS[law], ls=":", lw=0.9)
                ax[1].plot(r["t"], r["signals"]["attitude"][:, 0], color=COLORS[law], label=lab)
            ax[1].plot(a_run["t"], a_run["signals"]["ref_attitude"][:, 0], "k--", label="α_d")
            ax[0].set_title("α error and PPF bounds (dotted) [rad]")
            ax[1].set_title("α [rad]")
            emax = max(np.nanmax(np.abs(r["signals"]["attitude_error"][:, 0])) for r in (a_run, b_run))
            ax[0].set_ylim(-1.5 * emax - 1e-4, 1.5 * emax + 1e-4)
            for a in ax:
                a.set_xlabel("t [s]")
                a.grid(alpha=0.3)
                a.axvspan(20, 30, color="0.9", zorder=0)
                a.legend(fontsize=8)
            fig.suptitle(f"Fig. 7 layout — large case with and without adaptive scaling, {cfg}", fontsize=10)
            save(fig, f"fig7_large_{cfg}.png")
    return f"{len(paths)} figures (matplotlib {matplotlib.__version__}), decimated to {FIG_RATE:g} Hz"