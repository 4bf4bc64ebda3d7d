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

import logging
import warnings
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

from activeseat import _core
from activeseat.identify_plot import plot_fit
from activeseat.identify_records import (
    DEFAULT_INTERPOLATION,
    INTERPOLATIONS,
    InputInterpolation,
    InterpolationChoice,
    LogLike,
    component_deformation,
    component_record,
    input_interpolation,
    plant_drive,
    plant_record,
    record_interpolations,
)
from activeseat.identify_records import as_logs as _as_logs
from activeseat.identify_result import FitResult
from activeseat.identify_simulate import (
    predict_component,
    residual_autocorrelation,
    simulate,
    simulate_plant,
)
from activeseat.params import PlantParams, load_params, save_params

__all__ = [
    "DEFAULT_INTERPOLATION",
    "INTERPOLATIONS",
    "FitResult",
    "IdentificationWarning",
    "InputInterpolation",
    "component_deformation",
    "component_record",
    "fit_component",
    "fit_plant",
    "input_interpolation",
    "plant_drive",
    "plant_record",
    "plot_fit",
    "predict_component",
    "residual_autocorrelation",
    "save_fit_params",
    "simulate",
    "simulate_plant",
    "to_plant_params",
]

FitStatus = _core.FitStatus
LossKind = _core.LossKind
StdErrorKind = _core.StdErrorKind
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

#: The Ceres lines of every fit (FitResult.solver_log) go to this logger, never to stderr.
logger = logging.getLogger("activeseat.identify")


class IdentificationWarning(UserWarning):
    """A fit set-up that runs but is likely to give biased or meaningless values."""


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
    std_errors: str = "classic",
    hac_lag: int = 0,
) -> FitOptions:
    if isinstance(loss, str):
        try:
            loss = LossKind.__members__[loss]
        except KeyError:
            allowed = ", ".join(LossKind.__members__)
            raise ValueError(f"loss = '{loss}' (allowed: {allowed})") from None
    if std_errors not in StdErrorKind.__members__:
        allowed = ", ".join(StdErrorKind.__members__)
        raise ValueError(f"std_errors = {std_errors!r} (allowed: {allowed})")
    return FitOptions(
        loss=loss,
        loss_scale=float(loss_scale),
        num_starts=int(num_starts),
        seed=int(seed),
        max_iterations=int(max_iterations),
        identifiability_rcond=float(identifiability_rcond),
        std_errors=StdErrorKind.__members__[std_errors],
        hac_lag=int(hac_lag),
    )


