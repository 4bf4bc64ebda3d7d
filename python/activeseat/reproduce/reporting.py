"""The text of the evaluation: headline figures, the Markdown report and the terminal summary.

:func:`headline` checks the issue's targets against the measured results (target, value, met or
not), :func:`report` writes ``report.md`` from the content of ``results.json`` and
:func:`summary` is the one-screen summary the CLI prints. All three read only the results dict.
"""

from __future__ import annotations

import numpy as np

from activeseat.reproduce.settings import ACTIVE, DAMPER, FIXED, SEAT, SETTLE_RATIO


def headline(results: dict) -> list[dict]:
    """The issue's headline figures: target, measured value and whether it is met."""
    s1 = results["scenario1_stepped_sine"]
    s2 = results["scenario2_random"]["runs"]
    rob = results["robustness_perturbed"]
    curves = s1["curves"]
    rows = []

    def add(name, target, value, met):
        rows.append({"name": name, "target": target, "value": value, "met": bool(met)})

    r_seat = s1["band_vs_seat"]["min_percent"]
    add("R(2.5–3 Hz) vs conventional seat", "≥ 75 %", f"{r_seat:.1f} % (min)", r_seat >= 75.0)
    r_damp = s1["band_vs_damper"]["min_percent"]
    add("R(2.5–3 Hz) vs 600 N·s/m damper", "clear reduction", f"{r_damp:.1f} % (min)", r_damp > 0)
    pa, pf = curves[ACTIVE]["peak"], curves[ACTIVE]["peak_frequency_hz"]
    ps, psf = curves[SEAT]["peak"], curves[SEAT]["peak_frequency_hz"]
    add(
        "peak T over 0.5–10 Hz, active ≤ conventional seat",
        "no new amplification",
        f"{pa:.3f} at {pf:.2f} Hz vs {ps:.3f} at {psf:.2f} Hz",
        pa <= ps,
    )
    wv = s1["worst_vertex"]
    add(
        "worst vertex of the box",
        "reported",
        f"peak T {wv['peak']:.3f} at {wv['peak_frequency_hz']:.2f} Hz; "
        f"R(band) vs seat {wv['band_vs_seat']['min_percent']:.1f} % "
        f"({wv['by_band_transmissibility']})",
        True,
    )
    lvl = results["controller"]["highest_certified_level"]
    lv3 = results["controller"]["level3_passed"]
    add(
        "certification level",
        "level 1 (+ level 3)",
        f"highest Theorem-1 level {lvl}; level 3 {'passed' if lv3 else 'not passed'}",
        lvl >= 1 and bool(lv3),
    )
    a = s2[ACTIVE]
    fmax, xmax = results["limits"]["F_max_N"], results["limits"]["x_max_m"]
    add(
        "scenario 2: peak |F_a| ≤ F_max",
        f"≤ {fmax:g} N",
        f"{a['max_abs_actuator_force_N']:.0f} N",
        a["within_force_limit"],
    )
    add(
        "scenario 2: peak |x| ≤ x_max",
        f"≤ {1e3 * xmax:g} mm",
        f"{1e3 * a['max_abs_deformation_m']:.1f} mm (end stop {a['end_stop_time_percent']:.2f} % "
        "of the time)",
        a["within_stroke_limit"],
    )
    pr = rob["band_vs_seat"]["min_percent"]
    st = rob["random"][ACTIVE].get("settles", False)
    add(
        "perturbed plant: stable and a reduction",
        "stable, R > 0",
        f"settles: {st}; R(band) vs seat {pr:.1f} %",
        st and pr > 0,
    )
    top = results["input_level_sweep"]["rows"][-1]
    ad, fx = top[ACTIVE], top[FIXED]
    add(
        "adaptive weight trades comfort for stroke at the largest input",
        "adaptive inside x_max where fixed weight hits the end stop",
        f"at {top['rms_acceleration_m_per_s2']:g} m/s²: peak |x| adaptive "
        f"{1e3 * ad['max_abs_deformation_m']:.1f} mm vs fixed "
        f"{1e3 * fx['max_abs_deformation_m']:.1f} mm; "
        f"peak |F_a| {ad['max_abs_actuator_force_N']:.0f} N vs "
        f"{fx['max_abs_actuator_force_N']:.0f} N; "
        f"SEAT {ad['seat']:.3f} vs {fx['seat']:.3f}",
        ad["within_stroke_limit"] and not fx["within_stroke_limit"],
    )
    rows += results.get("stroke_safety", {}).get("headline", [])
    return rows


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


def _cell(text: str) -> str:
    """A Markdown table cell: pipes (as in |x|) escaped."""
    return str(text).replace("|", "\\|")


def _gains(K) -> str:
    return "[" + ", ".join(f"{k:.5g}" for k in K) + "]"


def report(results: dict) -> str:
    """The Markdown report of a ``run_reproduce`` result."""
    lines = [
        *_report_head(results),
        *_report_scenario1(results),
        *_report_random(results),
        *_report_beyond(results),
        *_report_shock_and_delay(results),
    ]
    return "\n".join(lines)


def _report_head(results: dict) -> list[str]:
    """Title, headline figures and the controller."""
    c = results["controller"]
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
    ]
    return lines


def _report_scenario1(results: dict) -> list[str]:
    """Scenario 1: the stepped-sine table, the band reductions and the worst vertex."""
    s1 = results["scenario1_stepped_sine"]
    lines = [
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
    ]
    return lines


def _report_random(results: dict) -> list[str]:
    """Scenario 2 (band-limited random input) and the perturbed plant."""
    lines = [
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
    ]
    return lines


def _report_beyond(results: dict) -> list[str]:
    """Beyond the paper: the input-level sweep and the ISO 7096 classes."""
    lines = [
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
        "Spectra of the random input and of the first EM class against their targets, with the"
        " driver's acceleration on each seat:",
        "",
        "![psd](psd.png)",
        "",
    ]
    return lines


def _report_shock_and_delay(results: dict) -> list[str]:
    """The half-sine shock, the delay sweep, the stroke-safety section and the elapsed time."""
    lines = [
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
    return lines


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
