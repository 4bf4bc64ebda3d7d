"""`activeseat demo`: the passive baselines under a stepped sine and an ISO 7096 random input.

Writes PNG figures, ``report.md`` and ``results.json`` to the output folder and returns the
results. Later issues grow this into the paper reproduction.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from activeseat import __version__, excitation, metrics
from activeseat.experiments import (
    DEFAULT_ACCELERATION_M_PER_S2,
    DEFAULT_MAX_DISPLACEMENT_M,
    TransmissibilityCurve,
    ride_metrics,
    stepped_sine_transmissibility,
)
from activeseat.params import load_params, passive_damper_baseline
from activeseat.sim import simulate


def _progress(total: int, enabled: bool):
    from tqdm.auto import tqdm

    return tqdm(total=total, desc="activeseat demo", unit="run", disable=not enabled, leave=False)


def _analytic_1dof(f: np.ndarray, m: float, k: float, c: float) -> np.ndarray:
    s = 2j * np.pi * f
    return np.abs((c * s + k) / (m * s**2 + c * s + k))


def _plots(out: Path, curves, analytic, runs, h1, em_class: str) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []

    def save(fig, name: str) -> None:
        fig.tight_layout()
        fig.savefig(out / name, dpi=120)
        plt.close(fig)
        files.append(name)

    fig, ax = plt.subplots(figsize=(7, 4.2))
    for c in curves:
        ax.semilogx(c.frequency, c.magnitude, "o-", ms=3, label=c.label)
    ax.semilogx(
        analytic[0],
        analytic[1],
        "k--",
        lw=1,
        label="linear 1-DOF, 600 N·s/m, no friction or cushion (analytic)",
    )
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("transmissibility |ẍ_d / ẍ_b| [-]")
    cap_mm = DEFAULT_MAX_DISPLACEMENT_M * 1e3
    ax.set_title(f"Stepped sine, {DEFAULT_ACCELERATION_M_PER_S2} m/s² (≤ {cap_mm:g} mm)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    save(fig, "transmissibility.png")

    f = np.geomspace(0.1, 100, 400)
    fig, ax = plt.subplots(figsize=(7, 4))
    for w in ("Wk", "Wd"):
        ax.loglog(f, np.abs(metrics.weighting_response(w, f)), label=f"{w} (ISO 2631-1)")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("weighting gain |W(f)| [-]")
    ax.set_title("ISO 2631-1 frequency weightings")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    save(fig, "weighting.png")

    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    first = next(iter(runs.values()))
    sel = (first.time >= 10.0) & (first.time <= 20.0)
    axes[0].plot(
        first.time[sel], first.platform_acceleration[sel], color="0.4", lw=0.8, label="platform"
    )
    for name, res in runs.items():
        axes[1].plot(res.time[sel], res.driver_acceleration[sel], lw=0.8, label=name)
        axes[2].plot(res.time[sel], 1e3 * res.deformation[sel], lw=0.8, label=name)
    axes[0].set_ylabel("ẍ_b [m/s²]")
    axes[1].set_ylabel("ẍ_d [m/s²]")
    axes[2].set_ylabel("deformation x [mm]")
    axes[2].set_xlabel("time [s]")
    axes[0].set_title(f"ISO 7096 {em_class} random input (10 s excerpt)")
    for a in axes:
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right", fontsize=8)
    save(fig, "random_time.png")

    est, curve = h1
    band = (est.frequency >= 0.5) & (est.frequency <= 10.0)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    a1.semilogx(est.frequency[band], np.abs(est.h1[band]), color="C0", alpha=0.35, lw=0.8)
    good = band & (est.coherence >= 0.9)
    a1.semilogx(
        est.frequency[good],
        np.abs(est.h1[good]),
        ".",
        color="C0",
        ms=3,
        label="H1 from random run (γ² ≥ 0.9)",
    )
    a1.semilogx(curve.frequency, curve.magnitude, "o", ms=3, label="stepped sine")
    a1.set_ylabel("|T| [-]")
    a1.set_title(f"{curve.label}: H1 estimate vs stepped sine")
    a1.grid(True, which="both", alpha=0.3)
    a1.legend()
    a2.semilogx(est.frequency[band], est.coherence[band], color="C2", label="coherence γ²")
    a2.set_ylim(0, 1.05)
    a2.set_xlabel("frequency [Hz]")
    a2.set_ylabel("γ² [-]")
    a2.grid(True, which="both", alpha=0.3)
    a2.legend()
    save(fig, "h1_transmissibility.png")
    return files


def run_demo(out_dir: str | Path = "out", *, quick: bool = False, progress: bool = True) -> dict:
    """Run the demo, write figures, ``report.md`` and ``results.json`` to ``out_dir``."""
    t_start = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    nominal = load_params("paper_nominal")
    seats = {
        "600 N·s/m damper (paper simulation baseline)": passive_damper_baseline(nominal, 600.0),
        "conventional passive seat": load_params("passive_seat"),
    }
    freqs = np.geomspace(0.5, 10.0, 9 if quick else 25)
    duration = 30.0 if quick else 120.0
    em_class = "EM3"
    bar = _progress(2 * len(seats), progress)

    curves: list[TransmissibilityCurve] = []
    for label, params in seats.items():
        curves.append(stepped_sine_transmissibility(params, freqs, label=label))
        bar.update()
    d = seats["600 N·s/m damper (paper simulation baseline)"]
    m = d.driver_seat.m_d_kg + d.driver_seat.m_s_kg
    f_line = np.geomspace(0.5, 10.0, 200)
    analytic = (f_line, _analytic_1dof(f_line, m, d.suspension.k_s_N_per_m, 600.0))

    floor = excitation.iso7096(em_class, duration_s=duration, seed=1)
    runs = {}
    for label, params in seats.items():
        runs[label] = simulate(params, floor)
        if not runs[label].ok:
            raise RuntimeError(f"{label}: {runs[label].message}")
        bar.update()
    bar.close()
    ride = {label: ride_metrics(res) for label, res in runs.items()}
    ref = runs["conventional passive seat"]
    fs = ref.sample_rate_hz
    h1 = metrics.h1_transmissibility(
        ref.platform_acceleration,
        ref.driver_acceleration,
        fs,
        nperseg=int(fs * (10 if quick else 20)),
    )
    files = _plots(out, curves, analytic, runs, (h1, curves[1]), em_class)

    results = {
        "version": __version__,
        "quick": quick,
        "stepped_sine": {
            "acceleration_amplitude_m_per_s2": DEFAULT_ACCELERATION_M_PER_S2,
            "max_displacement_m": DEFAULT_MAX_DISPLACEMENT_M,
            "frequency_hz": freqs.tolist(),
            "curves": {
                c.label: {"magnitude": c.magnitude.tolist(), "peak": c.peak()} for c in curves
            },
        },
        "random": {
            "excitation": floor.name,
            "duration_s": duration,
            "metrics": {label: r.as_dict() for label, r in ride.items()},
        },
        "elapsed_s": time.perf_counter() - t_start,
    }
    (out / "results.json").write_text(json.dumps(results, indent=2))
    (out / "report.md").write_text(_report(results, curves, ride, files))
    return results


def _report(results: dict, curves, ride, files) -> str:
    lines = [
        f"# activeseat demo (version {results['version']})",
        "",
        "Passive baselines of the paper's seat, simulated with the nonlinear 2-DOF plant "
        "(math.md §1, §4) at 500 Hz with the fixed-step RK4 integrator.",
        "",
        "## Stepped-sine transmissibility",
        "",
        f"Driver over platform acceleration, {DEFAULT_ACCELERATION_M_PER_S2} m/s² "
        f"(at most {DEFAULT_MAX_DISPLACEMENT_M * 1e3:g} mm platform displacement), "
        f"{len(results['stepped_sine']['frequency_hz'])} frequencies from 0.5 to 10 Hz.",
        "",
        "| seat | peak T | at [Hz] | T(2 Hz) | T(2.75 Hz) | T(5 Hz) | T(8 Hz) |",
        "|---|---|---|---|---|---|---|",
    ]
    for c in curves:
        pk, fpk = c.peak()
        lines.append(
            f"| {c.label} | {pk:.3f} | {fpk:.2f} | {c.at(2.0):.3f} | {c.at(2.75):.3f} | "
            f"{c.at(5.0):.3f} | {c.at(8.0):.3f} |"
        )
    lines += [
        "",
        "![transmissibility](transmissibility.png)",
        "",
        "## Random input",
        "",
        f"{results['random']['excitation']}, {results['random']['duration_s']:g} s. "
        "Wk weighting (ISO 2631-1), SEAT = a_w,seat / a_w,platform (ISO 10326-1).",
        "",
        "| seat | a_w platform [m/s²] | a_w seat [m/s²] | SEAT | VDV seat [m/s^1.75] | "
        "crest factor | max abs x [mm] |",
        "|---|---|---|---|---|---|---|",
    ]
    for label, r in ride.items():
        lines.append(
            f"| {label} | {r.a_w_platform_m_per_s2:.3f} | {r.a_w_seat_m_per_s2:.3f} | "
            f"{r.seat:.3f} | {r.vdv_seat_m_per_s175:.2f} | {r.crest_factor_seat:.2f} | "
            f"{1e3 * r.max_abs_deformation_m:.1f} |"
        )
    lines += [
        "",
        "The H1 estimate is shown solid only where the coherence γ² ≥ 0.9: EM3 has little energy "
        "above about 5 Hz, so the random-input estimate is unreliable there; the stepped sine is "
        "the reference. The seat is nonlinear (friction), so T depends on the input level.",
        "",
    ]
    lines += [f"![{Path(f).stem}]({f})" for f in files if f != "transmissibility.png"]
    lines += ["", f"Elapsed: {results['elapsed_s']:.1f} s.", ""]
    return "\n".join(lines)


def summary_table(results: dict) -> str:
    """A one-screen text summary of :func:`run_demo` results."""
    rows = ["seat                                          peak T  @Hz    SEAT   a_w seat  VDV"]
    curves = results["stepped_sine"]["curves"]
    for label, met in results["random"]["metrics"].items():
        pk, fpk = curves[label]["peak"]
        rows.append(
            f"{label[:44]:<44}  {pk:6.3f} {fpk:5.2f}  {met['seat']:6.3f}  "
            f"{met['a_w_seat_m_per_s2']:7.3f}  {met['vdv_seat_m_per_s175']:5.2f}"
        )
    return "\n".join(rows)