_LOG_LEVELS = {"INFO": logging.INFO, "WARNING": logging.WARNING, "ERROR": logging.ERROR}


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
    result = FitResult._from_core(raw)
    for line in result.solver_log:
        level, _, text = line.partition(": ")
        logger.log(_LOG_LEVELS.get(level, logging.ERROR), "Ceres (%s fit): %s", raw.model, text)
    if result.stats["failed_starts"]:
        logger.warning(
            "%s fit: %d of %d starts failed (non-finite model output or solver failure)",
            raw.model,
            result.stats["failed_starts"],
            result.stats["num_starts"],
        )
    return result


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
    std_errors: str = "classic",
    hac_lag: int = 0,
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
    metadata's ``h0_m``), see :func:`component_deformation`. ``std_errors`` is "classic"
    (σ̂²·(JᵀJ)⁻¹) or "sandwich" (Newey–West, lag ``hac_lag``, 0 = automatic; honest for
    autocorrelated residuals).

    Returns
    -------
    FitResult
        ``status``, the fitted ``values`` with standard errors, residual statistics and
        warnings; :func:`to_plant_params` writes a converged fit into PlantParams. Bad input raises
        ValueError naming the log field.
    """
    records = [component_record(log, h0_m) for log in _as_logs(logs)]
    val = [component_record(log, h0_m) for log in _as_logs(validation)]
    config = ComponentFitConfig(substeps=int(substeps), rate_half_window=int(rate_half_window))
    config.parameters = _configure(config.parameters, initial, fixed, free, bounds, start_ranges)
    options = _options(
        loss,
        loss_scale,
        num_starts,
        seed,
        max_iterations,
        identifiability_rcond,
        std_errors,
        hac_lag,
    )
    result = _run(_core.fit_component, records, val, config, options, progress)
    result.stats["substeps"] = substeps
    result.stats["rate_half_window"] = rate_half_window
    if h0_m is not None:
        result.stats["h0_m"] = float(h0_m)
    return result


_MASSES = {"1dof": "m_kg", "2dof": "m_d_kg"}


def _check_mass(model: str, drive: str, params: list, initial, fixed) -> None:
    """Frees the 1-DOF mass of a force-driven fit unless the caller fixed it, and warns when a
    mass stays fixed at a value the caller did not give."""
    mass_name = _MASSES[model]
    mass = next(p for p in params if p.name == mass_name)
    user_fixed = mass_name in (fixed or ())
    user_value = user_fixed or mass_name in (initial or {})
    if drive == "actuator_force" and model == "1dof" and not user_fixed:
        mass.fixed = False  # a known force fixes the force scale: m is identifiable
        return
    if not mass.fixed:
        return
    if drive == "actuator_force":
        warnings.warn(
            f"fit_plant: {mass_name} is fixed at {mass.value:g} kg although the measured "
            "actuator_force fixes the force scale; a wrong mass biases k, c and α. Free it "
            f"(free=['{mass_name}']) unless the mass is weighed.",
            IdentificationWarning,
            stacklevel=3,
        )
    elif not user_value:
        warnings.warn(
            f"fit_plant: {mass_name} is fixed at its default {mass.value:g} kg; the fitted forces "
            "(k, c, f_c, α, k_u) scale with it. Give the weighed mass "
            f"(initial={{'{mass_name}': ...}}) or fix k_u_N_per_V and free the mass.",
            IdentificationWarning,
            stacklevel=3,
        )


def fit_plant(
    logs: LogLike | Iterable[LogLike],
    *,
    model: str = "1dof",
    validation: LogLike | Iterable[LogLike] | None = None,
    friction: bool = True,
    bouc_wen: bool = True,
    interpolation: InterpolationChoice = None,
    initial_state: str = "free",
    skip_s: float = 0.0,
    periodic: bool = False,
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
    std_errors: str = "classic",
    hac_lag: int = 0,
    progress: bool | None = None,
) -> FitResult:
    """Fits the seat plant to ``plant`` logs (several experiments jointly) by output error on
    the deformation.

    Parameters
    ----------
    logs : RigLog, path or iterable of them
        ``plant`` logs fitted jointly.
    model : {"1dof", "2dof"}
        "1dof": mass, spring, viscous damping, Coulomb friction and Bouc–Wen, driven by platform
        acceleration and/or the actuator; "2dof": seat frame and driver on the cushion k_d, c_d
        (m_d fixed by default). Parameters: cpp/ident/plant_fit.hpp.
    validation : logs, optional
        Held-out logs for the validation NRMSE and R².
    friction, bouc_wen : bool
        Switch those terms off (their parameters fixed at 0).
    interpolation : str or dict, optional
        Input interpolation, "zoh", "linear", "cubic" or "bandlimited", for every input or per
        channel ({"actuator_force": "bandlimited"}); else the logs' metadata
        ``interpolation``, else ``zoh`` for ``command`` and ``bandlimited`` for the measured
        ``actuator_force`` and ``platform_acceleration``
        (:mod:`activeseat.identify_records`).
    initial_state : {"free", "rest"}
        "free": x0, ẋ0 and z0 of every fit record are fitted (nuisance parameters
        ``x0_m[i]``, ``v0_m_per_s[i]``, ``z0_m[i]``): records may start in steady state.
        "rest": ẋ0 = z0 = 0, only ``x0_m[i]`` is fitted.
    skip_s : float
        Seconds at the start of every record left out of the cost (a transient window).
    periodic : bool
        The records are one period (an integer number of periods) of a periodic excitation:
        the model runs one extra period first (from the first sample, at rest; no initial
        state is fitted) and bandlimited inputs wrap around.
    initial, fixed, free, bounds, start_ranges, loss, num_starts, seed, max_iterations,
    identifiability_rcond, progress
        As :func:`fit_component` (``loss_scale`` in m).
    substeps : int
        RK4 steps per sample interval.
    std_errors : {"classic", "sandwich"}
        "sandwich": Newey–West standard errors (lag ``hac_lag``, 0 = automatic), honest when
        the residuals are autocorrelated (``stats["residuals_autocorrelated"]``).

    Returns
    -------
    FitResult

    Notes
    -----
    The response depends on the forces only through their ratios to the mass, so with a
    ``command`` drive one mass (fixed by default: give the weighed value with ``initial``) or k_u
    must be known; an unset default mass warns (:class:`IdentificationWarning`). Logs that record
    the measured ``actuator_force`` [N] (alias ``force``) instead drive the model by that force:
    k_u_N_per_V is fixed at 1, the 1-DOF mass is free (fixing it warns) and
    :func:`to_plant_params` keeps the base's force gain. All driven logs of one fit must use the
    same drive.
    """
    structures = {
        "1dof": (Plant1DofConfig, _core.fit_plant_1dof),
        "2dof": (Plant2DofConfig, _core.fit_plant_2dof),
    }
    if model not in structures:
        raise ValueError(f"model = '{model}' (allowed: {', '.join(structures)})")
    if initial_state not in ("free", "rest"):
        raise ValueError(f"initial_state = {initial_state!r} (allowed: free, rest)")
    config_type, fit_fn = structures[model]
    fit_logs, val_logs = _as_logs(logs), _as_logs(validation)
    drives = {plant_drive(log) for log in fit_logs + val_logs if log.schema == "plant"} - {"none"}
    if len(drives) > 1:
        raise ValueError(
            "fit_plant: some logs are driven by 'command' [V], others by 'actuator_force' [N]; "
            "fit them separately"
        )
    drive = drives.pop() if drives else "none"
    records = [plant_record(log, interpolation, periodic) for log in fit_logs]
    val = [plant_record(log, interpolation, periodic) for log in val_logs]
    config = config_type(
        substeps=int(substeps),
        estimate_initial_state=initial_state == "free" and not periodic,
        # A periodic record starts in the periodic steady state: its x0 is not a parameter.
        estimate_initial_deformation=not periodic,
        skip_s=float(skip_s),
        periodic=bool(periodic),
    )
    config.terms = Plant1DofTerms(friction=bool(friction), bouc_wen=bool(bouc_wen))
    params = _configure(config.parameters, initial, fixed, free, bounds, start_ranges)
    if drive == "actuator_force":
        k_u = next(p for p in params if p.name == "k_u_N_per_V")
        k_u.value, k_u.fixed = 1.0, True
    _check_mass(model, drive, params, initial, fixed)
    config.parameters = params
    options = _options(
        loss,
        loss_scale,
        num_starts,
        seed,
        max_iterations,
        identifiability_rcond,
        std_errors,
        hac_lag,
    )
    result = _run(fit_fn, records, val, config, options, progress)
    result.stats.update(
        substeps=substeps,
        drive=drive,
        friction=friction,
        bouc_wen=bouc_wen,
        initial_state=initial_state,
        skip_s=float(skip_s),
        periodic=bool(periodic),
        interpolation=record_interpolations(records[0]) if records else {},
    )
    return result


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
