"""Sampled-data simulation of the seat (the C++ simulator; see cpp/sim/simulator.hpp)."""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

import numpy as np

from activeseat import _core
from activeseat.params import PlantParams

Controller = _core.Controller
PassiveController = _core.PassiveController
DeformationFeedbackController = _core.DeformationFeedbackController
DeformationFeedbackParams = _core.DeformationFeedbackParams
SensorSignals = _core.SensorSignals
ControlOutput = _core.ControlOutput
SimulationOptions = _core.SimulationOptions
DelayProfile = _core.DelayProfile
DelayKind = _core.DelayKind
IntegratorKind = _core.IntegratorKind
SimulationStatus = _core.SimulationStatus

#: Recorded signal names, in column order (units: m, m/s, m/s², N, V; rho and friction_mode -).
SIGNAL_NAMES = tuple(_core.simulation_signal_names())
SIGNAL_UNITS = {
    "platform_displacement": "m",
    "platform_velocity": "m/s",
    "platform_acceleration": "m/s²",
    "seat_displacement": "m",
    "seat_acceleration": "m/s²",
    "driver_acceleration": "m/s²",
    "deformation": "m",
    "deformation_rate": "m/s",
    "cushion_deflection": "m",
    "actuator_force": "N",
    "command": "V",
    "delayed_command": "V",
    "hysteresis_state": "m",
    "friction_force": "N",
    "damping_force": "N",
    "end_stop_force": "N",
    "elastic_force": "N",
    "rho": "-",
    "friction_mode": "-",
}


@dataclass
class SimulationResult:
    """Result of :func:`simulate`: ``time`` [s] and named ``outputs`` sampled at t_k.

    Every signal is also an attribute (``result.seat_acceleration``). ``status`` starts at
    ``not_run``; a solver failure or divergence is a status with a ``message``, not an exception.
    """

    time: np.ndarray
    outputs: dict[str, np.ndarray]
    status: SimulationStatus
    message: str
    stats: dict[str, float] = field(default_factory=dict)
    integrator: str = ""
    controller: str = ""
    excitation: str = ""
    #: The recording period T_s·record_every of the options that made the run [s] (NaN: unknown).
    record_period_s: float = math.nan

    @classmethod
    def _from_core(cls, data, options: SimulationOptions | None = None) -> SimulationResult:
        sig = np.asarray(data.signals)
        outputs = {name: sig[:, i].copy() for i, name in enumerate(SIGNAL_NAMES)}
        stats = {
            "wall_time_s": data.wall_time_s,
            "simulated_time_s": data.simulated_time_s,
            "num_steps": data.num_steps,
            "num_rhs_evals": data.num_rhs_evals,
            "num_mode_switches": data.num_mode_switches,
            "num_reinits": data.num_reinits,
        }
        return cls(
            time=np.asarray(data.time),
            outputs=outputs,
            status=data.status,
            message=data.message,
            stats=stats,
            integrator=data.integrator,
            controller=data.controller,
            excitation=data.excitation,
            record_period_s=(
                options.sample_time_s * options.record_every if options is not None else math.nan
            ),
        )

    @property
    def ok(self) -> bool:
        """True if the simulation ran to its end time."""
        return self.status == SimulationStatus.ok

    @property
    def sample_rate_hz(self) -> float:
        """Rate of the recorded samples [Hz]: the configured 1/(T_s·record_every) (500.0, not
        the 499.99999999999955 of the time differences); measured from ``time`` only for a
        result made without options."""
        if math.isfinite(self.record_period_s) and self.record_period_s > 0:
            return 1.0 / self.record_period_s
        return 1.0 / float(np.median(np.diff(self.time)))

    def __getattr__(self, name: str) -> np.ndarray:
        outputs = self.__dict__.get("outputs", {})
        if name in outputs:
            return outputs[name]
        raise AttributeError(f"SimulationResult has no attribute or signal '{name}'")

    def to_pandas(self):
        """A DataFrame indexed by time [s] with one column per signal (units in ``attrs``)."""
        import pandas as pd

        df = pd.DataFrame(self.outputs, index=pd.Index(self.time, name="time"))
        df.attrs["units"] = dict(SIGNAL_UNITS)
        df.attrs.update(
            status=self.status.name,
            message=self.message,
            integrator=self.integrator,
            controller=self.controller,
            excitation=self.excitation,
        )
        return df


def _options(
    options: SimulationOptions | None,
    sample_time_s: float | None,
    t_end_s: float | None,
    integrator: str | IntegratorKind | None,
    substeps: int | None,
    delay_s: float | None,
) -> SimulationOptions:
    # A copy: the caller's object is never modified (it may be shared between threads).
    opt = copy.copy(options) if options is not None else SimulationOptions()
    if sample_time_s is not None:
        opt.sample_time_s = float(sample_time_s)
    if t_end_s is not None:
        opt.t_end_s = float(t_end_s)
    if integrator is not None:
        if isinstance(integrator, str):
            try:
                integrator = IntegratorKind.__members__[integrator]
            except KeyError:
                allowed = ", ".join(IntegratorKind.__members__)
                raise ValueError(f"integrator = '{integrator}' (allowed: {allowed})") from None
        opt.integrator = integrator
    if substeps is not None:
        opt.substeps = int(substeps)
    if delay_s is not None:
        if not math.isfinite(delay_s) or delay_s < 0:
            raise ValueError(f"delay_s = {delay_s} (must be finite and >= 0)")
        opt.delay = DelayProfile(kind=DelayKind.constant, tau_s=float(delay_s))
    return opt


