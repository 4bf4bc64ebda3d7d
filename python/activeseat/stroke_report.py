"""Targets, tables and the Pareto figure of the stroke-safety section (``stroke_study``).

``stroke_headline`` turns a ``StrokeStudy`` and the stepped-sine curves into the rows of the
headline table of issue 13, each with its target, the measured value and whether it is met.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: Stroke limit the targets are stated against [m] (x_max of the design, math.md §5).
X_MAX_M = 0.040
#: Peak actuator force allowed everywhere [N] (F_max, math.md §5).
F_MAX_N = 400.0


def _row(name: str, target: str, value: str, met: bool) -> dict:
    return {"name": name, "target": target, "value": value, "met": bool(met)}


def _by_kind(study, kind: str):
    return [i for i in study.inputs if i.kind == kind]


def stroke_headline(
    study, *, new: str, seat: str, constant_k: str, fixed: str, curves: dict | None = None
) -> list[dict]:
    """The stroke and comfort targets of issue 13 for design ``new`` against the conventional
    seat ``seat``, the paper's constant-K design ``constant_k`` and the ρ ≡ 1 design ``fixed``
    (labels of ``study.designs``). ``curves`` (label → TransmissibilityCurve, with ``rms_ratio``)
    adds the transmissibility targets. Values are worst cases over the seeds."""
    rows = []
    w = study.worst
    if curves is not None and new in curves and seat in curves:
        c_new, c_seat = curves[new], curves[seat]
        f = np.asarray(c_new.frequency)
        band = (f >= 2.5 - 1e-9) & (f <= 3.0 + 1e-9)
        r_fund = 100.0 * (c_seat.magnitude - c_new.magnitude) / c_seat.magnitude
        r_rms = 100.0 * (c_seat.rms_ratio - c_new.rms_ratio) / c_seat.rms_ratio
        rows.append(
            _row(
                "R(2.5–3 Hz) vs conventional seat, fundamental",
                "≥ 75 %",
                f"{r_fund[band].min():.1f}–{r_fund[band].max():.1f} %",
                r_fund[band].min() >= 75.0,
            )
        )
        rows.append(
            _row(
                "R(2.5–3 Hz) vs conventional seat, total r.m.s.",
                "≥ 70 %",
                f"{r_rms[band].min():.1f}–{r_rms[band].max():.1f} %",
                r_rms[band].min() >= 70.0,
            )
        )
        hi = (f >= 4.0 - 1e-9) & (f <= 10.0 + 1e-9)
        excess = c_new.rms_ratio[hi] - c_seat.rms_ratio[hi]
        if excess.size:  # the curves have points in 4–10 Hz
            k = int(np.argmax(excess))
            rows.append(
                _row(
                    "T(f) total r.m.s. ≤ conventional seat at 4–10 Hz",
                    "at every frequency",
                    f"worst {f[hi][k]:.2g} Hz: {c_new.rms_ratio[hi][k]:.3f} vs "
                    f"{c_seat.rms_ratio[hi][k]:.3f}",
                    bool(np.all(excess <= 0.0)),
                )
            )
    rnd = [i for i in _by_kind(study, "random") if i.level <= 2.0 + 1e-9]
    if rnd:
        xs = [w(i.label, new)["peak_abs_x_m"] for i in rnd]
        es = [w(i.label, new)["end_stop_time_percent"] for i in rnd]
        rows.append(
            _row(
                "random 0.5–10 Hz up to 2 m/s²: no end-stop contact, peak |x| ≤ 40 mm",
                "0 % contact, ≤ 40 mm (worst seed, every level)",
                f"max contact {max(es):.2f} %, max peak |x| {1e3 * max(xs):.1f} mm",
                max(es) == 0.0 and max(xs) <= X_MAX_M,
            )
        )
    for cls in ("EM3", "EM5"):
        if cls not in [i.label for i in _by_kind(study, "em")]:
            continue
        m = w(cls, new)
        rows.append(
            _row(
                f"{cls}: no end-stop contact, peak |x| ≤ 40 mm",
                "0 % contact, ≤ 40 mm (worst seed)",
                f"contact {m['end_stop_time_percent']:.2f} %, peak |x| "
                f"{1e3 * m['peak_abs_x_m']:.1f} mm",
                m["end_stop_time_percent"] == 0.0 and m["peak_abs_x_m"] <= X_MAX_M,
            )
        )
        for metric, name, bound in (("vdv_m_per_s175", "VDV", 0.6), ("seat", "SEAT", 0.5)):
            ratios = [
                a[metric] / b[metric]
                for a, b in zip(study.per_seed(cls, new), study.per_seed(cls, seat), strict=True)
            ]
            rows.append(
                _row(
                    f"{cls}: {name} ≤ {bound:g}× conventional seat",
                    f"≤ {bound:g} (worst seed)",
                    f"{max(ratios):.3f}",
                    max(ratios) <= bound,
                )
            )
    shocks = _by_kind(study, "shock")
    if shocks:
        upto = [i for i in shocks if i.level <= 1.5 + 1e-9]
        es = [w(i.label, new)["end_stop_time_percent"] for i in upto]
        rows.append(
            _row(
                "half-sine shocks up to 1.5 g: no end-stop contact",
                "0 impacts",
                f"{sum(w(i.label, new)['impact_count'] for i in upto)} impacts "
                f"(max contact {max(es):.2f} %)",
                max(es) == 0.0,
            )
        )
        worse = [
            (i.label, w(i.label, new)["peak_abs_x_m"], w(i.label, fixed)["peak_abs_x_m"])
            for i in shocks
            if i.level <= 2.0 + 1e-9
        ]
        bad = [x for x in worse if x[1] > x[2] + 1e-6]
        rows.append(
            _row(
                "half-sine shocks up to 2 g: peak |x| ≤ the ρ ≡ 1 design's",
                "at every amplitude",
                "; ".join(f"{lab}: {1e3 * a:.1f} vs {1e3 * b:.1f} mm" for lab, a, b in worse),
                not bad,
            )
        )
    # No harm in ordinary running: where the constant-K law never touches the end stop.
    ratios = []
    for inp in study.inputs:
        if inp.kind == "shock":
            continue
        pairs = zip(
            study.per_seed(inp.label, new), study.per_seed(inp.label, constant_k), strict=True
        )
        for a, b in pairs:
            if a.get("ok") and b.get("ok") and b["end_stop_time_percent"] == 0.0:
                ratios.append(
                    (max(a["seat"] / b["seat"], a["vdv_m_per_s175"] / b["vdv_m_per_s175"]), inp)
                )
    if ratios:
        worst_ratio, worst_inp = max(ratios, key=lambda r: r[0])
        rows.append(
            _row(
                "no harm: SEAT and VDV within 10 % of the constant-K law where it never touches",
                "≤ 1.10× (every such input and seed)",
                f"worst {worst_ratio:.3f}× ({worst_inp.label}; {len(ratios)} runs)",
                worst_ratio <= 1.10,
            )
        )
    forces = [w(i.label, new)["peak_force_N"] for i in study.inputs]
    steps = [w(i.label, new)["max_command_step_V"] for i in study.inputs]
    rows.append(
        _row(
            "peak |F_a| ≤ 400 N everywhere",
            "≤ 400 N",
            f"{max(forces):.0f} N (largest command step {max(steps):.3f} V)",
            max(forces) <= F_MAX_N * (1 + 1e-9),
        )
    )
    return rows


def noise_table(study, designs: list[str]) -> list[dict]:
    """Per design: the change of a_w, SEAT and VDV with sensor noise (worst input) and the
    command's r.m.s. above 20 Hz (largest over the inputs)."""
    if "noisy" not in study.runs:
        return []
    out = []
    for d in designs:
        changes = {"a_w_m_per_s2": [], "seat": [], "vdv_m_per_s175": []}
        hf = []
        for inp in study.inputs:
            a, b = study.worst(inp.label, d), study.worst(inp.label, d, noise=True)
            if not (a.get("ok") and b.get("ok")):
                continue
            for k in changes:
                changes[k].append(100.0 * (b[k] - a[k]) / a[k] if a[k] > 0 else 0.0)
            hf.append(b["command_rms_above_20hz_V"])
        out.append(
            {
                "design": d,
                "max_a_w_change_percent": max(changes["a_w_m_per_s2"], default=float("nan")),
                "max_seat_change_percent": max(changes["seat"], default=float("nan")),
                "max_vdv_change_percent": max(changes["vdv_m_per_s175"], default=float("nan")),
                "max_command_rms_above_20hz_V": max(hf, default=float("nan")),
            }
        )
    return out


