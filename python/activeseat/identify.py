"""Identification of friction, hysteresis and the 1-DOF seat plant from rig logs (Ceres).

The fits are the C++ ones (``cpp/ident/component_fit.hpp``, ``plant_fit.hpp``, documented
there, including the default parameter tables, bounds and multi-start ranges); this module turns
rig logs (:mod:`activeseat.io`) into records, shows a progress bar over the starts (the fit runs
with the GIL released) and wraps the result.

Example::

    from activeseat import identify, io

    log = io.load_log("data/rig_logs/component_sine_1khz.h5")
    result = identify.fit_component(log, num_starts=8)
    print(result.report())
    identify.save_fit_params(result, "identified.toml", base="paper_nominal")
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from activeseat import _core
from activeseat.io import RigLog, load_log
from activeseat.params import PlantParams, load_params, save_params

FitStatus = _core.FitStatus
LossKind = _core.LossKind
FitOptions = _core.FitOptions
FitParameter = _core.FitParameter
ComponentFitConfig = _core.ComponentFitConfig
Plant1DofConfig = _core.Plant1DofConfig
Plant1DofTerms = _core.Plant1DofTerms
Plant2DofConfig = _core.Plant2DofConfig
default_component_parameters = _core.default_component_parameters
default_plant_1dof_parameters = _core.default_plant_1dof_parameters
default_plant_2dof_parameters = _core.default_plant_2dof_parameters
smoothed_derivative = _core.smoothed_derivative

LogLike = RigLog | str | Path


@dataclass
class FitResult:
    """Outcome of :func:`fit_component` or :func:`fit_plant` (the C++ FitResult).

    ``params`` maps every parameter name to its value, ``std_errors`` to its standard error (0
    for fixed ones, NaN when not identifiable); ``correlation`` is over ``free_names``.
    ``status`` starts at ``not_run``; "not identifiable" and solver failures are statuses with a
    ``message``, not exceptions.
    """

    status: Any
    message: str
    model: str
    params: dict[str, float]
    std_errors: dict[str, float]
    fixed: dict[str, bool]
    free_names: list[str]
    covariance: np.ndarray
    correlation: np.ndarray
    unidentifiable: list[str]
    stats: dict[str, float] = field(default_factory=dict)
    raw: Any = None

    @classmethod
    def _from_core(cls, r) -> FitResult:
        stats = {
            "cost": r.cost,
            "residual_std": r.residual_std,
            "fit_nrmse": r.fit_nrmse,
            "fit_r2": r.fit_r2,
            "validation_nrmse": r.validation_nrmse,
            "validation_r2": r.validation_r2,
            "jacobian_rcond": r.jacobian_rcond,
            "num_residuals": r.num_residuals,
            "iterations": r.iterations,
            "total_iterations": r.total_iterations,
            "num_starts": r.num_starts,
            "best_start": r.best_start,
            "wall_time_s": r.wall_time_s,
        }
        return cls(
            status=r.status,
            message=r.message,
            model=r.model,
            params=dict(zip(r.names, r.values, strict=True)),
            std_errors=dict(zip(r.names, r.std_errors, strict=True)),
            fixed=dict(zip(r.names, r.fixed, strict=True)),
            free_names=list(r.free_names),
            covariance=np.asarray(r.covariance),
            correlation=np.asarray(r.correlation),
            unidentifiable=list(r.unidentifiable),
            stats=stats,
            raw=r,
        )

    @property
    def ok(self) -> bool:
        """True if the fit converged with full-rank Jacobian."""
        return self.status == FitStatus.converged

    def __getattr__(self, name: str):
        stats = self.__dict__.get("stats", {})
        if name in stats:
            return stats[name]
        raise AttributeError(f"FitResult has no attribute '{name}'")

    def to_frame(self):
        """A DataFrame: value, std_error, relative std error [%] and fixed, per parameter."""
        import pandas as pd

        rows = []
        for name, value in self.params.items():
            se = self.std_errors[name]
            rel = 100.0 * se / abs(value) if value and math.isfinite(se) else math.nan
            rows.append((name, value, se, rel, self.fixed[name]))
        return pd.DataFrame(
            rows, columns=["parameter", "value", "std_error", "rel_std_error_pct", "fixed"]
        ).set_index("parameter")

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable summary: status, message, model, per-parameter value, standard
        error and fixed flag, the free names with their correlation matrix, and the statistics
        (NaN written as None)."""

        def num(v):
            v = float(v)
            return v if math.isfinite(v) else None

        return {
            "status": self.status.name,
            "message": self.message,
            "model": self.model,
            "parameters": {
                n: {
                    "value": num(v),
                    "std_error": num(self.std_errors[n]),
                    "fixed": bool(self.fixed[n]),
                }
                for n, v in self.params.items()
            },
            "free_names": list(self.free_names),
            "correlation": [[num(c) for c in row] for row in np.atleast_2d(self.correlation)]
            if self.correlation.size
            else [],
            "unidentifiable": list(self.unidentifiable),
            "stats": {
                k: (num(v) if isinstance(v, float) else v)
                for k, v in self.stats.items()
                if isinstance(v, int | float | bool | str)
            },
        }

    def report(self) -> str:
        """A plain-text report table (status, parameters with standard errors, fit quality)."""
        lines = [
            f"model {self.model}: {self.status.name} — {self.message}",
            f"{'parameter':<16}{'value':>14}{'std error':>14}{'rel %':>9}",
        ]
        for name, row in self.to_frame().iterrows():
            tag = "  (fixed)" if row["fixed"] else ""
            lines.append(
                f"{name:<16}{row['value']:>14.6g}{row['std_error']:>14.3g}"
                f"{row['rel_std_error_pct']:>9.3g}{tag}"
            )
        s = self.stats
        lines.append(
            f"fit: NRMSE {s['fit_nrmse']:.4g}, R² {s['fit_r2']:.6f}, σ̂ {s['residual_std']:.4g}, "
            f"cost {s['cost']:.6g}, N {s['num_residuals']}"
        )
        if math.isfinite(s["validation_nrmse"]):
            lines.append(
                f"validation: NRMSE {s['validation_nrmse']:.4g}, R² {s['validation_r2']:.6f}"
            )
        lines.append(
            f"{s['iterations']} iterations (best of {s['num_starts']} starts, start "
            f"{s['best_start']}), Jacobian rcond {s['jacobian_rcond']:.3g}, "
            f"{s['wall_time_s']:.3f} s"
        )
        return "\n".join(lines)


