#!/usr/bin/env python3
"""Where the time of one campaign run goes: an EM3 60 s record plus 5 s rest with the default
controller, end to end through ``campaign.simulate_run`` (both engines), split into its parts.

    .venv/bin/python bench/profile_campaign.py [--repeat 5] [--substeps 8] [--cprofile]
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import statistics
import time

from activeseat import campaign, excitation, reproduce
from activeseat.sim import simulate

STUDY = {"plant": "paper_nominal", "seed": 3, "duration_s": 60.0, "substeps": 8}
RUN = {"controller": "default", "excitation": "EM3", "m_d_kg": 80.0, "sample": 0}


def best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--substeps", type=int, default=8)
    p.add_argument("--cprofile", action="store_true")
    args = p.parse_args()
    study = {**STUDY, "substeps": args.substeps}
    print(f"load {os.getloadavg()[0]:.2f}, substeps {args.substeps}, median of {args.repeat}")
    campaign.simulate_run(study, RUN, engine="python")  # warm caches (excitation, files)

    def uncached_excitation():
        excitation.iso7096("EM3", duration_s=60.0, seed=int(time.perf_counter_ns() % 1000))

    plant, exc, ctrl, opts, limits = campaign.runs._setup(study, RUN)
    opts.t_end_s = exc.duration_s + campaign.REST_S
    res = simulate(plant, exc, ctrl(), options=opts)
    parts = {
        "excitation iso7096 EM3 60 s (uncached)": best(uncached_excitation, args.repeat),
        "setup (plant, cached excitation, controller, options)": best(
            lambda: campaign.runs._setup(study, RUN), args.repeat
        ),
        "simulate() incl. 19-signal record + numpy copy": best(
            lambda: simulate(plant, exc, ctrl(), options=opts), args.repeat
        ),
        "  of which C++ Simulate (wall_time_s)": res.stats["wall_time_s"],
        "random_run metrics on the record (python)": best(
            lambda: reproduce.random_run(
                reproduce.Case("d", plant, ctrl), exc, opts.t_end_s, limits, opts
            ),
            args.repeat,
        )
        - best(lambda: simulate(plant, exc, ctrl(), options=opts), 1),
        "simulate_run, engine=python": best(
            lambda: campaign.simulate_run(study, RUN, engine="python"), args.repeat
        ),
        "simulate_run, engine=cpp (batch of 1)": best(
            lambda: campaign.simulate_run(study, RUN, engine="cpp"), args.repeat
        ),
        "run_batch of 8, engine=cpp, per run": best(
            lambda: campaign.run_batch(study, [RUN] * 8), max(1, args.repeat // 2)
        )
        / 8,
    }
    for k, v in parts.items():
        print(f"{k:>55}: {1e3 * v:8.2f} ms")
    print(f"C++ RK4 steps {res.stats['num_steps']}, RHS evaluations {res.stats['num_rhs_evals']}")
    if args.cprofile:
        for engine in ("python", "cpp"):
            pr = cProfile.Profile()
            pr.enable()
            for _ in range(3):
                campaign.simulate_run(study, RUN, engine=engine)
            pr.disable()
            print(f"\n---- cProfile, engine={engine}, 3 runs")
            pstats.Stats(pr).sort_stats("tottime").print_stats(12)


if __name__ == "__main__":
    main()
