#!/usr/bin/env python3
"""Campaign throughput: runs of the full nonlinear model per second on the local process pool
(1 and 2 workers: scaling efficiency), the projected time of 10⁴ runs × 60 s, and the per-run
overhead of Dask and Ray against the local pool. All figures come from one run of this script.

    .venv/bin/python bench/bench_campaign.py [--runs 64] [--duration 60]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

from activeseat import campaign


def study(runs: int, duration: float, batch: int) -> dict:
    return {
        "study": {
            "name": "bench",
            "sampling": "random",
            "samples": runs // 2,
            "seed": 3,
            "duration_s": duration,
            "batch_size": batch,
        },
        "axes": {
            "m_d_kg": {"min": 50.0, "max": 110.0},
            "controller": ["passive", "default"],
            "excitation": ["EM3"],
        },
    }


def timed(spec: dict, executor: str, workers: int) -> tuple[float, int]:
    t = time.perf_counter()
    r = campaign.run_study(spec, executor=executor, workers=workers, progress=False)
    return time.perf_counter() - t, len(r.results)


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--runs", type=int, default=64)
    p.add_argument("--duration", type=float, default=60.0)
    args = p.parse_args()
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} logical CPUs, "
        f"load {os.getloadavg()[0]:.1f}"
    )
    big = study(args.runs, args.duration, batch=8)
    rows = {}
    for name, ex, w in (
        ("serial", "serial", 1),
        ("local, 1 worker", "local", 1),
        ("local, 2 workers", "local", 2),
    ):
        wall, n = timed(big, ex, w)
        rows[name] = (wall, n)
        print(
            f"{name:>18}: {n} runs x {args.duration:g} s in {wall:6.2f} s = {n / wall:6.2f} runs/s"
        )
    w1, w2 = rows["local, 1 worker"][0], rows["local, 2 workers"][0]
    print(f"scaling efficiency 1 -> 2 workers: {w1 / (2 * w2):.2f}")
    per_run = w2 / rows["local, 2 workers"][1]
    print(
        f"projected 10^4 runs x {args.duration:g} s on 2 workers: {1e4 * per_run / 60:.1f} min "
        "(goal <= 2 min)"
    )
    # Overhead per run: many short runs, one run per task.
    short = study(64, 2.0, batch=1)
    base, n = timed(short, "local", 2)
    print(f"short runs (2 s, 1 per task), local pool: {1e3 * base / n:.1f} ms/run")
    for ex in ("dask", "ray"):
        try:
            wall, n = timed(short, ex, 2)
        except ValueError as exc:
            print(f"{ex}: skipped ({exc})")
            continue
        print(
            f"short runs, {ex}: {1e3 * wall / n:.1f} ms/run "
            f"(overhead vs local {1e3 * (wall - base) / n:+.1f} ms/run, incl. cluster start)"
        )


if __name__ == "__main__":
    main()
