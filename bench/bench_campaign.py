#!/usr/bin/env python3
"""Campaign throughput: runs of the full nonlinear model per second, serially (the C++ batch
engine and the Python reference engine) and on the local process pool with 1 and 2 workers
(scaling efficiency), the projected time of 10⁴ runs × 60 s on 2 workers (and, with
``--full``, the actual one), and the per-run overhead of Dask and Ray against the local pool.
All figures come from one run of this script; the load average is printed before and after.

    .venv/bin/python bench/bench_campaign.py [--runs 64] [--duration 60] [--substeps 8] [--full]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

from activeseat import campaign


def study(runs: int, duration: float, batch: int, substeps: int) -> dict:
    return {
        "study": {
            "name": "bench",
            "sampling": "random",
            "samples": runs // 2,
            "seed": 3,
            "duration_s": duration,
            "batch_size": batch,
            "substeps": substeps,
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


def serial_python_engine(spec: dict) -> tuple[float, int]:
    s = campaign.load_study(spec)
    runs = campaign.expand(s)
    t = time.perf_counter()
    campaign.run_batch(s.to_dict(), runs, engine="python")
    return time.perf_counter() - t, len(runs)


def load() -> str:
    return "/".join(f"{v:.2f}" for v in os.getloadavg())


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--runs", type=int, default=64)
    p.add_argument("--duration", type=float, default=60.0)
    p.add_argument("--substeps", type=int, default=campaign.DEFAULT_SUBSTEPS)
    p.add_argument("--batch", type=int, default=8)
    p.add_argument("--full", action="store_true", help="also run 10^4 runs on 2 workers")
    p.add_argument("--no-cluster", action="store_true", help="skip the Dask/Ray overhead rows")
    args = p.parse_args()
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} logical CPUs, "
        f"load {load()}, substeps {args.substeps}, {args.batch} runs per task"
    )
    big = study(args.runs, args.duration, args.batch, args.substeps)
    sim_s = args.duration + campaign.REST_S
    rows = {}
    wall, n = serial_python_engine(big)
    print(f"{'serial, python engine':>24}: {n} runs in {wall:6.2f} s = {n / wall:6.2f} runs/s")
    for name, ex, w in (
        ("serial, cpp engine", "serial", 1),
        ("local, 1 worker", "local", 1),
        ("local, 2 workers", "local", 2),
        ("threads, 2 workers", "threads", 2),
    ):
        wall, n = timed(big, ex, w)
        rows[name] = (wall, n)
        print(
            f"{name:>24}: {n} runs x {args.duration:g} s in {wall:6.2f} s = {n / wall:6.2f} runs/s"
            f" ({n * sim_s / wall:.0f}x real time in all)"
        )
    w1, w2 = rows["local, 1 worker"][0], rows["local, 2 workers"][0]
    print(f"scaling efficiency 1 -> 2 workers: {w1 / (2 * w2):.2f}")
    per_run = w2 / rows["local, 2 workers"][1]
    print(
        f"projected 10^4 runs x {args.duration:g} s on 2 workers: {1e4 * per_run / 60:.1f} min "
        "(goal <= 2 min)"
    )
    if args.full:
        full = study(10_000, args.duration, 50, args.substeps)
        for ex in ("local", "threads"):
            wall, n = timed(full, ex, 2)
            print(
                f"actual: {n} runs x {args.duration:g} s on 2 {ex} workers in {wall / 60:.2f} min"
                f" (load {load()})"
            )
    if not args.no_cluster:
        # Overhead per run: many short runs, one run per task.
        short = study(64, 2.0, 1, args.substeps)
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
    print(f"load at the end {load()}")


if __name__ == "__main__":
    main()
