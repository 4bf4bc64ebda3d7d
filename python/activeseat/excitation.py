"""Platform excitations: sines, sweeps, random and standard spectra, shocks and replayed records.

The classes are the C++ ones from ``activeseat._core`` (documented in ``cpp/plant/*.hpp``); this
module re-exports them and adds factory functions. Every factory forwards its keyword arguments to
the matching ``*Params`` struct, so omitted fields keep the C++ defaults and field names are the C++
ones. All excitations are immutable and return ``(x, v, a)`` from ``evaluate(t)`` for a float or an
array of times.

Example::

    from activeseat import excitation as ex

    sig = ex.iso7096("EM3", duration_s=120.0, seed=7)
    x, v, a = sig.evaluate(t)
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from activeseat._core import (
    BandLimitedRandomExcitation,
    BandLimitedRandomParams,
    Excitation,
    HalfSineShockExcitation,
    HalfSineShockParams,
    Iso7096Class,
    Iso7096ClassSpec,
    Iso7096Excitation,
    Iso7096Params,
    Iso8608Class,
    Iso8608RoadExcitation,
    Iso8608RoadParams,
    LogSweepExcitation,
    LogSweepParams,
    PlatformMotion,
    ReplayExcitation,
    ReplayParams,
    ReplayQuantity,
    SampledExcitation,
    SineDwell,
    SineExcitation,
    SineParams,
    SteppedSineExcitation,
    SteppedSineParams,
    iso8608_reference_psd,
    iso8608_spatial_psd,
    log_spaced_frequencies,
)
from activeseat._core import iso7096_band_gain as _iso7096_band_gain
from activeseat._core import iso7096_spec as _iso7096_spec
from activeseat._core import iso7096_target_psd as _iso7096_target_psd

__all__ = [
    "BandLimitedRandomExcitation",
    "BandLimitedRandomParams",
    "Excitation",
    "HalfSineShockExcitation",
    "HalfSineShockParams",
    "Iso7096Class",
    "Iso7096ClassSpec",
    "Iso7096Excitation",
    "Iso7096Params",
    "Iso8608Class",
    "Iso8608RoadExcitation",
    "Iso8608RoadParams",
    "LogSweepExcitation",
    "LogSweepParams",
    "PlatformMotion",
    "ReplayExcitation",
    "ReplayParams",
    "ReplayQuantity",
    "SampledExcitation",
    "SineDwell",
    "SineExcitation",
    "SineParams",
    "SteppedSineExcitation",
    "SteppedSineParams",
    "band_limited_random",
    "half_sine_shock",
    "iso7096",
    "iso7096_band_gain",
    "iso7096_spec",
    "iso7096_target_psd",
    "iso8608_reference_psd",
    "iso8608_road",
    "iso8608_spatial_psd",
    "log_spaced_frequencies",
    "log_sweep",
    "replay",
    "sine",
    "stepped_sine",
]


def _params(cls: type, **fields: Any) -> Any:
    """``cls(**fields)`` without the fields that are None (they keep the C++ default)."""
    return cls(**{k: v for k, v in fields.items() if v is not None})


def _enum(enum_type: Any, value: Any, field: str) -> Any:
    """An enum member from itself, its name (any case) or, for Iso7096Class, its number."""
    if isinstance(value, enum_type):
        return value
    members = enum_type.__members__
    if isinstance(value, str):
        for name, member in members.items():
            if name.lower() == value.strip().lower():
                return member
    if enum_type is Iso7096Class and isinstance(value, (int, np.integer)):
        for member in members.values():
            if int(member) == int(value):
                return member
    raise ValueError(f"{field} = {value!r} (must be one of {', '.join(members)})")


def sine(
    frequency_hz: float,
    acceleration_amplitude_m_per_s2: float | None = None,
    *,
    displacement_amplitude_m: float | None = None,
    **fields: Any,
) -> SineExcitation:
    """Sine of one amplitude (acceleration or displacement); other fields as in SineParams."""
    return SineExcitation(
        _params(
            SineParams,
            frequency_hz=frequency_hz,
            acceleration_amplitude_m_per_s2=acceleration_amplitude_m_per_s2,
            displacement_amplitude_m=displacement_amplitude_m,
            **fields,
        )
    )


def stepped_sine(frequencies_hz: Any = None, **fields: Any) -> SteppedSineExcitation:
    """Stepped sine over `frequencies_hz` (default: 16 log-spaced in 0.5-10 Hz); other fields as in
    SteppedSineParams."""
    if frequencies_hz is not None:
        frequencies_hz = [float(f) for f in np.ravel(frequencies_hz)]
    return SteppedSineExcitation(
        _params(SteppedSineParams, frequencies_hz=frequencies_hz, **fields)
    )


def log_sweep(
    start_frequency_hz: float | None = None, end_frequency_hz: float | None = None, **fields: Any
) -> LogSweepExcitation:
    """Exponential sweep; other fields as in LogSweepParams."""
    return LogSweepExcitation(
        _params(
            LogSweepParams,
            start_frequency_hz=start_frequency_hz,
            end_frequency_hz=end_frequency_hz,
            **fields,
        )
    )


def band_limited_random(
    rms_acceleration_m_per_s2: float | None = None,
    low_frequency_hz: float | None = None,
    high_frequency_hz: float | None = None,
    **fields: Any,
) -> BandLimitedRandomExcitation:
    """Seeded Gaussian acceleration with a flat PSD in a band; see BandLimitedRandomParams."""
    return BandLimitedRandomExcitation(
        _params(
            BandLimitedRandomParams,
            rms_acceleration_m_per_s2=rms_acceleration_m_per_s2,
            low_frequency_hz=low_frequency_hz,
            high_frequency_hz=high_frequency_hz,
            **fields,
        )
    )


def iso8608_road(
    road_class: Any = None, speed_m_per_s: float | None = None, **fields: Any
) -> Iso8608RoadExcitation:
    """ISO 8608 road (class "A"-"H") at constant speed; see Iso8608RoadParams."""
    if road_class is not None:
        road_class = _enum(Iso8608Class, road_class, "road_class")
    return Iso8608RoadExcitation(
        _params(Iso8608RoadParams, road_class=road_class, speed_m_per_s=speed_m_per_s, **fields)
    )


def iso7096(em_class: Any = None, **fields: Any) -> Iso7096Excitation:
    """ISO 7096 input signal of class "EM1"-"EM9" (or 1-9); see Iso7096Params."""
    if em_class is not None:
        em_class = _enum(Iso7096Class, em_class, "em_class")
    return Iso7096Excitation(_params(Iso7096Params, em_class=em_class, **fields))


def iso7096_target_psd(em_class: Any, f: Any) -> Any:
    """Target acceleration PSD G(f) [(m/s²)²/Hz] of an ISO 7096 class at frequencies `f` [Hz]."""
    return _iso7096_target_psd(_enum(Iso7096Class, em_class, "em_class"), f)


def iso7096_band_gain(em_class: Any, f: Any) -> Any:
    """|H_band(f)| of the 8-pole band in which an ISO 7096 class's r.m.s. is specified."""
    return _iso7096_band_gain(_enum(Iso7096Class, em_class, "em_class"), f)


