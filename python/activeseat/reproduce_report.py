"""Figures, Markdown report and terminal summary of ``activeseat reproduce`` (see reproduce.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from activeseat.experiments import DEFAULT_ACCELERATION_M_PER_S2, DEFAULT_MAX_DISPLACEMENT_M
from activeseat.reproduce import (
    ACTIVE,
    BAND_HZ,
    DAMPER,
    FIXED,
    SEAT,
    SETTLE_RATIO,
    SHOCK_PEAK_M_PER_S2,
    SHOCK_PULSE_S,
    SKYHOOK,
)

# ---- figures ------------------------------------------------------------------------------------


def plots(out: Path, results, curves, vertex_curves, worst, runs, pert_curves, shock_runs):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files: list[str] = []
    lim = results["limits"]
    styles = {ACTIVE: "C0", FIXED: "C1", SKYHOOK: "C4", DAMPER: "C2", SEAT: "C3"}

    def save(fig, name: str) -> None:
        fig.tight_layout()
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
        files.append(name)

    def shade(ax):
        ax.axvspan(*BAND_HZ, color="0.85", zorder=0, label="2.5–3 Hz band")

    s1 = results["scenario1_stepped_sine"]
    f = np.asarray(s1["frequency_hz"])
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.5, 7), sharex=True)
    shade(a1)
    for k, c in curves.items():
        a1.semilogx(c.frequency, c.magnitude, "o-", ms=3, color=styles[k], label=k)
    a1.axhline(1.0, color="0.5", lw=0.8)
    a1.set_ylabel("transmissibility |ẍ_d / ẍ_b| [-]")
    a1.set_title(
        f"Scenario 1: stepped sine {DEFAULT_ACCELERATION_M_PER_S2} m/s² "
        f"(≤ {DEFAULT_MAX_DISPLACEMENT_M * 1e3:g} mm), nominal plant"
    )
    a1.legend(fontsize=8)
    shade(a2)
    a2.semilogx(f, s1["reduction_vs_seat_percent"], "o-", ms=3, color="C3", label="vs " + SEAT)
    a2.semilogx(f, s1["reduction_vs_damper_percent"], "s-", ms=3, color="C2", label="vs " + DAMPER)
    a2.axhline(75.0, color="k", ls="--", lw=0.8, label="75 % (paper)")
    a2.axhline(0.0, color="0.5", lw=0.8)
    a2.set_ylim(-100, 100)
    a2.set_xlabel("frequency [Hz]")
    a2.set_ylabel("reduction R, eq. (47) [%]")
    a2.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(True, which="both", alpha=0.3)
    save(fig, "transmissibility.png")

    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    shade(ax)
    for c in vertex_curves:
        ax.semilogx(c.frequency, c.magnitude, color="C0", lw=0.7, alpha=0.5)
    ax.semilogx(
        worst.frequency,
        worst.magnitude,
        "o-",
        ms=3,
        color="C0",
        label=f"active, worst vertex: {worst.label}",
    )
    ax.semilogx(curves[SEAT].frequency, curves[SEAT].magnitude, "o-", ms=3, color="C3", label=SEAT)
    ax.plot([], [], color="C0", lw=0.7, alpha=0.5, label="active, the 8 (m_d, k_s, c_s) vertices")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("transmissibility [-]")
    ax.set_title("Active seat over the vertices of the parameter box")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    save(fig, "vertices.png")

    first = runs[ACTIVE].result
    sel = (first.time >= 10.0) & (first.time <= 20.0)
    fig, axes = plt.subplots(4, 1, figsize=(8, 9.5), sharex=True)
    t = first.time[sel]
    axes[0].plot(
        t, 1e3 * first.platform_displacement[sel], color="0.4", lw=0.8, label="platform x_b"
    )
    axes[0].plot(
        t, 1e3 * first.seat_displacement[sel], color="C0", lw=0.8, label="seat x_s (active)"
    )
    axes[0].set_ylabel("displacement [mm]")
    axes[1].plot(t, first.platform_acceleration[sel], color="0.6", lw=0.7, label="platform ẍ_b")
    for k in (SEAT, DAMPER, ACTIVE):
        r = runs[k].result
        axes[1].plot(t, r.driver_acceleration[sel], color=styles[k], lw=0.8, label=f"driver, {k}")
        axes[2].plot(t, 1e3 * r.deformation[sel], color=styles[k], lw=0.8, label=k)
    r = runs[FIXED].result
    axes[2].plot(t, 1e3 * r.deformation[sel], color=styles[FIXED], lw=0.8, label=FIXED)
    axes[1].set_ylabel("acceleration [m/s²]")
    for sgn in (1, -1):
        axes[2].axhline(sgn * 1e3 * lim["x_max_m"], color="k", ls="--", lw=0.8)
        axes[3].axhline(sgn * lim["F_max_N"], color="k", ls="--", lw=0.8)
    axes[2].set_ylabel("deformation x [mm]\n(--- ±x_max)")
    for k in (ACTIVE, FIXED):
        r = runs[k].result
        axes[3].plot(t, r.actuator_force[sel], color=styles[k], lw=0.8, label=k)
    axes[3].set_ylabel("actuator force F_a [N]\n(--- ±F_max)")
    axes[3].set_xlabel("time [s]")
    axes[0].set_title(
        f"Scenario 2: band-limited random {DEFAULT_ACCELERATION_M_PER_S2} m/s² r.m.s., 0.5–10 Hz "
        "(10 s excerpt)"
    )
    for a in axes:
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right", fontsize=7)
    save(fig, "random_time.png")

    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    shade(ax)
    for c, style, color, label in (
        (curves[ACTIVE], "o-", "C0", "active, nominal plant"),
        (pert_curves[ACTIVE], "s--", "C0", "active, perturbed plant (same controller)"),
        (pert_curves[DAMPER], "s--", "C2", DAMPER + ", perturbed plant"),
    ):
        ax.semilogx(c.frequency, c.magnitude, style, ms=3, color=color, label=label)
    ax.semilogx(curves[SEAT].frequency, curves[SEAT].magnitude, "o-", ms=3, color="C3", label=SEAT)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("transmissibility [-]")
    ax.set_title("Robustness: m_d = 52 kg, k_s = 5400 N/m, c_s = 554 N·s/m")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, "robustness.png")

    rows = results["input_level_sweep"]["rows"]
    lv = [r["rms_acceleration_m_per_s2"] for r in rows]
    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for k in (ACTIVE, FIXED, SEAT):
        a1.plot(
            lv, [1e3 * r[k]["max_abs_deformation_m"] for r in rows], "o-", color=styles[k], label=k
        )
        a2.plot(
            lv, [r[k]["max_abs_actuator_force_N"] for r in rows], "o-", color=styles[k], label=k
        )
        a3.plot(lv, [r[k]["seat"] for r in rows], "o-", color=styles[k], label=k)
    a1.axhline(1e3 * lim["x_max_m"], color="k", ls="--", lw=0.8, label="x_max")
    a2.axhline(lim["F_max_N"], color="k", ls="--", lw=0.8, label="F_max")
    a1.set_ylabel("peak |x| [mm]")
    a2.set_ylabel("peak |F_a| [N]")
    a3.set_ylabel("SEAT (Wk) [-]")
    a3.set_xlabel("platform acceleration r.m.s., 0.5–10 Hz [m/s²]")
    a1.set_title("Input-level sweep: adaptive against fixed weight")
    for a in (a1, a2, a3):
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    save(fig, "input_levels.png")

    em = results["iso7096"]
    labels = list(next(iter(em.values()))["runs"]) if em else []
    fig, ax = plt.subplots(figsize=(7.5, 4))
    width = 0.8 / max(1, len(labels))
    for i, k in enumerate(labels):
        vals = [em[c]["runs"][k].get("seat", np.nan) for c in em]
        ax.bar(np.arange(len(em)) + i * width, vals, width, color=styles[k], label=k)
    ax.set_xticks(np.arange(len(em)) + width * (len(labels) - 1) / 2, list(em))
    ax.axhline(1.0, color="0.5", lw=0.8)
    ax.set_ylabel("SEAT = a_w,seat / a_w,platform (Wk) [-]")
    ax.set_title("ISO 7096 input spectra")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=7)
    save(fig, "iso7096.png")

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.5, 6), sharex=True)
    res0 = next(iter(shock_runs.values()))[0]
    a1.plot(res0.time, res0.platform_acceleration, color="0.5", lw=0.8, label="platform")
    for k, (res, _m) in shock_runs.items():
        a1.plot(res.time, res.driver_acceleration, color=styles[k], lw=0.8, label=k)
        a2.plot(res.time, 1e3 * res.deformation, color=styles[k], lw=0.8, label=k)
    for sgn in (1, -1):
        a2.axhline(sgn * 1e3 * lim["x_max_m"], color="k", ls="--", lw=0.8)
    a1.set_ylabel("acceleration [m/s²]")
    a2.set_ylabel("deformation x [mm]")
    a2.set_xlabel("time [s]")
    a1.set_title(f"Half-sine shock {SHOCK_PEAK_M_PER_S2:g} m/s², {SHOCK_PULSE_S:g} s")
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    save(fig, "shock.png")

    d = results["delay_sweep"]
    tau = np.array([r["tau_s"] for r in d["rows"]]) * 1e3
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    rmin = [_min_or_nan(r["reduction_vs_seat_percent"]) for r in d["rows"]]
    a1.plot(tau, rmin, "o-", color="C0", label="simulated min R over the band, vs " + SEAT)
    cert = [r["certified"] for r in d["rows"]]
    a1.plot(
        tau[cert],
        np.asarray(rmin)[cert],
        "o",
        ms=10,
        mfc="none",
        color="k",
        label="Theorem 1 certified (level-1 box)",
    )
    a1.axhline(75.0, color="k", ls="--", lw=0.8)
    a1.set_ylabel("R [%]")
    a2.plot(
        tau,
        [r["max_real_root_per_s"] for r in d["rows"]],
        "o-",
        color="C1",
        label="rightmost root, worst of 32 vertices (linear, exact delay)",
    )
    a2.axhline(0.0, color="k", lw=0.8)
    a2.set_ylabel("max Re λ [1/s]")
    a2.set_xlabel("constant delay τ [ms]")
    for a in (a1, a2):
        a.axvline(1e3 * d["design_tau_bar_s"], color="0.5", ls=":", label="design τ̄")
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    a1.set_title("Delay sweep: where certification and performance end")
    save(fig, "delay_sweep.png")
    return files


# ---- report -------------------------------------------------------------------------------------


def _fmt_run(m: dict) -> str:
    if not m.get("ok", False):
        return f"failed: {m.get('message', '')} | | | | | | |"
    return (
        f"{m['a_w_seat_m_per_s2']:.3f} | {m['seat']:.3f} | {m['vdv_seat_m_per_s175']:.2f} | "
        f"{1e3 * m['max_abs_deformation_m']:.1f} | {m['end_stop_time_percent']:.2f} | "
        f"{m['max_abs_actuator_force_N']:.0f} | {'yes' if m['settles'] else 'NO'} |"
    )


RUN_HEADER = (
    "| case | a_w seat [m/s²] | SEAT | VDV seat [m/s^1.75] | peak abs x [mm] | end stop [% time] "
    "| peak abs F_a [N] | settles |\n|---|---|---|---|---|---|---|---|"
)


def _min_or_nan(values) -> float:
    v = [x for x in values if x is not None]
    return min(v) if v else float("nan")


def _cell(text: str) -> str:
    """A Markdown table cell: pipes (as in |x|) escaped."""
    return str(text).replace("|", "\\|")


def _gains(K) -> str:
    return "[" + ", ".join(f"{k:.5g}" for k in K) + "]"


def report(results: dict) -> str:
    """The Markdown report of a ``run_reproduce`` result."""
    c = results["controller"]
    s1 = results["scenario1_stepped_sine"]
    lines = [
        "# activeseat reproduce (version "
        f"{results['version']}{', quick run' if results['quick'] else ''})",
        "",
        "The paper's evaluation, simulated with the nonlinear 2-DOF plant (Coulomb friction, "
        "Bouc–Wen hysteresis, scissor geometry, end stops, 30 Hz actuator lag, 10 ms delay) at "
        "500 Hz; the controller is the C++ runtime `AdaptiveWeightedController` the rig daemon "
        "runs. Every number below is measured on the simulated signals.",
        "",
        "## Headline figures",
        "",
        "| figure | target | measured | met |",
        "|---|---|---|---|",
    ]
    for h in results["headline"]:
        cells = [_cell(h["name"]), _cell(h["target"]), _cell(h["value"])]
        lines.append(f"| {' | '.join(cells)} | {'yes' if h['met'] else '**no**'} |")
    lines += [
        "",
        "## Controller",
        "",
        f"- Source: {c['source']} (copied to `controller.toml`).",
        f"- K = {_gains(c['K'])} [V/m, V·s/m, V·s²/m, V/m]; "
        f"friction feed-forward {c['friction_compensation_V']:.4g} V (outside the certificate).",
        f"- Design: {c['design_message']}.",
        f"- Certification: highest Theorem-1 level {c['highest_certified_level']}"
        + (
            f" (level 1 γ = {c['level1']['gamma']:.4g})"
            if c["level1"] and c["level1"]["certified"]
            else ""
        )
        + f"; level 3: {c['level3_message']}.",
        f"- Fixed-weight baseline (ρ ≡ 1, same synthesis): K = {_gains(c['fixed_weight_K'])}.",
        "",
        "## Scenario 1: stepped-sine transmissibility",
        "",
        f"{s1['acceleration_amplitude_m_per_s2']} m/s² (at most "
        f"{1e3 * s1['max_displacement_m']:g} mm), "
        f"{len(s1['frequency_hz'])} frequencies from 0.5 to 10 Hz, steady-state lock-in ratio.",
        "",
        "| case | peak T | at [Hz] | T(1 Hz) | T(2 Hz) | T(2.75 Hz) | T(4 Hz) | T(6 Hz) | T(10 "
        "Hz) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    f = np.asarray(s1["frequency_hz"])
    for k, cv in s1["curves"].items():
        m = np.asarray(cv["magnitude"])
        vals = " | ".join(f"{np.interp(x, f, m):.3f}" for x in (1, 2, 2.75, 4, 6, 10))
        lines.append(f"| {k} | {cv['peak']:.3f} | {cv['peak_frequency_hz']:.2f} | {vals} |")
    for key, name in (("band_vs_seat", SEAT), ("band_vs_damper", DAMPER)):
        b = s1[key]
        pts = ", ".join(
            f"{r:.1f} % at {fr:g} Hz"
            for fr, r in zip(b["frequency_hz"], b["reduction_percent"], strict=True)
        )
        lines.append(f"\nReduction R (eq. 47) against the {name} in 2.5–3 Hz: {pts}.")
    wv = s1["worst_vertex"]
    lines += [
        "",
        "Worst vertex of the (m_d, k_s, c_s) box by band transmissibility: "
        f"{wv['by_band_transmissibility']}, "
        f"R vs the conventional seat {wv['band_vs_seat']['min_percent']:.1f}–"
        f"{wv['band_vs_seat']['max_percent']:.1f} %. Highest peak: {wv['by_peak']}, "
        f"T = {wv['peak']:.3f} at {wv['peak_frequency_hz']:.2f} Hz.",
        "",
        "![transmissibility](transmissibility.png)",
        "",
        "![vertices](vertices.png)",
        "",
        "## Scenario 2: band-limited random input",
        "",
        f"{results['scenario2_random']['excitation']}; metrics over the "
        f"{results['scenario2_random']['duration_s']:g} s record, then "
        f"{results['scenario2_random']['rest_s']:g} s of rest ('settles': the seat acceleration "
        f"over the last 2 s of rest is below {100 * SETTLE_RATIO:g} % of its r.m.s. under "
        "excitation).",
        "",
        RUN_HEADER,
    ]
    for k, m in results["scenario2_random"]["runs"].items():
        lines.append(f"| {k} | " + _fmt_run(m))
    lines += ["", "![random](random_time.png)", "", "## Robustness: perturbed plant", ""]
    rob = results["robustness_perturbed"]
    lines.append(
        f"Same controller on `{rob['plant']}`: R(2.5–3 Hz) vs the conventional seat "
        f"{rob['band_vs_seat']['min_percent']:.1f}–{rob['band_vs_seat']['max_percent']:.1f} %, vs "
        "the "
        f"damper on the perturbed plant {rob['band_vs_damper']['min_percent']:.1f}–"
        f"{rob['band_vs_damper']['max_percent']:.1f} %; peak T "
        f"{rob['curves'][ACTIVE]['peak']:.3f} at {rob['curves'][ACTIVE]['peak_frequency_hz']:.2f} "
        "Hz."
    )
    lines += ["", RUN_HEADER]
    for k, m in rob["random"].items():
        lines.append(f"| {k} | " + _fmt_run(m))
    lines += [
        "",
        "![robustness](robustness.png)",
        "",
        "## Beyond the paper",
        "",
        "### Input-level sweep: adaptive against fixed weight",
        "",
        "| r.m.s. [m/s²] | case | peak abs x [mm] | end stop [% time] | peak abs F_a [N] | SEAT |",
        "|---|---|---|---|---|---|",
    ]
    for r in results["input_level_sweep"]["rows"]:
        for k in (ACTIVE, FIXED, SEAT):
            m = r[k]
            lines.append(
                f"| {r['rms_acceleration_m_per_s2']:g} | {k} | "
                f"{1e3 * m['max_abs_deformation_m']:.1f} | "
                f"{m['end_stop_time_percent']:.2f} | {m['max_abs_actuator_force_N']:.0f} | "
                f"{m['seat']:.3f} |"
            )
    lines += [
        "",
        "In the variant-B design ρ(x) scales only the skyhook path (the acceleration filter "
        "input); "
        "the relative-velocity term of K is not weighted. So a small ρ at large deformation lowers "
        "the skyhook force, and with it the peak actuator force, but it does not by itself pull "
        "the "
        "seat back towards mid-stroke: compare the peak |x| of both designs above.",
        "",
        "![levels](input_levels.png)",
        "",
        "### ISO 7096 input spectra",
        "",
    ]
    for cls, e in results["iso7096"].items():
        lines += [f"{cls}: {e['excitation']}.", "", RUN_HEADER]
        for k, m in e["runs"].items():
            lines.append(f"| {k} | " + _fmt_run(m))
        lines.append("")
    lines += [
        "![iso7096](iso7096.png)",
        "",
        "### Half-sine shock",
        "",
        f"{results['shock']['excitation']}.",
        "",
        "| case | peak ẍ_d [m/s²] | VDV seat / platform (Wk) | peak abs x [mm] | "
        "peak abs F_a [N] | end-stop force [N] |",
        "|---|---|---|---|---|---|",
    ]
    for k, m in results["shock"]["runs"].items():
        if not m.get("ok"):
            lines.append(f"| {k} | failed: {m.get('message')} | | | | |")
            continue
        lines.append(
            f"| {k} | {m['peak_driver_acceleration_m_per_s2']:.2f} | "
            f"{m['vdv_seat_over_platform']:.3f} | "
            f"{1e3 * m['max_abs_deformation_m']:.1f} | {m['max_abs_actuator_force_N']:.0f} | "
            f"{m['max_abs_end_stop_force_N']:.0f} |"
        )
    d = results["delay_sweep"]
    lines += [
        "",
        "![shock](shock.png)",
        "",
        "### Delay sweep",
        "",
        f"Design τ̄ = {1e3 * d['design_tau_bar_s']:g} ms. 'Certified': Theorem 1 on the level-1 "
        "box with τ̄ = τ (γ found by CertifyGain). Rightmost root: exact-delay spectrum of the "
        "linear loop, worst of the 32 vertices of the full box. R: stepped sine in the nonlinear "
        "plant with a constant delay τ. Random: 1 m/s² r.m.s. (0.5–10 Hz) then rest, with the "
        "same delay.",
        "",
        "| τ [ms] | certified (γ) | max Re λ [1/s] | R vs seat [%] | random: SEAT | "
        "random: peak abs x [mm] | random: settles |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in d["rows"]:
        g = f"yes ({r['certified_gamma']:.3g})" if r["certified"] else "no"
        rr = ", ".join("n/a" if x is None else f"{x:.1f}" for x in r["reduction_vs_seat_percent"])
        m = r["random_1_m_per_s2"]
        rnd = (
            f"{m['seat']:.3f} | {1e3 * m['max_abs_deformation_m']:.1f} | "
            f"{'yes' if m['settles'] else 'NO'}"
            if m.get("ok")
            else "failed | | "
        )
        lines.append(
            f"| {1e3 * r['tau_s']:g} | {g} | {r['max_real_root_per_s']:.3f} | {rr} | {rnd} |"
        )
    lines += [
        "",
        "![delay](delay_sweep.png)",
        "",
        results["stroke_safety"]["report_md"] if "stroke_safety" in results else "",
        "![stroke Pareto](stroke_pareto.png)",
        "",
        f"Elapsed: {results['timing_s']['total']:.1f} s (design "
        f"{results['timing_s']['design']:.1f} s).",
        "",
    ]
    return "\n".join(lines)


def summary(results: dict) -> str:
    """A one-screen text summary of ``run_reproduce`` results."""
    rows = ["activeseat reproduce: headline figures"]
    for h in results["headline"]:
        rows.append(f"  [{'met' if h['met'] else 'NOT MET':>7}] {h['name']}: {h['value']}")
    s2 = results["scenario2_random"]["runs"]
    rows.append(
        "  scenario 2 (random) SEAT: "
        + ", ".join(f"{k} {m['seat']:.3f}" for k, m in s2.items() if m.get("ok"))
    )
    rows.append(f"  elapsed {results['timing_s']['total']:.1f} s")
    return "\n".join(rows)