# ---- logs → records --------------------------------------------------------------------------


def _as_log(item: LogLike) -> RigLog:
    if isinstance(item, RigLog):
        return item
    if isinstance(item, str | Path):
        return load_log(item)
    raise TypeError(f"expected a RigLog or a path, got {type(item).__name__}")


def _as_logs(items: LogLike | Iterable[LogLike] | None) -> list[RigLog]:
    if items is None:
        return []
    if isinstance(items, RigLog | str | Path):
        return [_as_log(items)]
    return [_as_log(i) for i in items]


def _require_schema(log: RigLog, schema: str) -> None:
    if log.schema != schema:
        raise ValueError(f"{log.name}: schema '{log.schema}' (this fit needs '{schema}' logs)")


def component_deformation(log: LogLike, h0_m: float | None = None) -> np.ndarray:
    """The deformation x [m] of a ``component`` log: its ``deformation`` column, or, for a log
    that records the suspension ``height`` h instead, x = h − h0 (math.md §1, h = h0 + x) with
    h0 = ``h0_m`` if given, else the metadata key ``h0_m`` [m]. ValueError if h0 is unknown or
    not finite. (Only the stiffness term k0·x sees the offset; the rate is the same.)"""
    log = _as_log(log)
    x = log.column("deformation")
    if x is not None:
        return x
    h = log.column("height")
    if h is None:
        raise ValueError(f"{log.name}: neither 'deformation' nor 'height' column")
    if h0_m is None:
        h0_m = log.metadata.get("h0_m")
    if h0_m is None:
        raise ValueError(
            f"{log.name}: the log records 'height' but no h0_m (equilibrium height [m]) is given "
            "(metadata key 'h0_m' or the h0_m argument)"
        )
    h0 = float(h0_m)
    if not math.isfinite(h0):
        raise ValueError(f"{log.name}: h0_m = {h0_m!r} (must be finite)")
    return h - h0


def component_record(log: LogLike, h0_m: float | None = None):
    """The C++ ComponentRecord of a ``component`` log (deformation from
    :func:`component_deformation`)."""
    log = _as_log(log)
    _require_schema(log, "component")
    rate = log.column("deformation_rate")
    return _core.ComponentRecord(
        name=log.name,
        time_s=log.column("time"),
        deformation_m=component_deformation(log, h0_m),
        deformation_rate_m_per_s=[] if rate is None else rate,
        force_N=log.column("force"),
    )


def plant_drive(log: LogLike) -> str:
    """How a ``plant`` log drives the actuator: "command" [V], "actuator_force" [N] (a measured
    force k_u·u, used only when there is no command column) or "none" (platform only)."""
    log = _as_log(log)
    if log.column("command") is not None:
        return "command"
    if log.column("actuator_force") is not None:
        return "actuator_force"
    return "none"


