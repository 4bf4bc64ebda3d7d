"""Simulation of identified (or given) models on new inputs, and residual diagnostics.

:func:`simulate` runs any structure of :mod:`activeseat.identify` (the 1-DOF or 2-DOF plant,
the component model) along input channels only, from a :class:`FitResult` or from parameter
values given directly, and returns the predicted outputs as a DataFrame. It uses the fits' own
discretisation and input interpolation (cpp/ident), so a simulation is what the fit saw.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from activeseat import _core
from activeseat.identify_records import (
    InterpolationChoice,
    LogLike,
    as_log,
    component_record,
    plant_record,
)
from activeseat.identify_result import FitResult
from activeseat.io import COLUMN_UNITS, RigLog, make_log

_PLANTS = {
    "plant_1dof": (_core.Plant1DofConfig, _core.simulate_plant_1dof),
    "plant_2dof": (_core.Plant2DofConfig, _core.simulate_plant_2dof),
}
_MODEL_NAMES = {"1dof": "plant_1dof", "2dof": "plant_2dof", "component": "component"}
_INPUTS = {
    "plant": ("command", "actuator_force", "platform_acceleration"),
    "component": ("deformation", "height", "deformation_rate"),
}


def _values(result: FitResult, defaults: list) -> list[float]:
    names = [p.name for p in defaults]
    if list(result.params)[: len(names)] != names:
        raise ValueError(f"result of model '{result.model}' does not match this model")
    return [result.params[n] for n in names]


def _as_input_log(data, timepts, schema: str) -> RigLog:
    """A RigLog of the input channels (no output column needed)."""
    if isinstance(data, RigLog):
        return data
    if not isinstance(data, Mapping | pd.DataFrame):
        return as_log(data)
    cols = {str(k): np.asarray(v, dtype=float) for k, v in dict(data).items()}
    if timepts is not None:
        cols["time"] = np.asarray(timepts, dtype=float)
    if "time" not in cols:
        raise ValueError("simulate: no time base (give timepts or a 'time' column)")
    if schema == "plant" and "force" in cols and "actuator_force" not in cols:
        cols["actuator_force"] = cols.pop("force")
    unknown = [c for c in cols if c not in COLUMN_UNITS]
    if unknown:
        raise ValueError(
            f"simulate: unknown column(s) {', '.join(unknown)} (inputs of the {schema} model: "
            f"{', '.join(_INPUTS[schema])})"
        )
    n = len(cols["time"])
    for name, values in cols.items():
        if values.ndim != 1 or len(values) != n:
            raise ValueError(f"simulate: '{name}' has shape {values.shape} (time has {n} samples)")
    # make_log checks the schema, which needs an output column: give a placeholder that the
    # simulation ignores.
    frame = pd.DataFrame(cols)
    if schema == "plant" and "deformation" not in frame:
        if not any(c in frame for c in _INPUTS["plant"]):
            frame["platform_acceleration"] = 0.0  # the free response
        log = make_log(frame.assign(deformation=0.0), {"schema": "plant", "name": "inputs"})
        log.data = log.data.drop(columns="deformation")
        return log
    if schema == "component" and "force" not in frame:
        log = make_log(frame.assign(force=0.0), {"schema": "component", "name": "inputs"})
        log.data = log.data.drop(columns="force")
        return log
    return make_log(frame, {"schema": schema, "name": "inputs"})


def _parameters(model_or_params, model: str | None) -> tuple[str, dict[str, float], dict]:
    """(internal model name, parameter values, settings of the fit)."""
    if isinstance(model_or_params, FitResult):
        if model is not None and _MODEL_NAMES.get(model, model) != model_or_params.model:
            raise ValueError(f"model = {model!r} but the result is a '{model_or_params.model}' fit")
        bad = [n for n, v in model_or_params.params.items() if not math.isfinite(v)]
        if bad:
            raise ValueError(
                f"simulate: the {model_or_params.status.name} fit has no value for {', '.join(bad)}"
            )
        return model_or_params.model, dict(model_or_params.params), dict(model_or_params.stats)
    if not isinstance(model_or_params, Mapping):
        raise TypeError(
            f"simulate: expected a FitResult or a mapping of parameter values, got "
            f"{type(model_or_params).__name__}"
        )
    name = _MODEL_NAMES.get(model or "1dof")
    if name is None:
        raise ValueError(f"model = {model!r} (allowed: {', '.join(_MODEL_NAMES)})")
    return name, {str(k): float(v) for k, v in model_or_params.items()}, {}


def _full_values(name: str, defaults: list, given: Mapping[str, float]) -> list[float]:
    known = {p.name for p in defaults}
    extra = [k for k in given if k not in known and "[" not in k]
    if extra:
        raise ValueError(
            f"simulate: no parameter named {', '.join(map(repr, extra))} in the {name} model "
            f"(known: {', '.join(p.name for p in defaults)})"
        )
    return [float(given.get(p.name, p.value)) for p in defaults]


def simulate(
    model_or_params: FitResult | Mapping[str, float],
    log_or_arrays: LogLike | Mapping[str, Any] | pd.DataFrame,
    *,
    model: str | None = None,
    timepts: np.ndarray | None = None,
    initial_state: Mapping[str, float] | str | None = None,
    interpolation: InterpolationChoice = None,
    periodic: bool | None = None,
    substeps: int | None = None,
    friction: bool | None = None,
    bouc_wen: bool | None = None,
) -> pd.DataFrame:
    """Simulates an identification model along input channels only.

    Parameters
    ----------
    model_or_params : FitResult or dict
        A fit (its structure, values and settings), or parameter values by name; missing ones
        take the defaults of the model's table (``default_plant_1dof_parameters()``, ...).
    log_or_arrays : RigLog, path, DataFrame or dict of arrays
        The inputs: ``command`` [V] or ``actuator_force`` [N] (alias ``force``) and/or
        ``platform_acceleration`` [m/s²] for a plant; ``deformation`` [m] (optionally
        ``deformation_rate``) for the component model. Output columns are ignored; inputs may
        be constant or all zero (no input at all: the free response).
    model : {"1dof", "2dof", "component"}, optional
        The structure when parameters are given directly (default "1dof").
    timepts : array, optional
        Sample times [s] (uniform) when ``log_or_arrays`` has no ``time`` column.
    initial_state : dict or "fit", optional
        Plants: ``x0_m``, ``v0_m_per_s``, ``z0_m`` (missing: 0, or for x0 the log's first
        ``deformation`` sample if it has one); "fit": the fitted state of fit record 0.
    interpolation, periodic, substeps, friction, bouc_wen : optional
        Override the fit's settings (for given parameters: the defaults of
        :func:`activeseat.identify.fit_plant`).

    Returns
    -------
    pandas.DataFrame
        ``time`` and the predicted outputs: ``deformation`` [m], ``deformation_rate`` [m/s] and
        ``hysteresis_state`` (plants); ``force`` [N], ``hysteresis_state`` and
        ``deformation_rate`` (component). Units in ``attrs["units"]``.
    """
    name, values, stats = _parameters(model_or_params, model)
    if name == "component":
        log = _as_input_log(log_or_arrays, timepts, "component")
        config = _core.ComponentFitConfig(
            substeps=int(substeps or stats.get("substeps", 1)),
            rate_half_window=int(stats.get("rate_half_window", 5)),
        )
        record = component_record(log, stats.get("h0_m"), need_force=False)
        pred = _core.predict_component(
            record, config, _full_values(name, config.parameters, values)
        )
        out = {
            "time": log.column("time"),
            "force": np.asarray(pred.force_N),
            "hysteresis_state": np.asarray(pred.hysteresis_state),
            "deformation_rate": np.asarray(pred.deformation_rate_m_per_s),
        }
    else:
        log = _as_input_log(log_or_arrays, timepts, "plant")
        config_type, simulate_fn = _PLANTS[name]
        is_periodic = bool(stats.get("periodic", False) if periodic is None else periodic)
        config = config_type(
            substeps=int(substeps or stats.get("substeps", 2)), periodic=is_periodic
        )
        config.terms = _core.Plant1DofTerms(
            friction=bool(stats.get("friction", True) if friction is None else friction),
            bouc_wen=bool(stats.get("bouc_wen", True) if bouc_wen is None else bouc_wen),
        )
        full = _full_values(name, config.parameters, values)
        if log.column("command") is None and log.column("actuator_force") is not None:
            names = [p.name for p in config.parameters]
            full[names.index("k_u_N_per_V")] = 1.0  # the force enters as k_u·u with u in N
        choice = interpolation if interpolation is not None else _fit_interpolation(stats, log)
        record = plant_record(log, choice, is_periodic, need_output=False)
        initial = _initial_state(initial_state, values)
        pred = simulate_fn(record, config, full, initial)
        out = {
            "time": log.column("time"),
            "deformation": np.asarray(pred.deformation_m),
            "deformation_rate": np.asarray(pred.deformation_rate_m_per_s),
            "hysteresis_state": np.asarray(pred.hysteresis_state),
        }
    frame = pd.DataFrame(out)
    frame.attrs["units"] = {
        "time": "s",
        "deformation": "m",
        "deformation_rate": "m/s",
        "force": "N",
        "hysteresis_state": "m",
    }
    return frame


def _fit_interpolation(stats: Mapping, log: RigLog) -> InterpolationChoice:
    """The fit's interpolation per channel of ``log`` (stats["interpolation"]), or None."""
    fitted = stats.get("interpolation") or {}
    out = {}
    drive = "command" if log.column("command") is not None else "actuator_force"
    if "drive" in fitted and log.column(drive) is not None:
        out[drive] = fitted["drive"].replace("_periodic", "")
    if "platform_acceleration" in fitted and log.column("platform_acceleration") is not None:
        out["platform_acceleration"] = fitted["platform_acceleration"].replace("_periodic", "")
    return out or None


