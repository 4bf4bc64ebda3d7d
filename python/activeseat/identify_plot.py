"""Overlay plots of measured and fitted data (:func:`plot_fit`)."""

from __future__ import annotations

import math
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from activeseat import _core
from activeseat.identify_records import LogLike, as_logs, component_deformation
from activeseat.identify_result import FitResult
from activeseat.identify_simulate import predict_component, simulate


def plot_fit(
    result: FitResult,
    logs: LogLike | Iterable[LogLike],
    path: str | Path,
    *,
    validation: LogLike | Iterable[LogLike] | None = None,
    max_logs: int = 4,
    dpi: int = 120,
) -> Path:
    """Saves overlay plots of measured and fitted data for up to ``max_logs`` of ``logs`` and
    then ``validation`` logs (one row each, titled "fit" or "validation") as an image (format by
    the suffix, e.g. PNG).

    Component fits: force against time, and the force–deformation and force–rate hysteresis
    loops, measured and fitted. Plant fits: deformation against time, measured and simulated by
    the fitted model, and the fitted model's hysteresis loop (friction plus Bouc–Wen force
    against deformation) along the record. A result with non-finite values (not identifiable,
    failed) plots the measured data only."""
    from matplotlib.figure import Figure

    rows = [(log, "fit") for log in as_logs(logs)]
    rows += [(log, "validation") for log in as_logs(validation)]
    rows = rows[: max(1, int(max_logs))]
    if not rows:
        raise ValueError("plot_fit: no log given")
    fig = Figure(figsize=(13.0, 3.6 * len(rows)), layout="constrained")
    axes = fig.subplots(len(rows), 3 if result.model == "component" else 2, squeeze=False)
    usable = all(math.isfinite(v) for v in result.params.values())
    fitted = "fitted" if usable else f"no fitted model ({result.status.name})"
    fit_index = 0
    for row, (log, role) in zip(axes, rows, strict=True):
        t = log.column("time")
        if result.model == "component":
            x_m = component_deformation(log, result.stats.get("h0_m"))
            f = log.column("force")
            if usable:
                pred = predict_component(log, result)
                v, f_hat = pred["deformation_rate"], pred["force"]
            else:
                v = log.column("deformation_rate")
                if v is None:
                    window = int(result.stats.get("rate_half_window", 5))
                    v = np.asarray(_core.smoothed_derivative(t, x_m, window))
                f_hat = None
            panels = (
                (t, "time t [s]", f"{log.name} ({role}): force"),
                (1e3 * x_m, "deformation x [mm]", "force–deformation"),
                (v, "deformation rate ẋ [m/s]", "force–rate"),
            )
            for ax, (xs, xlabel, title) in zip(row, panels, strict=True):
                ax.plot(xs, f, ".", ms=1.5, color="0.55", label="measured")
                if f_hat is not None:
                    ax.plot(xs, f_hat, lw=0.9, color="C1", label="fitted")
                ax.set(xlabel=xlabel, ylabel="force F [N]", title=title)
        else:
            row[0].plot(t, 1e3 * log.column("deformation"), lw=0.8, color="0.45", label="measured")
            row[0].set(
                xlabel="time t [s]",
                ylabel="deformation x [mm]",
                title=f"{log.name} ({role}): response",
            )
            row[1].set(
                xlabel="deformation x [mm]",
                ylabel="force [N]",
                title="hysteresis loop (fitted model)",
            )
            if usable:
                # A fit record starts from its fitted state, a validation record from rest.
                state = None
                if role == "fit":
                    state = {
                        key: result.params[f"{key}[{fit_index}]"]
                        for key in ("x0_m", "v0_m_per_s", "z0_m")
                        if f"{key}[{fit_index}]" in result.params
                    }
                    fit_index += 1
                sim = simulate(result, log, initial_state=state)
                p = result.params
                xs = sim["deformation"]
                row[0].plot(t, 1e3 * xs, "--", lw=0.9, color="C1", label="fitted model (simulated)")
                friction = p["f_c_N"] * np.tanh(sim["deformation_rate"] / p["v_eps_m_per_s"])
                hyst = friction + p["alpha_N_per_m"] * sim["hysteresis_state"]
                row[1].plot(
                    1e3 * xs, hyst, lw=0.8, color="C1", label="fitted: f_c·tanh(ẋ/v_ε) + α·z"
                )
            else:
                row[1].plot([], [], " ", label=fitted)
        for ax in row:
            ax.grid(True, alpha=0.3)
            ax.legend(loc="best", fontsize=8)
    fig.suptitle(
        f"{result.model} fit: {result.status.name}, NRMSE {result.stats['fit_nrmse']:.3g}, "
        f"R² {result.stats['fit_r2']:.5f}"
    )
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    return path