def plant_record(log: LogLike):
    """The C++ PlantRecord of a ``plant`` log. A log driven by ``actuator_force`` passes the
    force [N] as the record's command: fit it with k_u_N_per_V fixed at 1 N/V (as
    :func:`fit_plant` does)."""
    log = _as_log(log)
    _require_schema(log, "plant")
    acc = log.column("platform_acceleration")
    drive = plant_drive(log)
    cmd = log.column(drive) if drive != "none" else None
    return _core.PlantRecord(
        name=log.name,
        time_s=log.column("time"),
        platform_acceleration_m_per_s2=[] if acc is None else acc,
        command_V=[] if cmd is None else cmd,
        deformation_m=log.column("deformation"),
    )


# ---- parameters and options --------------------------------------------------------------------


def _configure(
    params: list,
    initial: Mapping[str, float] | None,
    fixed: Mapping[str, float] | Sequence[str] | None,
    free: Sequence[str] | None,
    bounds: Mapping[str, tuple[float, float]] | None,
    start_ranges: Mapping[str, tuple[float, float]] | None,
) -> list:
    by_name = {p.name: p for p in params}

    def get(name: str, what: str):
        if name not in by_name:
            raise ValueError(f"{what}: no parameter named '{name}' (known: {', '.join(by_name)})")
        return by_name[name]

    for name, value in (initial or {}).items():
        get(name, "initial").value = float(value)
    for name in free or ():
        get(name, "free").fixed = False
    if isinstance(fixed, Mapping):
        for name, value in fixed.items():
            p = get(name, "fixed")
            p.value = float(value)
            p.fixed = True
    else:
        for name in fixed or ():
            get(name, "fixed").fixed = True
    for name, (lo, hi) in (bounds or {}).items():
        p = get(name, "bounds")
        p.lower, p.upper = float(lo), float(hi)
    for name, (lo, hi) in (start_ranges or {}).items():
        p = get(name, "start_ranges")
        p.start_lower, p.start_upper = float(lo), float(hi)
    return params


def _options(
    loss: str | LossKind,
    loss_scale: float,
    num_starts: int,
    seed: int,
    max_iterations: int,
    identifiability_rcond: float,
) -> FitOptions:
    if isinstance(loss, str):
        try:
            loss = LossKind.__members__[loss]
        except KeyError:
            allowed = ", ".join(LossKind.__members__)
            raise ValueError(f"loss = '{loss}' (allowed: {allowed})") from None
    return FitOptions(
        loss=loss,
        loss_scale=float(loss_scale),
        num_starts=int(num_starts),
        seed=int(seed),
        max_iterations=int(max_iterations),
        identifiability_rcond=float(identifiability_rcond),
    )


def _run(fit_fn, records, validation, config, options: FitOptions, progress: bool | None):
    _core.validate_fit_options(options)
    show = progress if progress is not None else options.num_starts > 1
    bar = None
    if show:
        from tqdm.auto import tqdm

        bar = tqdm(total=options.num_starts, desc="fit starts", unit="start", leave=False)

        def report(done: int, total: int, best: float) -> None:
            bar.n = done
            bar.set_postfix(best_cost=f"{best:.4g}", refresh=False)
            bar.refresh()

        options.progress = report
    try:
        raw = fit_fn(records, validation, config, options)
    finally:
        if bar is not None:
            bar.close()
            options.progress = None
    return FitResult._from_core(raw)


# ---- public fits ---------------------------------------------------------------------------------