def _excitation(excitation, fs: float | None, timepts, t_end_s: float | None, seed: int):
    """The Excitation of ``simulate``'s second argument (see its docstring)."""
    import pandas as pd

    from activeseat import excitation as ex

    if isinstance(excitation, _core.Excitation | str):
        if fs is not None or timepts is not None:
            raise ValueError("fs, timepts: only for an array of platform accelerations")
        if isinstance(excitation, str):
            duration_s = 60.0 if t_end_s is None else t_end_s
            return ex.from_spec(excitation, duration_s=duration_s, seed=seed)
        return excitation
    if isinstance(excitation, pd.DataFrame):
        if "platform_acceleration" not in excitation.columns:
            raise ValueError(
                "excitation: a DataFrame needs a 'platform_acceleration' column [m/s²] "
                f"(has {', '.join(map(str, excitation.columns))})"
            )
        if timepts is None and fs is None:
            timepts = (
                excitation["time"].to_numpy()
                if "time" in excitation.columns
                else excitation.index.to_numpy()
            )
        excitation = excitation["platform_acceleration"].to_numpy()
    try:
        a = np.asarray(excitation, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(
            "excitation: expected an Excitation (activeseat.excitation), a string such as 'EM3', "
            "or platform accelerations [m/s²] as an array or DataFrame with fs= or timepts=; "
            f"got {type(excitation).__name__}"
        ) from None
    if a.ndim != 1 or a.size < 2:
        raise ValueError(
            f"excitation: platform accelerations must be a 1-D array of >= 2 samples, "
            f"got shape {a.shape}"
        )
    if timepts is None:
        if fs is None:
            raise ValueError("fs: required (or timepts) for an array of platform accelerations")
        if not (math.isfinite(fs) and fs > 0):
            raise ValueError(f"fs = {fs} (must be finite and > 0 Hz)")
        timepts = np.arange(a.size) / float(fs)
    elif fs is not None:
        raise ValueError("fs, timepts: give one of them, not both")
    t = np.asarray(timepts, dtype=float)
    if t.shape != a.shape:
        raise ValueError(f"timepts: {t.shape} samples for {a.shape} accelerations")
    return ex.replay(t - t[0], a)


def simulate(
    plant: PlantParams | _core.SeatPlant,
    excitation,
    controller: Controller | None = None,
    *,
    fs: float | None = None,
    timepts=None,
    seed: int = 1,
    options: SimulationOptions | None = None,
    sample_time_s: float | None = None,
    t_end_s: float | None = None,
    integrator: str | IntegratorKind | None = None,
    substeps: int | None = None,
    delay_s: float | None = None,
) -> SimulationResult:
    """Simulate the seat under a platform motion with a controller.

    Parameters
    ----------
    plant : PlantParams or SeatPlant
        The seat (``load_params("paper_nominal")``, ...).
    excitation : Excitation, str, array or DataFrame
        The platform motion: an :mod:`activeseat.excitation` object; a string of
        :func:`activeseat.excitation.from_spec` ("EM3", "random:1.5", "road:C:10",
        "shock:9.81", "replay:<rig log>"; ``t_end_s`` long, default 60 s, with ``seed``); or
        recorded platform accelerations [m/s²], as ``control.forced_response`` takes ``U``: a
        1-D array with ``fs`` [Hz] or ``timepts`` [s], or a DataFrame with a
        ``platform_acceleration`` column (times from its ``time`` column or its index). Arrays
        are replayed (:func:`activeseat.excitation.replay`: band-limited interpolation, tapered
        ends).
    controller : Controller, optional
        Default: the passive (0 V) controller.
    fs, timepts : optional
        Sample rate [Hz] or sample times [s] of an array excitation.
    seed : int, optional
        Seed of a string excitation's random kinds.
    options : SimulationOptions, optional
        The C++ options; the keywords below override its fields (the object is not modified).
    sample_time_s, t_end_s, integrator, substeps, delay_s : optional
        ``integrator`` is "rk4" (fast, default) or "cvode" (reference); ``delay_s`` sets a
        constant actuation delay (default: the plant's τ̄).

    Returns
    -------
    SimulationResult
        ``time``, the named signals, ``status``, ``to_pandas()``.

    Bad configuration raises ValueError naming the field; an argument of the wrong kind raises
    TypeError saying what is expected.
    """
    if isinstance(plant, PlantParams):
        plant = _core.SeatPlant(plant)
    elif not isinstance(plant, _core.SeatPlant):
        raise TypeError(
            "plant: expected PlantParams (activeseat.load_params) or a SeatPlant, "
            f"got {type(plant).__name__}"
        )
    if controller is None:
        controller = PassiveController()
    elif not isinstance(controller, _core.Controller):
        raise TypeError(
            "controller: expected a Controller (e.g. activeseat.AdaptiveWeightedController), "
            f"got {type(controller).__name__}"
        )
    excitation = _excitation(excitation, fs, timepts, t_end_s, seed)
    opt = _options(options, sample_time_s, t_end_s, integrator, substeps, delay_s)
    return SimulationResult._from_core(_core.simulate(plant, excitation, controller, opt), opt)
