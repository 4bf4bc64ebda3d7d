#!/usr/bin/env python3
"""Ceres component fit vs. a ``scipy.optimize.least_squares`` twin of the same model.

The case is that of issue 5: the component fit (friction and Bouc–Wen hysteresis, math.md §4,
eqs. 42–43) of a 60 s, 1 kHz force–motion log. The log is made here, like the shipped ones, by
the project's simulator (tools/make_rig_logs.py: its true plant, sensors and noise model) driven
by a 0.8–6 Hz log sweep; it records the measured rate, so no differentiator is involved.

The twin is an independent re-implementation of the model and residual of
cpp/ident/component_fit.cpp with the default free set (f_c, v_ε, c_h, α, β, γ; A = 1, n = 1,
k0 = 0, f0 = 0 fixed):

    r_k = f_c·tanh(ẋ_k/v_ε) + c_h·ẋ_k + α·z_k − F_k,
    ż = ẋ − β·|ẋ|·z − γ·ẋ·|z|,  z(t_0) = 0,

with z advanced by one classical RK4 step per sample interval and ẋ at the half step from the
four-point Catmull–Rom interpolant of the rate samples (linear in the first and last interval).
Both solvers start from the same point (the defaults of DefaultComponentParameters, from
paper_nominal), work on the same bounds and on the same scaled variables θ = p/scale (SciPy:
``x_scale``), and minimise the same cost ½·Σr². SciPy runs its bounded trust-region reflective
method with a 2-point finite-difference Jacobian and its default tolerances (1e-8, looser than
Ceres' 1e-14/1e-12, in SciPy's favour); Ceres runs Levenberg–Marquardt with autodiff through the
integrator. The C++ time is FitResult.wall_time_s, which also includes the covariance and
validation statistics that the twin does not compute.

Before timing, the twin's residual is checked against the C++ model (predict_component) at the
same parameters; the exit status is 1 only if they disagree. Timings are medians of several runs
on a possibly shared machine; nothing here asserts on time.

    .venv/bin/python bench/bench_ident_vs_scipy.py           # default run (~1 min)
    .venv/bin/python bench/bench_ident_vs_scipy.py --quick   # 10 s log, one SciPy run
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import scipy
from scipy.optimize import least_squares

import activeseat as aseat
from activeseat import excitation as ex
from activeseat import identify

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import make_rig_logs  # noqa: E402

RATE_HZ = 1000.0
FREE = ("f_c_N", "v_eps_m_per_s", "c_h_N_s_per_m", "alpha_N_per_m", "beta_per_m", "gamma_per_m")
AGREEMENT_TOLERANCE = 1e-9  # max |F_twin − F_C++| / max |F|


def make_log(duration_s: float):
    plant = make_rig_logs.true_plant()
    truth = make_rig_logs.true_values(plant)
    sweep = ex.log_sweep(
        0.8,
        6.0,
        acceleration_amplitude_m_per_s2=1.5,
        duration_s=duration_s,
        fade_in_s=1.0,
        fade_out_s=1.0,
    )
    text = f"log sweep 0.8-6 Hz, 1.5 m/s², {duration_s:g} s"
    log = make_rig_logs.component_log(
        plant, truth, "bench_component", sweep, text, RATE_HZ, duration_s, 31
    )
    return log, text


def fine_rate(v: np.ndarray) -> np.ndarray:
    """Rates at the half steps t_k + h/2 (Catmull–Rom inside, linear in the end intervals)."""
    mid = 0.5 * (v[:-1] + v[1:])
    p0, p1, p2, p3 = v[:-3], v[1:-2], v[2:-1], v[3:]
    t = 0.5
    mid[1:-1] = 0.5 * (
        2.0 * p1
        + (-p0 + p2) * t
        + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t * t
        + (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * t**3
    )
    return mid


class Twin:
    """The component model's residual in NumPy/Python (the z recursion is a Python loop)."""

    def __init__(self, time_s, rate, force, scales):
        self.v = np.asarray(rate, dtype=float)
        self.f = np.asarray(force, dtype=float)
        self.h = np.diff(np.asarray(time_s, dtype=float)).tolist()
        self.v_list = self.v.tolist()
        self.vm_list = fine_rate(self.v).tolist()
        self.scales = np.asarray(scales, dtype=float)
        self.evaluations = 0

    def hysteresis(self, beta: float, gamma: float) -> np.ndarray:
        v, vm, hs = self.v_list, self.vm_list, self.h
        z = 0.0
        out = [0.0] * len(v)
        for k, h in enumerate(hs):
            v0, v1, m = v[k], v[k + 1], vm[k]
            a0, am, a1 = abs(v0), abs(m), abs(v1)
            k1 = v0 - beta * a0 * z - gamma * v0 * abs(z)
            z2 = z + 0.5 * h * k1
            k2 = m - beta * am * z2 - gamma * m * abs(z2)
            z3 = z + 0.5 * h * k2
            k3 = m - beta * am * z3 - gamma * m * abs(z3)
            z4 = z + h * k3
            k4 = v1 - beta * a1 * z4 - gamma * v1 * abs(z4)
            z = z + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            out[k + 1] = z
        return np.asarray(out)

    def force(self, p) -> np.ndarray:
        f_c, v_eps, c_h, alpha, beta, gamma = p
        z = self.hysteresis(beta, gamma)
        return f_c * np.tanh(self.v / v_eps) + c_h * self.v + alpha * z

    def residual(self, theta) -> np.ndarray:
        self.evaluations += 1
        return self.force(np.asarray(theta) * self.scales) - self.f