def fit_component(
    logs: LogLike | Iterable[LogLike],
    *,
    validation: LogLike | Iterable[LogLike] | None = None,
    initial: Mapping[str, float] | None = None,
    fixed: Mapping[str, float] | Sequence[str] | None = None,
    free: Sequence[str] | None = None,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    start_ranges: Mapping[str, tuple[float, float]] | None = None,
    loss: str | LossKind = "trivial",
    loss_scale: float = 1.0,
    num_starts: int = 1,
    seed: int = 1,
    max_iterations: int = 200,
    identifiability_rcond: float = 1e-6,
    substeps: int = 1,
    rate_half_window: int = 5,
    h0_m: float | None = None,
    progress: bool | None = None,
) -> FitResult:
    """Fits friction and Bouc–Wen hysteresis to ``component`` logs (jointly).

    Parameters (names, defaults, bounds, start ranges: :func:`default_component_parameters`,
    documented in cpp/ident/component_fit.hpp): ``initial`` sets start values, ``fixed`` fixes
    parameters (a dict also sets their values; e.g. ``{"k0_N_per_m": 0}``), ``free`` frees
    parameters fixed by default (``"n"``, ``"k0_N_per_m"``, ``"f0_N"``), ``bounds`` and
    ``start_ranges`` override (lower, upper) pairs. ``loss`` is "trivial", "huber" or "cauchy"
    with ``loss_scale`` [N]. ``num_starts`` > 1 adds seeded random starts (progress bar).
    Logs that record the suspension height instead of the deformation use ``h0_m`` (or their
    metadata's ``h0_m``), see :func:`component_deformation`.
    Bad input raises ValueError naming the log field.
    """
    records = [component_record(log, h0_m) for log in _as_logs(logs)]
    val = [component_record(log, h0_m) for log in _as_logs(validation)]
    config = ComponentFitConfig(substeps=int(substeps), rate_half_window=int(rate_half_window))
    config.parameters = _configure(config.parameters, initial, fixed, free, bounds, start_ranges)
    options = _options(loss, loss_scale, num_starts, seed, max_iterations, identifiability_rcond)
    result = _run(_core.fit_component, records, val, config, options, progress)
    result.stats["substeps"] = substeps
    result.stats["rate_half_window"] = rate_half_window
    if h0_m is not None:
        result.stats["h0_m"] = float(h0_m)
    return result


def fit_plant(
    logs: LogLike | Iterable[LogLike],
    *,
    model: str = "1dof",
    validation: LogLike | Iterable[LogLike] | None = None,
    friction: bool = True,
    bouc_wen: bool = True,
    initial: Mapping[str, float] | None = None,
    fixed: Mapping[str, float] | Sequence[str] | None = None,
    free: Sequence[str] | None = None,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    start_ranges: Mapping[str, tuple[float, float]] | None = None,
    loss: str | LossKind = "trivial",
    loss_scale: float = 1e-3,
    num_starts: int = 1,
    seed: int = 1,
    max_iterations: int = 200,
    identifiability_rcond: float = 1e-6,
    substeps: int = 2,
    progress: bool | None = None,
) -> FitResult:
    """Fits the seat plant to ``plant`` logs (several experiments jointly) by output error on
    the deformation.

    ``model`` is "1dof" (mass, spring, viscous damping, Coulomb friction and Bouc–Wen, driven by
    platform acceleration and/or the actuator command) or "2dof" (seat frame and driver on the
    cushion k_d, c_d; m_d fixed by default); see cpp/ident/plant_fit.hpp for the parameters.
    ``friction``/``bouc_wen`` switch those terms off (their parameters fixed at 0). Other
    keywords as :func:`fit_component` (``loss_scale`` in m). The response depends on the forces
    only through their ratios to the mass, so one mass (fixed by default: set it to the weighed
    value with ``initial``) or k_u must be known. Each fit record gets a fitted initial
    deformation ``x0_m[i]``.

    The actuator is driven by the logs' ``command`` [V] or, for logs that record the measured
    ``actuator_force`` [N] instead, by that force: k_u_N_per_V is then fixed at 1 (the force
    enters as k_u·u with u in N) and :func:`to_plant_params` keeps the base's force gain. All
    driven logs of one fit (fit and validation) must use the same drive.
    """
    structures = {
        "1dof": (Plant1DofConfig, _core.fit_plant_1dof),
        "2dof": (Plant2DofConfig, _core.fit_plant_2dof),
    }
    if model not in structures:
        raise ValueError(f"model = '{model}' (allowed: {', '.join(structures)})")
    config_type, fit_fn = structures[model]
    fit_logs, val_logs = _as_logs(logs), _as_logs(validation)
    drives = {plant_drive(log) for log in fit_logs + val_logs if log.schema == "plant"} - {"none"}
    if len(drives) > 1:
        raise ValueError(
            "fit_plant: some logs are driven by 'command' [V], others by 'actuator_force' [N]; "
            "fit them separately"
        )
    drive = drives.pop() if drives else "none"
    records = [plant_record(log) for log in fit_logs]
    val = [plant_record(log) for log in val_logs]
    config = config_type(substeps=int(substeps))
    config.terms = Plant1DofTerms(friction=bool(friction), bouc_wen=bool(bouc_wen))
    params = _configure(config.parameters, initial, fixed, free, bounds, start_ranges)
    if drive == "actuator_force":
        k_u = next(p for p in params if p.name == "k_u_N_per_V")
        k_u.value, k_u.fixed = 1.0, True
    config.parameters = params
    options = _options(loss, loss_scale, num_starts, seed, max_iterations, identifiability_rcond)
    result = _run(fit_fn, records, val, config, options, progress)
    result.stats["substeps"] = substeps
    result.stats["drive"] = drive
    result.stats["friction"] = friction
    result.stats["bouc_wen"] = bouc_wen
    return result