def _initial_state(initial_state, values: Mapping[str, float]):
    state = _core.PlantInitialState()
    if initial_state is None:
        return state
    if isinstance(initial_state, str):
        if initial_state != "fit":
            raise ValueError(f"initial_state = {initial_state!r} (a dict, 'fit' or None)")
        initial_state = {
            key: values[f"{key}[0]"]
            for key in ("x0_m", "v0_m_per_s", "z0_m")
            if f"{key}[0]" in values
        }
    for key, value in initial_state.items():
        if key not in ("x0_m", "v0_m_per_s", "z0_m"):
            raise ValueError(f"initial_state: unknown key {key!r} (x0_m, v0_m_per_s, z0_m)")
        setattr(state, key, float(value))
    return state


def simulate_plant(log: LogLike, result: FitResult) -> dict[str, np.ndarray]:
    """The fitted plant (1-DOF or 2-DOF) driven by ``log``'s inputs, from rest at its first
    deformation sample: ``deformation`` [m], ``deformation_rate`` [m/s] and
    ``hysteresis_state`` (arrays; :func:`simulate` returns a DataFrame)."""
    if result.model not in _PLANTS:
        raise ValueError(f"result is a '{result.model}' fit, not a plant fit")
    frame = simulate(result, as_log(log))
    return {k: frame[k].to_numpy() for k in ("deformation", "deformation_rate", "hysteresis_state")}