def machine_line():
    cpu = platform.processor() or "?"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    return (
        f"{cpu}, {os.cpu_count()} logical CPUs; Python {platform.python_version()}, "
        f"NumPy {np.__version__}, SciPy {scipy.__version__}, activeseat {aseat.__version__}; "
        f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}"
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="short run: 10 s log, one run each")
    ap.add_argument("--seconds", type=float, help="log duration [s] (default 60)")
    ap.add_argument("--repeats", type=int, help="timed C++ repetitions (median reported)")
    ap.add_argument("--scipy-repeats", type=int, help="timed SciPy repetitions (median)")
    ap.add_argument("--json", help="also write the results to this JSON file")
    a = ap.parse_args(argv)
    seconds = a.seconds or (10.0 if a.quick else 60.0)
    reps = a.repeats or (1 if a.quick else 5)
    scipy_reps = a.scipy_repeats or 1

    print("# Ceres component fit vs. SciPy least_squares twin")
    print(f"machine: {machine_line()}")
    log, text = make_log(seconds)
    truth = log.metadata["true_values"]
    n = len(log.data)
    print(f"log: {text}, {RATE_HZ:g} Hz, {n} samples, with measured rate and sensor noise")

    defaults = {p.name: p for p in identify.default_component_parameters()}
    free_defaults = [defaults[name] for name in FREE]
    free_set = {p.name for p in defaults.values() if not p.fixed}
    if free_set != set(FREE):
        print(
            f"the default free set changed ({sorted(free_set)}); update the twin", file=sys.stderr
        )
        return 1
    scales = np.array([p.scale for p in free_defaults])
    start = np.array([p.value for p in free_defaults])
    lower = np.array([p.lower for p in free_defaults]) / scales
    upper = np.array([p.upper for p in free_defaults]) / scales
    twin = Twin(log.column("time"), log.column("deformation_rate"), log.column("force"), scales)

    # Agreement of the two residuals at the start and at the truth.
    worst = 0.0
    for label, values in (("start", start), ("truth", [truth[k] for k in FREE])):
        full = {k: p.value for k, p in defaults.items()} | dict(zip(FREE, values, strict=True))
        probe = identify.FitResult(
            status=identify.FitStatus.converged,
            message="probe",
            model="component",
            params=full,
            std_errors={},
            fixed={},
            free_names=list(FREE),
            covariance=np.zeros((0, 0)),
            correlation=np.zeros((0, 0)),
            unidentifiable=[],
            stats={"substeps": 1, "rate_half_window": 5},
        )
        f_cpp = identify.predict_component(log, probe)["force"]
        f_twin = twin.force(np.asarray(values, dtype=float))
        rel = float(np.max(np.abs(f_twin - f_cpp)) / np.max(np.abs(f_cpp)))
        worst = max(worst, rel)
        print(f"twin vs C++ model force at the {label}: max diff / max |F| = {rel:.3g}")
    ok = worst < AGREEMENT_TOLERANCE
    print(f"agreement tolerance {AGREEMENT_TOLERANCE:g} -> {'PASS' if ok else 'FAIL'}")

    # Ceres (C++): median of `reps` fits from the default start, one start, no progress bar.
    cpp_runs = []
    for _ in range(reps):
        t0, c0 = time.perf_counter(), time.process_time()
        res = identify.fit_component(log, num_starts=1, progress=False)
        cpp_runs.append((res.wall_time_s, time.perf_counter() - t0, time.process_time() - c0))
    cpp_wall = statistics.median(r[0] for r in cpp_runs)
    cpp_outer = statistics.median(r[1] for r in cpp_runs)
    cpp_cpu = statistics.median(r[2] for r in cpp_runs)

    # SciPy twin: same start, bounds, scaling and cost.
    sp_runs = []
    for _ in range(scipy_reps):
        twin.evaluations = 0
        t0, c0 = time.perf_counter(), time.process_time()
        sol = least_squares(
            twin.residual,
            start / scales,
            bounds=(lower, upper),
            method="trf",
            jac="2-point",
            x_scale=1.0,
        )
        sp_runs.append((time.perf_counter() - t0, time.process_time() - c0, sol, twin.evaluations))
    sp_wall = statistics.median(r[0] for r in sp_runs)
    sp_cpu = statistics.median(r[1] for r in sp_runs)
    sol, evals = sp_runs[0][2], sp_runs[0][3]
    sp_params = sol.x * scales
    sp_cost = float(sol.cost)

    print(f"\n## Fits from the default start ({reps} C++ runs, {scipy_reps} SciPy runs; medians)\n")
    print("| solver | final cost ½Σr² [N²] | wall s | CPU s | iterations | residual evaluations |")
    print("|---|---|---|---|---|---|")
    print(
        f"| Ceres LM, autodiff (C++) | {res.cost:.10g} | {cpp_wall:.4g} | {cpp_cpu:.4g} "
        f"| {res.iterations} | – |"
    )
    print(
        f"| SciPy least_squares trf, 2-point FD | {sp_cost:.10g} | {sp_wall:.4g} | {sp_cpu:.4g} "
        f"| {sol.nfev} nfev, {sol.njev} njev | {evals} |"
    )
    print(f"\nC++ wall including the Python call and record conversion: {cpp_outer:.4g} s")
    print(f"status: Ceres {res.status.name} ({res.message}); SciPy status {sol.status}")

    print("\n| parameter | true | Ceres | Ceres std error | SciPy |")
    print("|---|---|---|---|---|")
    for name, v_sp in zip(FREE, sp_params, strict=True):
        print(
            f"| {name} | {truth[name]:.6g} | {res.params[name]:.6g} "
            f"| {res.std_errors[name]:.3g} | {v_sp:.6g} |"
        )

    ratio = sp_wall / cpp_wall
    rel_cost = (res.cost - sp_cost) / sp_cost
    print(
        f"\nTime ratio SciPy / Ceres (wall): {ratio:.4g}x (CPU: {sp_cpu / cpp_cpu:.4g}x); "
        f"cost Ceres − SciPy = {res.cost - sp_cost:.4g} N² ({rel_cost:+.3g} relative)"
    )
    print(
        f"Goals (informational, not asserted): >= 20x faster: {ratio:.4g}x "
        f"({'met' if ratio >= 20 else 'not met'}); equal or lower cost: "
        f"{'met' if res.cost <= sp_cost * (1 + 1e-9) else 'not met'}; Ceres <= 2 s: "
        f"{cpp_wall:.3g} s ({'met' if cpp_wall <= 2.0 else 'not met'})"
    )
    print(
        f"machine load after the run: {' '.join(f'{v:.2f}' for v in os.getloadavg())} "
        "(timings on a shared machine are noisy; nothing is asserted on them)"
    )
    if a.json:
        with open(a.json, "w") as f:
            json.dump(
                {
                    "machine": machine_line(),
                    "log": text,
                    "samples": n,
                    "agreement_rel": worst,
                    "ceres": {"cost": res.cost, "wall_s": cpp_wall, "cpu_s": cpp_cpu},
                    "scipy": {"cost": sp_cost, "wall_s": sp_wall, "cpu_s": sp_cpu, "nfev": evals},
                    "ratio_wall": ratio,
                },
                f,
                indent=2,
                default=float,
            )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