# ---- predictions ---------------------------------------------------------------------------------


def _values(result: FitResult, defaults: list) -> list[float]:
    names = [p.name for p in defaults]
    if list(result.params)[: len(names)] != names:
        raise ValueError(f"result of model '{result.model}' does not match this model")
    return [result.params[n] for n in names]


def predict_component(log: LogLike, result: FitResult) -> dict[str, np.ndarray]:
    """The fitted component model along ``log``: ``force`` [N], ``hysteresis_state`` and the
    ``deformation_rate`` used [m/s]."""
    if result.model != "component":
        raise ValueError(f"result is a '{result.model}' fit, not 'component'")
    config = ComponentFitConfig(
        substeps=int(result.stats.get("substeps", 1)),
        rate_half_window=int(result.stats.get("rate_half_window", 5)),
    )
    record = component_record(log, result.stats.get("h0_m"))
    pred = _core.predict_component(record, config, _values(result, config.parameters))
    return {
        "force": np.asarray(pred.force_N),
        "hysteresis_state": np.asarray(pred.hysteresis_state),
        "deformation_rate": np.asarray(pred.deformation_rate_m_per_s),
    }


def simulate_plant(log: LogLike, result: FitResult) -> dict[str, np.ndarray]:
    """The fitted plant (1-DOF or 2-DOF) driven by ``log``'s inputs: ``deformation`` [m],
    ``deformation_rate`` [m/s] and ``hysteresis_state``."""
    structures = {
        "plant_1dof": (Plant1DofConfig, _core.simulate_plant_1dof),
        "plant_2dof": (Plant2DofConfig, _core.simulate_plant_2dof),
    }
    if result.model not in structures:
        raise ValueError(f"result is a '{result.model}' fit, not a plant fit")
    config_type, simulate_fn = structures[result.model]
    config = config_type(substeps=int(result.stats.get("substeps", 2)))
    config.terms = Plant1DofTerms(
        friction=bool(result.stats.get("friction", True)),
        bouc_wen=bool(result.stats.get("bouc_wen", True)),
    )
    pred = simulate_fn(plant_record(log), config, _values(result, config.parameters))
    return {
        "deformation": np.asarray(pred.deformation_m),
        "deformation_rate": np.asarray(pred.deformation_rate_m_per_s),
        "hysteresis_state": np.asarray(pred.hysteresis_state),
    }


# ---- write-back ----------------------------------------------------------------------------


def to_plant_params(
    result: FitResult, base: PlantParams | str | Path = "paper_nominal", name: str = ""
) -> PlantParams:
    """``base`` (a PlantParams, a shipped set name or a TOML path) with the identified values
    written in (see cpp/ident/fit_to_params.hpp for the mapping). Needs a converged fit."""
    if not isinstance(base, PlantParams):
        base = load_params(base)
    params = _core.apply_fit_to_plant_params(result.raw, base, name)
    if result.stats.get("drive") == "actuator_force":
        # Fitted against a measured force: k_u = 1 N/V carries no gain information.
        params.scissor.k_T_N_m_per_V = base.scissor.k_T_N_m_per_V
        params.actuator.gain_model = base.actuator.gain_model
    return params


def save_fit_params(
    result: FitResult,
    path: str | Path,
    base: PlantParams | str | Path = "paper_nominal",
    name: str = "",
) -> Path:
    """Writes :func:`to_plant_params` as a params TOML that synthesis and simulation load."""
    params = to_plant_params(result, base, name or Path(path).stem)
    return save_params(params, path)


# ---- overlay plots -------------------------------------------------------------------------------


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

    rows = [(log, "fit") for log in _as_logs(logs)]
    rows += [(log, "validation") for log in _as_logs(validation)]
    rows = rows[: max(1, int(max_logs))]
    if not rows:
        raise ValueError("plot_fit: no log given")
    fig = Figure(figsize=(13.0, 3.6 * len(rows)), layout="constrained")
    axes = fig.subplots(len(rows), 3 if result.model == "component" else 2, squeeze=False)
    usable = all(math.isfinite(v) for v in result.params.values())
    fitted = "fitted" if usable else f"no fitted model ({result.status.name})"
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
                    v = np.asarray(smoothed_derivative(t, x_m, window))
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
                sim = simulate_plant(log, result)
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