def iso7096_spec(em_class: Any) -> Iso7096ClassSpec:
    """Definition of an ISO 7096 class: filters, G_max, target r.m.s. and band."""
    return _iso7096_spec(_enum(Iso7096Class, em_class, "em_class"))


def half_sine_shock(
    peak_acceleration_m_per_s2: float | None = None,
    *,
    peak_displacement_m: float | None = None,
    **fields: Any,
) -> HalfSineShockExcitation:
    """Compensated half-sine shock given its peak acceleration or peak displacement."""
    return HalfSineShockExcitation(
        _params(
            HalfSineShockParams,
            peak_acceleration_m_per_s2=peak_acceleration_m_per_s2,
            peak_displacement_m=peak_displacement_m,
            **fields,
        )
    )


def replay(
    time_s: Any,
    values: Any = None,
    *,
    quantity: Any = "acceleration",
    time_column: str = "time_s",
    value_column: str | None = None,
    **fields: Any,
) -> ReplayExcitation:
    """Replay a record given as arrays ``(time_s, values)`` or as a CSV path with named columns.

    `quantity` is "acceleration" or "displacement"; for a CSV file `value_column` names the values
    (default: the quantity's name). Other fields as in ReplayParams.
    """
    params = _params(ReplayParams, quantity=_enum(ReplayQuantity, quantity, "quantity"), **fields)
    if isinstance(time_s, (str, os.PathLike)):
        if values is not None:
            raise ValueError("values: must be omitted when time_s is a CSV path")
        column = value_column if value_column is not None else params.quantity.name
        return ReplayExcitation.from_csv(os.fspath(time_s), time_column, column, params)
    if values is None:
        raise ValueError("values: required when time_s is an array")
    return ReplayExcitation(
        np.asarray(time_s, dtype=float).ravel(), np.asarray(values, dtype=float).ravel(), params
    )


#: The excitation strings of :func:`from_spec` (the campaign axis "excitation", ``simulate``).
SPEC_GRAMMAR = (
    'ISO 7096 "EM1"–"EM9", "road:<A-H>:<speed m/s>", "random:<rms m/s²>" '
    '(0.5–10 Hz), "shock:<peak m/s²>" (half-sine, 0.1 s), "replay:<rig log .csv/.h5>" (its '
    "platform_acceleration column, truncated to duration_s)"
)


def from_spec(spec: str, duration_s: float = 60.0, seed: int = 1) -> Excitation:
    """The platform motion named by a string (see ``SPEC_GRAMMAR``).

    Parameters
    ----------
    spec : str
        "EM3", "road:C:10", "random:1.5", "shock:9.81" or "replay:<rig log>".
    duration_s : float, optional
        Length of the record [s] (a shock lasts at most 5 s; a replay is cut to it).
    seed : int, optional
        Seed of the random kinds (EM classes, road, random).

    Returns
    -------
    Excitation
        Raises ValueError for a string that is none of these, naming it.
    """
    if not isinstance(spec, str):
        raise TypeError(
            f"excitation spec: expected a string such as 'EM3', got {type(spec).__name__}"
        )
    kind, _, rest = spec.partition(":")
    if kind.upper().startswith("EM") and not rest:
        return iso7096(kind.upper(), duration_s=duration_s, seed=seed)
    if kind == "road":
        cls, _, speed = rest.partition(":")
        return iso8608_road(cls, float(speed), duration_s=duration_s, seed=seed)
    if kind == "random":
        return band_limited_random(float(rest), 0.5, 10.0, duration_s=duration_s, seed=seed)
    if kind == "replay":
        from activeseat import io  # the log readers sit above this module

        log = io.load_log(rest)
        t, a = log.column("time"), log.column("platform_acceleration")
        if t is None or a is None:
            raise ValueError(f"replay log '{rest}' has no time and platform_acceleration columns")
        sel = t <= t[0] + duration_s
        return replay(t[sel] - t[0], a[sel])
    if kind == "shock":
        return half_sine_shock(float(rest), pulse_duration_s=0.1, duration_s=min(duration_s, 5.0))
    raise ValueError(f"excitation '{spec}' is not one of {SPEC_GRAMMAR}")
