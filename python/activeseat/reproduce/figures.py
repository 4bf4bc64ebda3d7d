"""The figures of the evaluation, drawn from one :class:`FigureData` of a finished run.

:class:`FigureData` holds what the figures need beyond ``results.json``: the measured curves and
runs (with their signals). :func:`plots` draws the stepped-sine, vertex, random-input, robustness,
input-level, ISO 7096, shock and delay-sweep figures, one function each, and writes them as PNG
files to the output folder.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from activeseat.experiments import (
    DEFAULT_ACCELERATION_M_PER_S2,
    DEFAULT_MAX_DISPLACEMENT_M,
    TransmissibilityCurve,
)
from activeseat.reproduce.runs import RandomRun
from activeseat.reproduce.settings import (
    ACTIVE,
    BAND_HZ,
    DAMPER,
    FIXED,
    SEAT,
    SHOCK_PEAK_M_PER_S2,
    SHOCK_PULSE_S,
    SKYHOOK,
)

#: Line colour of each case in every figure.
STYLES = {ACTIVE: "C0", FIXED: "C1", SKYHOOK: "C4", DAMPER: "C2", SEAT: "C3"}


@dataclass
class FigureData:
    """What the figures of one ``run_reproduce`` show.

    Attributes
    ----------
    results : dict
        The results (the content of ``results.json``; the limits, sweeps and delay rows).
    curves : dict[str, TransmissibilityCurve]
        Stepped-sine curves of the nominal plant per case label.
    vertex_curves : list[TransmissibilityCurve]
        The active seat's curve at every vertex of the (m_d, k_s, c_s) box.
    worst : TransmissibilityCurve
        The vertex curve with the largest transmissibility in the band.
    runs : dict[str, RandomRun]
        Scenario-2 random runs per case label (with their signals).
    pert_curves : dict[str, TransmissibilityCurve]
        Stepped-sine curves of the perturbed plant per case label.
    shock_runs : dict[str, tuple]
        Half-sine shock runs per case label: ``(SimulationResult, metrics dict)``.
    """

    results: dict
    curves: dict[str, TransmissibilityCurve]
    vertex_curves: list[TransmissibilityCurve]
    worst: TransmissibilityCurve
    runs: dict[str, RandomRun]
    pert_curves: dict[str, TransmissibilityCurve]
    shock_runs: dict[str, tuple]
    #: {"class": "EM3", "runs": {label: RandomRun}} of the first ISO 7096 class (PSD figure).
    em_runs: dict = field(default_factory=dict)


def plots(out: Path, data: FigureData) -> list[str]:
    """Draw every figure of ``data`` and write it to ``out`` (PNG, 110 dpi); return the file
    names, in the order of the report."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files: list[str] = []
    for name, draw in _FIGURES:
        fig = draw(plt, data)
        fig.tight_layout()
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
        files.append(name)
    return files


def _log_hz(ax):
    """Labels a log-frequency axis at 0.5, 1, 2, 5, 10, ... Hz (plain numbers, not 10⁰)."""
    from matplotlib.ticker import FixedLocator, NullFormatter, ScalarFormatter

    lo, hi = ax.get_xlim()
    ticks = [m * 10.0**e for e in range(-2, 4) for m in (1, 2, 5) if lo <= m * 10.0**e <= hi]
    ax.xaxis.set_major_locator(FixedLocator(ticks))
    fmt = ScalarFormatter()
    fmt.set_scientific(False)
    ax.xaxis.set_major_formatter(fmt)
    ax.xaxis.set_minor_formatter(NullFormatter())


