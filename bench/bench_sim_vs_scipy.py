#!/usr/bin/env python3
"""C++ simulator vs. a NumPy/SciPy ``solve_ivp`` twin of the same model: agreement and speed.

The scenario is that of ``bench/bench_simulator.cpp``: the full nonlinear 2-DOF plant of
``paper_nominal`` (scissor elastic force and k_u(h), smooth tanh friction, Bouc–Wen, end stops,
30 Hz actuator low-pass), a constant 10 ms actuation delay and DeformationFeedbackController
(k_x = 20 V/m, k_ẋ = −8 V·s/m, k_sky = −15 V·s/m) at 500 Hz.

The twin below is an independent re-implementation of the equations (cpp/plant/seat_plant.cpp,
scissor.hpp, bouc_wen.hpp, friction.hpp), of the sample loop (cpp/sim/simulator.cpp: sensors formed
before the step, zero-order hold, command u_k computed at t_k arrives at t_k + τ) and of the
controller (cpp/runtime/deformation_feedback_controller.cpp). It reads only parameter *values* from
the C++ side. Each sample interval (split at a delayed-command arrival, if one falls inside) is one
``solve_ivp`` call, as a SciPy user would write it.

The excitation is the band-limited random record of the C++ benchmark, which both sides evaluate
exactly: it is a SampledExcitation (piecewise-linear acceleration integrated exactly), and the twin
reads its node values and evaluates the same cubic in Python.

Timing: every case is run several times and the median wall time is reported; SciPy is slow, so it
simulates a shorter span (``--scipy-seconds``) and all speeds are given per simulated second
(real-time factor = simulated s / wall s). The machine may be shared; nothing here asserts on time.
The exit status is 1 only if the twin and the C++ simulator disagree.

    .venv/bin/python bench/bench_sim_vs_scipy.py           # default run (~1 min)
    .venv/bin/python bench/bench_sim_vs_scipy.py --quick   # short smoke run (~5 s)
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import sys
import time
from collections import deque

import numpy as np
import scipy
from scipy.integrate import solve_ivp

import activeseat as aseat
from activeseat import _core
from activeseat import excitation as ex

SAMPLE_TIME_S = 0.002  # 500 Hz controller
DELAY_S = 0.010  # constant actuation delay
EXCITATION_DURATION_S = 100.0  # as bench_simulator.cpp
CONTROLLER_GAINS = {"k_x_V_per_m": 20.0, "k_xdot_V_s_per_m": -8.0, "k_skyhook_V_s_per_m": -15.0}
AGREEMENT_TOLERANCE = 1e-3  # max |Δx| / max |x|


# ---------------------------------------------------------------------------------------------
# Excitation: a C++ object for the simulator and an exact NumPy/Python evaluator for the twin.
# ---------------------------------------------------------------------------------------------


class SampledTwin:
    """Exact twin of SampledExcitation::Evaluate (cpp/plant/sampled_excitation.cpp): piecewise-
    linear acceleration through nodes a_k, integrated exactly from node velocities/displacements."""

    def __init__(self, acc, vel, disp, h):
        self.a = [float(v) for v in acc]
        self.v = [float(v) for v in vel]
        self.x = [float(v) for v in disp]
        self.h = float(h)
        self.inv_h = 1.0 / self.h
        self.last = len(self.a) - 1
        self.duration = self.h * self.last

    def __call__(self, t):
        if not (t >= 0.0):
            return self.x[0], 0.0, 0.0
        if t > self.duration:
            return self.x[-1], 0.0, 0.0
        k = int(t * self.inv_h)
        if k >= self.last:
            k = self.last - 1
        tau = t - self.h * k
        a0 = self.a[k]
        slope = (self.a[k + 1] - a0) * self.inv_h
        v0 = self.v[k]
        return (
            self.x[k] + tau * (v0 + tau * (0.5 * a0 + tau * slope / 6.0)),
            v0 + tau * (a0 + 0.5 * tau * slope),
            a0 + slope * tau,
        )


def make_excitation(duration_s: float):
    """(C++ excitation, twin evaluator, description): the C++ benchmark's own record.

    BandLimitedRandomExcitation is a SampledExcitation, so the twin evaluates the same cubic from
    the node values the object exposes (no re-synthesis of the random record in Python).
    """
    exc = ex.band_limited_random(1.0, duration_s=duration_s, seed=7)
    twin = SampledTwin(
        exc.acceleration_samples,
        exc.velocity_samples,
        exc.displacement_samples,
        exc.sample_period_s,
    )
    return exc, twin, "band-limited random 0.5–10 Hz, 1 m/s² rms, seed 7 (as the C++ bench)"


# ---------------------------------------------------------------------------------------------
# The twin: plant right-hand side, controller and sample loop, re-implemented from the equations.
# ---------------------------------------------------------------------------------------------


def make_plant_rhs(p, exc):
    """rhs(t, s, u) -> (ds/dt list, seat acceleration, driver acceleration) for params `p`.

    State s = [x, ẋ, y, ẏ, z, u_f] (deformation, its rate, cushion deflection and rate,
    Bouc–Wen z, low-passed command); u is the delayed command held over the interval.
    """
    dsp, sus, sc, fr, bw, es, act = (
        p.driver_seat,
        p.suspension,
        p.scissor,
        p.friction,
        p.bouc_wen,
        p.end_stop,
        p.actuator,
    )
    # The twin implements the paper_nominal model structure; refuse anything else.
    checks = {
        "friction.model == smooth": fr.model == _core.FrictionModel.smooth,
        "suspension.elastic_model == scissor": sus.elastic_model == _core.ElasticModel.scissor,
        "actuator.gain_model == scissor": act.gain_model == _core.ActuatorGainModel.scissor,
        "actuator.enabled": bool(act.enabled),
        "bouc_wen.enabled": bool(bw.enabled),
        "not driver_seat.rigid_driver": not dsp.rigid_driver,
        "0 < actuator.lowpass_hz < inf": 0.0 < act.lowpass_hz < math.inf,
    }
    bad = [k for k, ok in checks.items() if not ok]
    if bad:
        raise SystemExit(f"twin: unsupported model options: {', '.join(bad)}")

    m_s, m_d, k_d, c_d = dsp.m_s_kg, dsp.m_d_kg, dsp.k_d_N_per_m, dsp.c_d_N_s_per_m
    L, h0, k_h, pre = sc.arm_length_m, sc.h0_m, sc.k_h_N_per_m, sc.preload_N
    L2 = L * L
    # Scissor (eqs. 36–40): span s(h) = √(L² − h²), F_sp = F_sp0 + k_h (s − s0),
    # F_up = F_sp h / s, restoring F_k = F_up(h0) − F_up(h), gain k_u = f i k_T / s.
    s0 = math.sqrt(L2 - h0 * h0)
    f_up0 = (pre + k_h * (s0 - s0)) * h0 / s0
    gain_num = (2.0 if sc.motor_at_centre_pivot else 1.0) * sc.gear_ratio * sc.k_T_N_m_per_V
    c_damp = sus.c_viscous_N_s_per_m + bw.c_h_N_s_per_m
    alpha, A, beta, gamma, n_bw = bw.alpha_N_per_m, bw.A, bw.beta_per_m, bw.gamma_per_m, bw.n
    f_c, v_eps = fr.f_c_N, fr.v_eps_m_per_s
    x_c = es.x_max_m + es.clearance_m
    k_stop, c_stop, ramp = es.k_stop_N_per_m, es.c_stop_N_s_per_m, es.damping_ramp_m
    F_max = act.F_max_N
    w_lp = 2.0 * math.pi * act.lowpass_hz
    sqrt, tanh, fabs = math.sqrt, math.tanh, math.fabs

    def rhs(t, s, u):
        x, v, y, yd, z, uf = s
        _, _, ab = exc(t)
        h = h0 + x
        span = sqrt(L2 - h * h)
        f_el = f_up0 - (pre + k_h * (span - s0)) * h / span
        gain = gain_num / span
        f_cush = k_d * y + c_d * yd
        f_damp = c_damp * v + alpha * z  # viscous + Bouc–Wen F_h = c_h ẋ + α z
        depth = fabs(x) - x_c  # end stops: stiff, damped bump beyond ±x_c
        if depth > 0.0:
            sgn = 1.0 if x > 0.0 else -1.0
            push = k_stop * depth + c_stop * min(1.0, depth / ramp) * sgn * v
            f_stop = sgn * max(0.0, push)
        else:
            f_stop = 0.0
        f_act = min(max(gain * uf, -F_max), F_max)
        f_fric = f_c * tanh(v / v_eps)
        xdd = (f_cush - f_el - f_damp - f_stop + f_act - f_fric) / m_s - ab
        seat_acc = xdd + ab
        driver_acc = -f_cush / m_d
        az = fabs(z)
        if n_bw == 1.0:
            pz, pn = z, az
        elif az < 1e-300:
            pz = pn = 0.0
        else:
            pn = az**n_bw
            pz = pn / az * z
        zd = A * v - beta * fabs(v) * pz - gamma * v * pn
        return [v, xdd, yd, driver_acc - seat_acc, zd, w_lp * (u - uf)], seat_acc, driver_acc

    return rhs


class TwinController:
    """DeformationFeedbackController: u = sat(k_x x + k_ẋ ẋ̂ + k_sky v̂_s)."""

    def __init__(self, cp):
        self.kx, self.kxd, self.ksky = cp.k_x_V_per_m, cp.k_xdot_V_s_per_m, cp.k_skyhook_V_s_per_m
        self.wc, self.wl, self.umax = (
            2 * math.pi * cp.rate_filter_hz,
            2 * math.pi * cp.leak_hz,
            cp.u_max_V,
        )
        self.primed = False
        self.x_prev = self.xdot = self.raw_prev = self.v_abs = self.a_prev = 0.0

    def step(self, x, a, Ts):
        if not self.primed:
            self.x_prev, self.a_prev, self.primed = x, a, True
        raw = (x - self.x_prev) / Ts  # backward difference, then a Tustin first-order low-pass
        kf = self.wc * Ts / (2.0 + self.wc * Ts)
        self.xdot += kf * (raw + self.raw_prev - 2.0 * self.xdot)
        self.raw_prev, self.x_prev = raw, x
        wl = self.wl  # leaky trapezoidal integration of the seat acceleration
        self.v_abs = ((2.0 - wl * Ts) * self.v_abs + Ts * (a + self.a_prev)) / (2.0 + wl * Ts)
        self.a_prev = a
        u = self.kx * x + self.kxd * self.xdot + self.ksky * self.v_abs
        return min(max(u, -self.umax), self.umax)


def simulate_twin(params, ctrl_params, exc, t_end_s, method="RK45", rtol=1e-8, atol=1e-10):
    """The sample loop of cpp/sim/simulator.cpp with solve_ivp between breakpoints.

    Returns (time, deformation, seat acceleration, number of RHS evaluations, solve_ivp calls).
    """
    rhs = make_plant_rhs(params, exc)
    Ts, tau = SAMPLE_TIME_S, DELAY_S
    n = round(t_end_s / Ts)
    eps_t = 1e-12 * max(1.0, t_end_s)
    ctrl = TwinController(ctrl_params)
    s = np.zeros(6)
    pending = deque()  # (arrival time, command), ordered by arrival
    u_active = 0.0
    xs = np.empty(n + 1)
    acc = np.empty(n + 1)
    nfev = calls = 0

    def fun(t, y, u):
        return rhs(t, y, u)[0]

    def advance(t0, t1, s, u):
        nonlocal nfev, calls
        if not (t1 > t0):
            return s
        sol = solve_ivp(fun, (t0, t1), s, method=method, rtol=rtol, atol=atol, args=(u,))
        if not sol.success:
            raise RuntimeError(f"solve_ivp {method} failed at t = {t0}: {sol.message}")
        nfev += sol.nfev
        calls += 1
        return sol.y[:, -1]

    for k in range(n + 1):
        t_k = k * Ts
        while pending and pending[0][0] <= t_k + eps_t:
            u_active = pending.popleft()[1]
        xb, _, _ = exc(t_k)
        _, seat_acc, _ = rhs(t_k, s, u_active)  # sensors are formed before the step
        xs[k], acc[k] = s[0], seat_acc
        if k == n:
            break
        x_meas = (xb + s[0]) - xb  # the controller sees x_s − x_b from two displacement sensors
        cmd = ctrl.step(x_meas, seat_acc, Ts)
        arrival = t_k + tau
        while pending and pending[-1][0] >= arrival:  # a newer command makes later ones stale
            pending.pop()
        pending.append((arrival, cmd))
        while pending and pending[0][0] <= t_k + eps_t:
            u_active = pending.popleft()[1]
        t_next = (k + 1) * Ts
        t_cur = t_k
        while pending and pending[0][0] < t_next - eps_t:  # split at an arrival inside the step
            t_arr = pending[0][0]
            s = advance(t_cur, t_arr, s, u_active)
            t_cur = t_arr
            u_active = pending.popleft()[1]
        s = advance(t_cur, t_next, s, u_active)
    return np.arange(n + 1) * Ts, xs, acc, nfev, calls


# ---------------------------------------------------------------------------------------------
# Measurement
# ---------------------------------------------------------------------------------------------


def run_cpp(params, exc, t_end_s, integrator):
    ctrl = aseat.DeformationFeedbackController(aseat.DeformationFeedbackParams(**CONTROLLER_GAINS))
    c0, t0 = time.process_time(), time.perf_counter()
    r = aseat.simulate(params, exc, ctrl, t_end_s=t_end_s, integrator=integrator, delay_s=DELAY_S)
    outer, cpu = time.perf_counter() - t0, time.process_time() - c0
    if not r.ok:
        raise RuntimeError(f"C++ {integrator} simulation failed: {r.message}")
    return r, r.stats["wall_time_s"], outer, cpu


def rel_diff(a, b):
    scale = max(float(np.max(np.abs(a))), float(np.max(np.abs(b))))
    return float(np.max(np.abs(a - b))) / scale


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
    ap.add_argument("--quick", action="store_true", help="short run (smoke test, ~10 s)")
    ap.add_argument("--scipy-seconds", type=float, help="simulated span of each SciPy run [s]")
    ap.add_argument("--cpp-seconds", type=float, help="simulated span of each C++ RK4 run [s]")
    ap.add_argument("--cvode-seconds", type=float, help="simulated span of each C++ CVODE run [s]")
    ap.add_argument("--repeats", type=int, help="timed repetitions per case (median reported)")
    ap.add_argument("--no-lsoda", action="store_true", help="skip the SciPy LSODA case")
    ap.add_argument("--json", help="also write the results to this JSON file")
    a = ap.parse_args(argv)
    scipy_s = a.scipy_seconds or (2.0 if a.quick else 10.0)
    cpp_s = a.cpp_seconds or (20.0 if a.quick else 100.0)
    cvode_s = a.cvode_seconds or (5.0 if a.quick else 20.0)
    reps = a.repeats or (1 if a.quick else 3)
    cpp_reps = max(reps, 5)  # the C++ runs are cheap; more repeats steady the median
    if max(scipy_s, cpp_s, cvode_s) > EXCITATION_DURATION_S:
        ap.error(f"simulated spans must not exceed the {EXCITATION_DURATION_S:g} s excitation")

    params = aseat.load_params("paper_nominal")
    exc, twin_exc, exc_desc = make_excitation(EXCITATION_DURATION_S)
    print("# C++ simulator vs. SciPy solve_ivp twin")
    print(f"machine: {machine_line()}")
    print(
        f"scenario: paper_nominal (smooth friction), {exc_desc}; DeformationFeedbackController "
        f"k_x=20, k_xdot=-8, k_sky=-15 at {1 / SAMPLE_TIME_S:g} Hz; delay {1e3 * DELAY_S:g} ms"
    )

    # Check of the twin's excitation against the C++ evaluate() (not timed).
    ts = np.linspace(0.0, scipy_s, 997)
    cpp_xva = np.asarray(exc.evaluate(ts))  # (x, v, a) arrays
    twin_xva = np.array([twin_exc(float(t)) for t in ts]).T
    worst = float(np.abs(cpp_xva - twin_xva).max())
    print(f"excitation twin vs C++ evaluate(): max abs difference {worst:.3g}")

    ctrl_params = aseat.DeformationFeedbackParams(**CONTROLLER_GAINS)
    rows = []  # one dict per timed case

    # C++ RK4 (default 8 substeps) and CVODE; `wall_time_s` is measured inside Simulate(), CPU
    # time is the process CPU time around the call (the simulation runs on the calling thread).
    ref = {}
    for label, integ, span, nrep in (
        ("C++ RK4 (8 substeps)", "rk4", cpp_s, cpp_reps),
        ("C++ RK4 (8 substeps), SciPy span", "rk4", scipy_s, cpp_reps),
        ("C++ CVODE (BDF, rtol 1e-9)", "cvode", cvode_s, reps),
    ):
        walls, outers, cpus = [], [], []
        for _ in range(nrep):
            r, wall, outer, cpu = run_cpp(params, exc, span, integ)
            walls.append(wall)
            outers.append(outer)
            cpus.append(cpu)
        rows.append(
            {
                "case": label,
                "simulated_s": span,
                "repeats": nrep,
                "wall_s": statistics.median(walls),
                "wall_s_incl_python": statistics.median(outers),
                "cpu_s": statistics.median(cpus),
                "stats": dict(r.stats),
            }
        )
        if integ not in ref:  # untimed reference over the SciPy span for the agreement check
            ref[integ] = run_cpp(params, exc, scipy_s, integ)[0]

    # SciPy twins over the shorter span.
    methods = ["RK45"] + ([] if a.no_lsoda else ["LSODA"])
    twin_out = {}
    for m in methods:
        walls, cpus = [], []
        for _ in range(reps):
            c0, t0 = time.process_time(), time.perf_counter()
            out = simulate_twin(params, ctrl_params, twin_exc, scipy_s, method=m)
            walls.append(time.perf_counter() - t0)
            cpus.append(time.process_time() - c0)
        twin_out[m] = out
        w = statistics.median(walls)
        rows.append(
            {
                "case": f"SciPy {m} twin (rtol 1e-8, atol 1e-10)",
                "simulated_s": scipy_s,
                "repeats": reps,
                "wall_s": w,
                "wall_s_incl_python": w,
                "cpu_s": statistics.median(cpus),
                "stats": {"num_rhs_evals": out[3], "solve_ivp_calls": out[4]},
            }
        )

    # Agreement.
    print("\n## Agreement (deformation x over the SciPy span)\n")
    print("| pair | max abs dx [m] | max dx / max x | seat acc. max diff / max |")
    print("|---|---|---|---|")
    ok = True
    agreement = {}
    x_rk4 = ref["rk4"].outputs["deformation"]
    a_rk4 = ref["rk4"].outputs["seat_acceleration"]
    pairs = [
        (
            "C++ RK4 vs C++ CVODE",
            x_rk4,
            ref["cvode"].outputs["deformation"],
            a_rk4,
            ref["cvode"].outputs["seat_acceleration"],
        )
    ]
    for m, (tt, xs, acc, _, _) in twin_out.items():
        if tt.size != x_rk4.size:
            raise RuntimeError(f"sample count mismatch: twin {tt.size}, C++ {x_rk4.size}")
        pairs.append((f"SciPy {m} vs C++ RK4", xs, x_rk4, acc, a_rk4))
        pairs.append(
            (
                f"SciPy {m} vs C++ CVODE",
                xs,
                ref["cvode"].outputs["deformation"],
                acc,
                ref["cvode"].outputs["seat_acceleration"],
            )
        )
    for name, xa, xb_, aa, ab_ in pairs:
        dx = float(np.max(np.abs(xa - xb_)))
        rx, ra = rel_diff(xa, xb_), rel_diff(aa, ab_)
        agreement[name] = {"max_abs_dx_m": dx, "rel_dx": rx, "rel_dacc": ra}
        ok = ok and rx < AGREEMENT_TOLERANCE
        print(f"| {name} | {dx:.3g} | {rx:.3g} | {ra:.3g} |")
    print(
        f"\nmax |x| = {float(np.max(np.abs(x_rk4))):.4g} m; tolerance on max dx / max x: "
        f"{AGREEMENT_TOLERANCE:g} -> {'PASS' if ok else 'FAIL'}"
    )

    # Speed table.
    for r in rows:
        r["real_time_factor"] = r["simulated_s"] / r["wall_s"]
        r["real_time_factor_cpu"] = r["simulated_s"] / r["cpu_s"] if r["cpu_s"] > 0 else math.nan
    long_, same = rows[0], rows[1]  # C++ RK4 over the long span and over the SciPy span
    for r in rows:
        r["rk4_speedup_same_span"] = same["real_time_factor"] / r["real_time_factor"]
        r["rk4_speedup_same_span_cpu"] = same["real_time_factor_cpu"] / r["real_time_factor_cpu"]
        r["rk4_speedup_long_span"] = long_["real_time_factor"] / r["real_time_factor"]
    print(f"\n## Speed (median of {reps} runs for SciPy and CVODE, {cpp_reps} for C++ RK4)\n")
    print(
        "| case | simulated s per run | median wall s | median CPU s | wall ms per simulated s "
        f"| real-time factor (wall) | real-time factor (CPU) | C++ RK4 speed-up, {scipy_s:g} s "
        "span (wall / CPU) |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['case']} | {r['simulated_s']:g} | {r['wall_s']:.4g} | {r['cpu_s']:.4g} "
            f"| {1e3 * r['wall_s'] / r['simulated_s']:.4g} | {r['real_time_factor']:.4g}x "
            f"| {r['real_time_factor_cpu']:.4g}x | {r['rk4_speedup_same_span']:.4g}x / "
            f"{r['rk4_speedup_same_span_cpu']:.4g}x |"
        )
    print(
        "\nC++ wall time is SimulationResult.wall_time_s (measured inside Simulate); including "
        "the Python call and output conversion: "
        + ", ".join(f"{r['case']}: {r['wall_s_incl_python']:.4g} s" for r in rows[:3])
    )
    for r in rows[3:]:
        st = r["stats"]
        print(
            f"{r['case']}: {st['num_rhs_evals']} RHS evaluations, {st['solve_ivp_calls']} "
            f"solve_ivp calls per {r['simulated_s']:g} s"
        )
    rk45 = rows[3]
    print(
        f"\nGoals (informational, not asserted): C++ RK4 >= 5000x real time: "
        f"{long_['real_time_factor']:.4g}x wall, {long_['real_time_factor_cpu']:.4g}x CPU over "
        f"{cpp_s:g} s ({long_['real_time_factor'] / 5000:.3g} of the goal); C++ RK4 >= 100x "
        f"faster than the SciPy RK45 twin: {rk45['rk4_speedup_same_span']:.4g}x wall, "
        f"{rk45['rk4_speedup_same_span_cpu']:.4g}x CPU on the same {scipy_s:g} s span "
        f"({rk45['rk4_speedup_long_span']:.4g}x against the {cpp_s:g} s run, wall)"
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
                    "excitation": exc_desc,
                    "agreement": agreement,
                    "agreement_ok": ok,
                    "speed": rows,
                },
                f,
                indent=2,
                default=float,
            )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
