#!/usr/bin/env python3
"""What limits the deformation-scheduled law K(σ) (issue 13): measured, not argued.

Three parts, each printing a Markdown table (docs/scheduled_law.md quotes them):

``tradeoff``
    The scheduled design of ``DesignController`` for several comfort-target weights w (the
    weight of the σ = 1 target in the objective of the scheduled Theorem-2 pass), against the
    shipped constant-K default and the conventional seat: R(2.5–3 Hz) on the fundamental and on
    the total r.m.s., and, worst over seeds 1–5 of 60 s records, end-stop impacts and peak |x| on
    random 0.5/1/2 m/s², ISO 7096 EM3/EM5 (with VDV and SEAT against the seat) and half-sine
    shocks, and the "harm": the largest VDV or SEAT ratio to the constant-K law over the runs
    where the constant-K law never touches the end stop.
``lyapunov``
    Why the frontier exists. For the pair (K_iso, K_iso + t·Δ), Δ = (−100 V/m, −40 V·s/m, 0, 0)
    (the hand-tuned probe of the issue) and the design model's ρ vertices: the largest decay t*
    of a common quadratic Lyapunov function (delay-free: a necessary condition for the level-1
    certificate, which adds the delay and the H∞ terms), and of an affine parameter-dependent
    one P(σ) = P0 + σP1 for |σ̇| ≤ ν (gridded in σ: necessary for that P(σ)). t* > 0 ⇔ exists.
``rate``
    |σ̇| of the shipped scheduled law in closed loop on EM3/EM5: the rate bound a
    parameter-dependent certificate would need.

Run from the repository root (cvxpy, a test dependency, for ``lyapunov``):
    .venv/bin/python tools/schedule_limits.py tradeoff lyapunov rate
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from activeseat import _core, excitation, load_params, simulate, synthesis
from activeseat.experiments import stepped_sine_transmissibility
from activeseat.reproduce.controllers import _adaptive
from activeseat.stroke_study import StrokeCase, StrokeSettings, run_stroke_study

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "data" / "controllers" / "default.toml"
SCHEDULED = ROOT / "data" / "controllers" / "scheduled.toml"
BAND_HZ = (2.5, 2.75, 3.0)
PROBE_DELTA = np.array([-100.0, -40.0, 0.0, 0.0])


def scheduled_design(weight: float, out: Path):
    """The scheduled default design with comfort-target weight ``weight`` (no level-3 run)."""
    options = synthesis.DesignOptions(
        mode=synthesis.DesignMode.scheduled, comfort_target_weight=weight, certify_full_box=False
    )
    design = synthesis.synthesize("paper_nominal", None, options, posterior=False, progress=False)
    if not design.ok:
        raise RuntimeError(f"w = {weight:g}: {design.design.message}")
    f = synthesis.controller_file(design, "paper_nominal")
    _core.save_controller_file(f, str(out))
    return _core.load_controller_file(str(out))


def tradeoff(weights: list[float]) -> None:
    nom, seat = load_params("paper_nominal"), load_params("passive_seat")
    ctl = {"constant-K (default)": _core.load_controller_file(str(DEFAULT))}
    with tempfile.TemporaryDirectory() as tmp:
        for w in weights:
            ctl[f"K(σ), w = {w:g}"] = scheduled_design(w, Path(tmp) / f"w{w:g}.toml")
    settings = StrokeSettings(
        random_levels_m_per_s2=(0.5, 1.0, 2.0),
        em_classes=("EM3", "EM5"),
        shock_peaks_g=(1.0, 1.5, 2.0),
        seeds=(1, 2, 3, 4, 5),
        duration_s=60.0,
        noise=False,
    )
    cases = [StrokeCase("seat", seat)]
    cases += [StrokeCase(k, nom, _adaptive(f.controller)) for k, f in ctl.items()]
    t0 = time.perf_counter()
    st = run_stroke_study(cases, settings)
    c_seat = stepped_sine_transmissibility(seat, BAND_HZ)
    const = next(iter(ctl))
    print(
        "| design | R fund. [%] | R r.m.s. [%] | rnd 2: impacts / peak x | EM3: impacts / x / "
        "VDV / SEAT | EM5: impacts / x / VDV / SEAT | shocks 1–2 g: impacts / x | harm |"
    )
    print("|---" * 8 + "|")
    for k, f in ctl.items():
        c = stepped_sine_transmissibility(nom, BAND_HZ, controller_factory=_adaptive(f.controller))
        r_f = np.min(100 * (1 - c.magnitude / c_seat.magnitude))
        r_r = np.min(100 * (1 - c.rms_ratio / c_seat.rms_ratio))

        def worst(label, design=k):
            ps = st.per_seed(label, design)
            return sum(m["impact_count"] for m in ps), 1e3 * max(m["peak_abs_x_m"] for m in ps)

        def ratio(label, metric, k=k):
            pairs = zip(st.per_seed(label, k), st.per_seed(label, "seat"), strict=True)
            return max(a[metric] / b[metric] for a, b in pairs)

        em = []
        for cls in ("EM3", "EM5"):
            n, x = worst(cls)
            em.append(
                f"{n} / {x:.1f} mm / {ratio(cls, 'vdv_m_per_s175'):.2f} / {ratio(cls, 'seat'):.2f}"
            )
        shocks = [worst(f"shock {g:g} g") for g in settings.shock_peaks_g]
        harm = [
            max(a["vdv_m_per_s175"] / b["vdv_m_per_s175"], a["seat"] / b["seat"])
            for inp in st.inputs
            if inp.kind != "shock"
            for a, b in zip(st.per_seed(inp.label, k), st.per_seed(inp.label, const), strict=True)
            if b["impact_count"] == 0
        ]
        n2, x2 = worst("random 2 m/s²")
        print(
            f"| {k} | {r_f:.1f} | {r_r:.1f} | {n2} / {x2:.1f} mm | {em[0]} | {em[1]} | "
            f"{sum(s[0] for s in shocks)} / {max(s[1] for s in shocks):.1f} mm | "
            f"{max(harm):.2f} |"
        )
    print(
        f"\n({len(ctl) + 1} designs × {len(st.inputs)} inputs in {time.perf_counter() - t0:.0f} s)"
    )


def _max_decay(systems, gains, S, nu=None):
    """max t s.t. sym(A_cl'P + P A_cl (± ν P1)) ⪯ −t I over the systems and the gain set, P ⪰ 0,
    normalised by its trace; ``nu`` None: one P (common), else P(σ) = P0 + σ P1 over an 11-point
    σ grid between gains[0] (σ = 1) and gains[1] (σ = 0)."""
    import cvxpy as cp

    n = 4
    sym = lambda M: (M + M.T) / 2  # noqa: E731
    t = cp.Variable()
    if nu is None:
        P = cp.Variable((n, n), symmetric=True)
        cons = [P >> 0, cp.trace(P) == 1]
        for s in systems:
            for K in gains:
                A = s.A + s.B @ (K.reshape(1, n) @ S)
                cons.append(sym(A.T @ P + P @ A) << -t * np.eye(n))
    else:
        P0 = cp.Variable((n, n), symmetric=True)
        P1 = cp.Variable((n, n), symmetric=True)
        cons = [P0 >> 0, P0 + P1 >> 0, cp.trace(P0) + cp.trace(P0 + P1) == 2]
        Kc, Ks = gains
        for s in systems:
            A_s = s.A + s.B @ (Ks.reshape(1, n) @ S)
            A_1 = s.B @ ((Kc - Ks).reshape(1, n) @ S)
            for sg in np.linspace(0.0, 1.0, 11):
                A, P = A_s + sg * A_1, P0 + sg * P1
                for r in (nu, -nu):
                    cons.append(sym(A.T @ P + P @ A + r * P1) << -t * np.eye(n))
    prob = cp.Problem(cp.Maximize(t), cons)
    try:
        prob.solve(solver="CLARABEL")
    except cp.error.SolverError:
        prob.solve(solver="SCS", eps=1e-9, max_iters=200000)
    return float(t.value) if t.value is not None else -np.inf


def lyapunov() -> None:
    sys.path.insert(0, str(ROOT / "tests" / "python"))
    import lmi_reference as L

    spec = L.nominal_spec()
    systems = [L.scale(s, spec) for s in L.vertices(spec)]
    S = np.diag(spec.S)
    Kc = np.asarray(_core.load_controller_file(str(DEFAULT)).controller.K)
    f = _core.load_controller_file(str(SCHEDULED)).controller
    print(f"design-model vertices: {len(systems)} (ρ ∈ {L.rho_bounds(spec)})\n")
    print("| pair | common P: t* | P(σ), ν = 0.1 /s | ν = 1 /s | ν = 10 /s | ν = 100 /s |")
    print("|---|---|---|---|---|---|")
    pairs = [("shipped K(σ): (K, K_stroke)", np.asarray(f.K), np.asarray(f.K_stroke))]
    pairs += [(f"(K_iso, K_iso + {s:g}·Δ)", Kc, Kc + s * PROBE_DELTA) for s in (0.01, 0.1, 0.3, 1)]
    for name, a, b in pairs:
        cells = [f"{_max_decay(systems, (a, b), S):.2e}"]
        cells += [f"{_max_decay(systems, (a, b), S, nu):.2e}" for nu in (0.1, 1.0, 10.0, 100.0)]
        print(f"| {name} | " + " | ".join(cells) + " |")


def rate() -> None:
    c = _core.load_controller_file(str(SCHEDULED)).controller
    nom = load_params("paper_nominal")
    b, p, a_p = c.schedule_width_m, c.schedule_exponent, c.stopping_deceleration_m_per_s2
    print("| input | seed | min σ | time σ < 0.9 [%] | \\|σ̇\\| median | p99 | max [1/s] |")
    print("|---|---|---|---|---|---|---|")
    for cls in ("EM3", "EM5"):
        for seed in (1, 2, 3, 4, 5):
            exc = excitation.iso7096(cls, duration_s=60.0, seed=seed)
            res = simulate(_core.SeatPlant(nom), exc, _adaptive(c)(), t_end_s=62.0)
            x = np.asarray(res.deformation)
            v = np.gradient(x, res.time)
            sig = np.exp(-((np.abs(x + v * np.abs(v) / (2 * a_p)) / b) ** p))
            sd = np.abs(np.diff(sig)) / np.diff(res.time)
            print(
                f"| {cls} | {seed} | {sig.min():.3f} | {100 * np.mean(sig < 0.9):.1f} | "
                f"{np.median(sd):.2f} | {np.percentile(sd, 99):.1f} | {sd.max():.1f} |"
            )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("parts", nargs="+", choices=["tradeoff", "lyapunov", "rate"])
    ap.add_argument("--weights", type=float, nargs="+", default=[1, 3, 10, 30, 100])
    args = ap.parse_args(argv)
    for part in args.parts:
        print(f"\n## {part}\n")
        {"tradeoff": lambda: tradeoff(args.weights), "lyapunov": lyapunov, "rate": rate}[part]()
    return 0


if __name__ == "__main__":
    sys.exit(main())
