"""Rig logs → the C++ records of the identification fits and simulations: the drive of a plant
log and the interpolation model of each input channel (cpp/ident/input_interpolation.hpp).

Input interpolation (how a sampled input continues between its samples; the fit, its Jacobian
and :func:`activeseat.identify.simulate` use the same model):

``zoh``
    zero-order hold, u(t) = u_k on [t_k, t_k+1): exact for a DAC command held by the drive, a
    half-sample delay (and gain sinc(f·T): −0.14 dB at f = 0.1/T) for a measured signal.
    Default for ``command``.
``linear``
    first-order hold (gain sinc²(f·T): −0.29 dB at f = 0.1/T, no delay).
``cubic``
    Catmull–Rom cubic (−0.016 dB at f = 0.1/T, −0.24 dB at 0.2/T, no delay).
``bandlimited``
    FFT interpolation, exact for signals band-limited below the Nyquist frequency: periodic
    (the record is one period) with ``periodic=True``, otherwise detrended and zero-padded.
    Default for the measured ``actuator_force`` and ``platform_acceleration``.

A log chooses its models in the metadata key ``interpolation`` (a name for every channel, or a
mapping channel → name); the fits' ``interpolation`` argument overrides it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np

from activeseat import _core
from activeseat.io import RigLog, load_log

InputInterpolation = _core.InputInterpolation

LogLike = RigLog | str | Path

#: The interpolation models by name (``bandlimited`` becomes ``bandlimited_periodic`` for
#: periodic fits).
INTERPOLATIONS: tuple[str, ...] = ("zoh", "linear", "cubic", "bandlimited")

#: The default model of each input channel.
DEFAULT_INTERPOLATION: dict[str, str] = {
    "command": "zoh",
    "actuator_force": "bandlimited",
    "platform_acceleration": "bandlimited",
}

InterpolationChoice = str | Mapping[str, str] | None


def as_log(item: LogLike) -> RigLog:
    """A RigLog, loading a path (TypeError for anything else)."""
    if isinstance(item, RigLog):
        return item
    if isinstance(item, str | Path):
        return load_log(item)
    raise TypeError(f"expected a RigLog or a path, got {type(item).__name__}")


def as_logs(items: LogLike | Iterable[LogLike] | None) -> list[RigLog]:
    """A list of RigLogs from one log, a path, several of them or None."""
    if items is None:
        return []
    if isinstance(items, RigLog | str | Path):
        return [as_log(items)]
    return [as_log(i) for i in items]


def require_schema(log: RigLog, schema: str) -> None:
    """ValueError unless ``log`` has ``schema``."""
    if log.schema != schema:
        raise ValueError(f"{log.name}: schema '{log.schema}' (this fit needs '{schema}' logs)")


def component_deformation(log: LogLike, h0_m: float | None = None) -> np.ndarray:
    """The deformation x [m] of a ``component`` log: its ``deformation`` column, or, for a log
    that records the suspension ``height`` h instead, x = h − h0 (math.md §1, h = h0 + x) with
    h0 = ``h0_m`` if given, else the metadata key ``h0_m`` [m]. ValueError if h0 is unknown or
    not finite. (Only the stiffness term k0·x sees the offset; the rate is the same.)"""
    log = as_log(log)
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


def component_record(log: LogLike, h0_m: float | None = None, *, need_force: bool = True):
    """The C++ ComponentRecord of a ``component`` log (deformation from
    :func:`component_deformation`); without ``need_force`` the force may be absent."""
    log = as_log(log)
    if need_force:
        require_schema(log, "component")
    rate = log.column("deformation_rate")
    force = log.column("force")
    return _core.ComponentRecord(
        name=log.name,
        time_s=log.column("time"),
        deformation_m=component_deformation(log, h0_m),
        deformation_rate_m_per_s=[] if rate is None else rate,
        force_N=[] if force is None else force,
    )


def plant_drive(log: LogLike) -> str:
    """How a ``plant`` log drives the actuator: "command" [V], "actuator_force" [N] (a measured
    force k_u·u, used only when there is no command column) or "none" (platform only)."""
    log = as_log(log)
    if log.column("command") is not None:
        return "command"
    if log.column("actuator_force") is not None:
        return "actuator_force"
    return "none"


def _interpolation_name(log: RigLog, channel: str, choice: InterpolationChoice) -> str:
    for source, value in (
        ("interpolation", choice),
        ("metadata", log.metadata.get("interpolation")),
    ):
        if value is None:
            continue
        if isinstance(value, Mapping):
            unknown = set(value) - set(DEFAULT_INTERPOLATION)
            if unknown:
                raise ValueError(
                    f"{log.name}: {source} names unknown channel(s) {', '.join(sorted(unknown))} "
                    f"(input channels: {', '.join(DEFAULT_INTERPOLATION)})"
                )
            if channel not in value:
                continue
            value = value[channel]
        name = str(value)
        if name not in INTERPOLATIONS:
            raise ValueError(
                f"{log.name}: {source} of '{channel}' = {name!r} "
                f"(allowed: {', '.join(INTERPOLATIONS)})"
            )
        return name
    return DEFAULT_INTERPOLATION[channel]


def input_interpolation(
    log: LogLike, channel: str, choice: InterpolationChoice = None, periodic: bool = False
) -> str:
    """The interpolation model of input ``channel`` of ``log``: ``choice`` (a name, or a mapping
    channel → name), else the log's metadata ``interpolation``, else
    :data:`DEFAULT_INTERPOLATION`; ``bandlimited`` is ``bandlimited_periodic`` when
    ``periodic``. ValueError for an unknown name or channel."""
    if channel not in DEFAULT_INTERPOLATION:
        raise ValueError(
            f"channel '{channel}' (input channels: {', '.join(DEFAULT_INTERPOLATION)})"
        )
    name = _interpolation_name(as_log(log), channel, choice)
    return "bandlimited_periodic" if periodic and name == "bandlimited" else name


def plant_record(
    log: LogLike,
    interpolation: InterpolationChoice = None,
    periodic: bool = False,
    *,
    need_output: bool = True,
):
    """The C++ PlantRecord of a ``plant`` log, with the interpolation model of each input
    (:func:`input_interpolation`). A log driven by ``actuator_force`` passes the force [N] as
    the record's command: fit it with k_u_N_per_V fixed at 1 N/V (as :func:`fit_plant` does).
    Without ``need_output`` (simulations) the deformation may be absent."""
    log = as_log(log)
    if need_output:
        require_schema(log, "plant")
    acc = log.column("platform_acceleration")
    drive = plant_drive(log)
    cmd = log.column(drive) if drive != "none" else None
    x = log.column("deformation")
    record = _core.PlantRecord(
        name=log.name,
        time_s=log.column("time"),
        platform_acceleration_m_per_s2=[] if acc is None else acc,
        command_V=[] if cmd is None else cmd,
        deformation_m=[] if x is None else x,
    )
    if drive != "none":
        name = input_interpolation(log, drive, interpolation, periodic)
        record.command_interpolation = InputInterpolation.__members__[name]
    if acc is not None:
        name = input_interpolation(log, "platform_acceleration", interpolation, periodic)
        record.platform_acceleration_interpolation = InputInterpolation.__members__[name]
    return record


def record_interpolations(record) -> dict[str, str]:
    """The interpolation model names of a PlantRecord's inputs (for the result's stats)."""
    out = {}
    if len(record.command_V):
        out["drive"] = record.command_interpolation.name
    if len(record.platform_acceleration_m_per_s2):
        out["platform_acceleration"] = record.platform_acceleration_interpolation.name
    return out