def predict_component(log: LogLike, result: FitResult) -> dict[str, np.ndarray]:
    """The fitted component model along ``log``: ``force`` [N], ``hysteresis_state`` and the
    ``deformation_rate`` used [m/s]."""
    if result.model != "component":
        raise ValueError(f"result is a '{result.model}' fit, not 'component'")
    frame = simulate(result, as_log(log))
    return {k: frame[k].to_numpy() for k in ("force", "hysteresis_state", "deformation_rate")}


def residual_autocorrelation(residuals: np.ndarray, max_lag: int = 50) -> np.ndarray:
    """The sample autocorrelation ρ_l = Σ r_k r_{k−l} / Σ r_k² of ``residuals`` for
    l = 0..max_lag (white residuals: |ρ_l| ≲ 2/√N for l > 0)."""
    r = np.asarray(residuals, dtype=float)
    if r.ndim != 1 or len(r) < 2:
        raise ValueError(
            f"residual_autocorrelation: need a 1-D array of >= 2 samples, got {r.shape}"
        )
    max_lag = min(int(max_lag), len(r) - 1)
    ss = float(r @ r)
    if ss == 0.0:
        return np.r_[1.0, np.zeros(max_lag)]
    return np.array([float(r[lag:] @ r[: len(r) - lag]) / ss for lag in range(max_lag + 1)])