def pareto_figure(study, out: Path, name: str = "stroke_pareto.png") -> str:
    """SEAT against peak |x| (worst seed) for the random levels and EM classes, one curve per
    design, marker size growing with the end-stop time; x_max drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    for ax, kind, title in (
        (axes[0], "random", "band-limited random 0.5–10 Hz, 0.25–2 m/s²"),
        (axes[1], "em", "ISO 7096 EM classes"),
    ):
        inps = _by_kind(study, kind)
        for d in study.designs:
            rows = [study.worst(i.label, d) for i in inps]
            rows = [r for r in rows if r.get("ok")]
            if not rows:
                continue
            x = [1e3 * r["peak_abs_x_m"] for r in rows]
            y = [r["seat"] for r in rows]
            s = [20 + 40 * min(5.0, r["end_stop_time_percent"]) for r in rows]
            (line,) = ax.plot(x, y, "-", lw=1, alpha=0.7, label=d)
            ax.scatter(x, y, s=s, color=line.get_color(), alpha=0.8)
        ax.axvline(1e3 * X_MAX_M, color="k", ls="--", lw=1, label="x_max = 40 mm")
        ax.set_xlabel("peak |x| (worst seed) [mm]")
        ax.set_ylabel("SEAT (Wk) [-]")
        ax.set_title(f"{title}\n(marker size grows with end-stop time)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(out / name, dpi=110)
    plt.close(fig)
    return name


def report_section(study, headline_rows: list[dict], noise_rows: list[dict]) -> str:
    """The markdown of the stroke-safety section."""
    lines = ["## Stroke safety (the deformation-scheduled law)", ""]
    lines.append(
        f"Worst of seeds {', '.join(str(s) for s in study.settings.seeds)}; records of "
        f"{study.settings.duration_s:g} s. Contact is |x| beyond x_max + clearance. The targets "
        "are those of the scheduled law K(σ) (`data/controllers/scheduled.toml`); the shipped "
        "default stays the paper's constant-K law while these targets are not met."
    )
    lines += ["", "| target | required | measured | |", "|---|---|---|---|"]
    for r in headline_rows:
        lines.append(
            f"| {r['name']} | {r['target']} | {r['value']} | {'met' if r['met'] else 'NOT MET'} |"
        )
    lines += [
        "",
        "| input | design | peak \\|x\\| [mm] | end-stop [%] | impacts | a_w [m/s²] |"
        " SEAT | VDV [m/s^1.75] | peak F [N] | max Δu [V] |",
        "|---" * 10 + "|",
    ]
    for inp in study.inputs:
        for d in study.designs:
            m = study.worst(inp.label, d)
            if not m.get("ok"):
                lines.append(f"| {inp.label} | {d} | failed: {m['message']} |||||||| ")
                continue
            lines.append(
                f"| {inp.label} | {d} | {1e3 * m['peak_abs_x_m']:.1f} | "
                f"{m['end_stop_time_percent']:.2f} | {m['impact_count']} | "
                f"{m['a_w_m_per_s2']:.3f} | {m['seat']:.3f} | {m['vdv_m_per_s175']:.3f} | "
                f"{m['peak_force_N']:.0f} | {m['max_command_step_V']:.3f} |"
            )
    if noise_rows:
        lines += [
            "",
            "With sensor noise (σ = 10 µm per laser sensor, 0.05 m/s² per "
            "accelerometer), largest change over the inputs:",
            "",
            "| design | Δa_w [%] | ΔSEAT [%] | ΔVDV [%] | command r.m.s. > 20 Hz [V] |",
            "|---|---|---|---|---|",
        ]
        for r in noise_rows:
            lines.append(
                f"| {r['design']} | {r['max_a_w_change_percent']:+.1f} | "
                f"{r['max_seat_change_percent']:+.1f} | {r['max_vdv_change_percent']:+.1f} | "
                f"{r['max_command_rms_above_20hz_V']:.3f} |"
            )
    return "\n".join(lines) + "\n"
