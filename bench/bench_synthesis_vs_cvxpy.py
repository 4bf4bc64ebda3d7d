#!/usr/bin/env python3
"""C++/DSDP synthesis vs. its cvxpy/CLARABEL twin (tests/python/lmi_reference.py): speed, side by
side in one run, on the same Theorem-2 problems (math.md §3.4, §3.5 scaling).

Cases:
  * one robust Theorem-2 solve over the full 32-vertex box (n = 4, 20×20 blocks), γ = 2, ε = 1;
  * one nominal (ρ-only, 2-vertex) solve, γ = 2, ε = 1;
  * the full nominal design: γ_min by scan + bisection to 1e-3 over the 9-point ε grid.
Both sides solve the always-feasible margin problem min t s.t. Φ̄_i ⪯ tI and verify the result by
recomputed eigenvalues. The median wall time of several repeats is reported with the ratio
cvxpy / C++; the γ_min values are printed to show both sides solve the same problem. Nothing here
asserts on time (shared machine).

    .venv/bin/python bench/bench_synthesis_vs_cvxpy.py [--quick]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "python"))

import lmi_reference as ref  # noqa: E402

import activeseat as asx  # noqa: E402
from activeseat import _core  # noqa: E402


def median_time(fn, repeats: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats, skip the full design")
    args = ap.parse_args()
    reps = 1 if args.quick else 3
    plant = asx.load_params("paper_nominal")
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, load {os.getloadavg()[0]:.1f}"
    )

    rows = []
    box = _core.design_spec_from_plant(plant)
    nom = _core.nominal_design_spec(plant)
    for name, spec, rspec in [
        ("Theorem 2, 32 vertices", box, ref.full_box_spec()),
        ("Theorem 2, 2 vertices", nom, ref.nominal_spec()),
    ]:
        t_c, r_c = median_time(lambda s=spec: _core.solve_theorem2(plant, s, 2.0, 1.0), reps)
        t_p, r_p = median_time(lambda s=rspec: ref.theorem2_feasible(2.0, eps=1.0, spec=s), reps)
        assert r_c.feasible and r_p.feasible, (r_c.message, r_p.status)
        rows.append((name, t_c, t_p, ""))
    if not args.quick:
        t_c, r_c = median_time(lambda: _core.minimize_gamma(plant, nom, 1e-3), 1)
        t_p, r_p = median_time(lambda: ref.gamma_min(ref.nominal_spec()), 1)
        rows.append(
            (
                "gamma_min, 9-point eps grid, 2 vertices",
                t_c,
                t_p,
                f"gamma_min C++ {r_c.gamma:.4f} ({r_c.solve_count} solves), "
                f"cvxpy {r_p.gamma_min:.4f} ({r_p.n_solves} solves)",
            )
        )
        scan = _core.GammaSearchMethod.scan_bisection
        t_s, r_s = median_time(lambda: _core.minimize_gamma(plant, nom, 1e-3, scan), 1)
        rows.append(
            (
                "  same, C++ scan + bisection (old method)",
                t_s,
                t_p,
                f"gamma_min {r_s.gamma:.4f} ({r_s.solve_count} solves); "
                f"bound-first is {t_s / t_c:.1f}x faster",
            )
        )
    print(f"{'case':44s} {'C++/DSDP':>10s} {'cvxpy':>10s} {'ratio':>7s}")
    for name, t_c, t_p, note in rows:
        print(f"{name:44s} {t_c * 1e3:8.1f}ms {t_p * 1e3:8.1f}ms {t_p / t_c:6.2f}x  {note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