def _legend_outside(ax, **kw):
    """A legend to the right of the axes, where it covers no data."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kw)


def _shade(ax):
    ax.axvspan(*BAND_HZ, color="0.85", zorder=0, label="2.5–3 Hz band")


def _min_or_nan(values) -> float:
    v = [x for x in values if x is not None]
    return min(v) if v else float("nan")


def _transmissibility(plt, d: FigureData):
    """Scenario 1: stepped-sine transmissibility and the reduction R."""
    results = d.results
    curves = d.curves
    styles = STYLES
    shade = _shade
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
    _log_hz(a2)
    return fig


def _vertices(plt, d: FigureData):
    """The active seat at every vertex of the (m_d, k_s, c_s) box."""
    curves, vertex_curves, worst = d.curves, d.vertex_curves, d.worst
    shade = _shade
    fig, ax = plt.subplots(figsize=(10, 4.5))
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
    _legend_outside(ax, fontsize=7)
    _log_hz(ax)
    return fig


def _random_time(plt, d: FigureData):
    """Scenario 2: a 10 s excerpt of the random-input time histories."""
    runs, styles, lim = d.runs, STYLES, d.results["limits"]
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
    return fig


def _robustness(plt, d: FigureData):
    """The same controller on the perturbed plant."""
    curves, pert_curves = d.curves, d.pert_curves
    shade = _shade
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
    _log_hz(ax)
    return fig


def _input_levels(plt, d: FigureData):
    """The input-level sweep: adaptive against fixed weight."""
    results, styles, lim = d.results, STYLES, d.results["limits"]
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
    return fig


def _iso7096(plt, d: FigureData):
    """SEAT under the ISO 7096 input spectra."""
    results, styles = d.results, STYLES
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
    ax.set_title("SEAT factor (ISO 10326-1, W_k) of each seat under the ISO 7096 input classes")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=7)
    return fig


def _shock(plt, d: FigureData):
    """The half-sine shock."""
    shock_runs, styles, lim = d.shock_runs, STYLES, d.results["limits"]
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
    return fig


def _delay_sweep(plt, d: FigureData):
    """The delay sweep: certificate, rightmost root and reduction."""
    results = d.results
    d = results["delay_sweep"]
    tau = np.array([r["tau_s"] for r in d["rows"]]) * 1e3
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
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
        _legend_outside(a, fontsize=7)
    a1.set_title("Delay sweep: where certification and performance end")
    return fig


def _welch(x, fs: float):
    from scipy.signal import welch

    return welch(np.asarray(x), fs=fs, nperseg=int(min(len(x), 16 * fs)))


def _psd(plt, d: FigureData):
    """Input and seat spectra: the random and ISO 7096 platform inputs against their target
    PSDs, and the driver's acceleration on each seat."""
    from activeseat import excitation

    panels = [("random", d.runs, None)]
    if d.em_runs:
        panels.append((d.em_runs["class"], d.em_runs["runs"], d.em_runs["class"]))
    fig, axes = plt.subplots(len(panels), 1, figsize=(10, 3.6 * len(panels)), squeeze=False)
    for ax, (name, runs, em_class) in zip(axes[:, 0], panels, strict=True):
        first = next(iter(runs.values())).result
        fs = first.sample_rate_hz
        f, p = _welch(first.platform_acceleration, fs)
        ax.loglog(f[1:], p[1:], color="0.4", lw=1.0, label="platform (simulated input)")
        if em_class is None:
            level = DEFAULT_ACCELERATION_M_PER_S2**2 / (10.0 - 0.5)
            ax.loglog([0.5, 10.0], [level, level], "k--", lw=1.0, label="target (flat, 0.5–10 Hz)")
        else:
            fb = f[(f >= 0.3) & (f <= 20.0)]
            ax.loglog(
                fb,
                excitation.iso7096_target_psd(em_class, fb),
                "k--",
                lw=1.0,
                label=f"target ({em_class}, ISO 7096)",
            )
        for k, r in runs.items():
            f, p = _welch(r.result.driver_acceleration, fs)
            ax.loglog(f[1:], p[1:], color=STYLES.get(k), lw=0.8, label=f"driver, {k}")
        ax.set_xlim(0.3, 30.0)
        ax.set_ylim(bottom=1e-7)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("PSD of acceleration [(m/s²)²/Hz]")
        ax.set_title(f"{name}: platform input against its target, and the driver on each seat")
        ax.grid(True, which="both", alpha=0.3)
        _legend_outside(ax, fontsize=7)
        _log_hz(ax)
    return fig


_FIGURES = (
    ("transmissibility.png", _transmissibility),
    ("vertices.png", _vertices),
    ("random_time.png", _random_time),
    ("robustness.png", _robustness),
    ("input_levels.png", _input_levels),
    ("iso7096.png", _iso7096),
    ("shock.png", _shock),
    ("delay_sweep.png", _delay_sweep),
    ("psd.png", _psd),
)
