#!/usr/bin/env python3
"""Accuracy of the campaign metrics against the CVODE reference per RK4 ``study.substeps``.

Every run is simulated by the C++ batch runner with CVODE (BDF, rtol = atol = 1e-9 per state
scale, the simulator's reference) and with RK4 at 1, 2, 4 and 8 steps per 2 ms sample; the table
gives, over the runs, the largest relative difference of each metric from CVODE (and the largest
difference of the counts and flags). Runs: EM3 60 s + 5 s rest, passive, default and skyhook,
driver masses 55 / 80 / 105 kg, plus a hard band-limited random input (6 m/s², end-stop contact
and saturation).

    .venv/bin/python bench/bench_campaign_accuracy.py [--duration 60]
"""

from __future__ import annotations

import argparse
import os
import time

from activeseat import _core, campaign

METRICS = (
    "seat",
    "a_w_seat_m_per_s2",
    "vdv_seat_m_per_s175",
    "max_abs_x_m",
    "peak_force_N",
    "rms_force_N",
)


def runs() -> list[dict]:
    out = [
        {"controller": c, "excitation": "EM3", "m_d_kg": m}
        for c in ("passive", "default", "skyhook")
        for m in (55.0, 80.0, 105.0)
    ]
    out += [{"controller": c, "excitation": "random:6.0"} for c in ("passive", "default")]
    return out


def measure(study: dict, rs: list[dict], integrator: str | None) -> tuple[list[dict], float]:
    batch = [campaign.runs._batch_run(study, r) for r in rs]
    if integrator == "cvode":
        for b in batch:
            o = b.options
            o.integrator = _core.IntegratorKind.cvode
            b.options = o
    t = time.perf_counter()
    m = _core.run_batch(batch)
    wall = time.perf_counter() - t
    return [campaign.runs._row(r, x) for r, x in zip(rs, m, strict=True)], wall


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--duration", type=float, default=60.0)
    args = p.parse_args()
    print(f"load {os.getloadavg()[0]:.2f}")
    study = {"plant": "paper_nominal", "seed": 3, "duration_s": args.duration}
    rs = runs()
    ref, wall = measure({**study, "substeps": 8}, rs, "cvode")
    assert all(r["ok"] for r in ref), [r["message"] for r in ref]
    print(f"CVODE reference: {len(rs)} runs in {wall:.1f} s")
    print(
        "| substeps | ms per run | "
        + " | ".join(f"max rel. error {k}" for k in METRICS)
        + " | max Δ end-stop hits | max Δ saturation % | stable flags equal |"
    )
    for n in (1, 2, 4, 8):
        rows, wall = measure({**study, "substeps": n}, rs, None)
        err = {
            k: max(abs(a[k] - b[k]) / abs(b[k]) for a, b in zip(rows, ref, strict=True) if b[k])
            for k in METRICS
        }
        hits = max(
            abs(a["end_stop_hits"] - b["end_stop_hits"]) for a, b in zip(rows, ref, strict=True)
        )
        sat = max(
            abs(a["saturation_time_percent"] - b["saturation_time_percent"])
            for a, b in zip(rows, ref, strict=True)
        )
        same = all(a["stable"] == b["stable"] for a, b in zip(rows, ref, strict=True))
        print(
            f"| {n} | {1e3 * wall / len(rs):.1f} | "
            + " | ".join(f"{err[k]:.1e}" for k in METRICS)
            + f" | {hits} | {sat:.3f} | {same} |"
        )
    print(
        "reference values: seat "
        + ", ".join(f"{r['seat']:.4f}" for r in ref)
        + "; end-stop hits "
        + ", ".join(str(r["end_stop_hits"]) for r in ref)
    )


if __name__ == "__main__":
    main()
