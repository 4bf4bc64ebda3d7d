"""Standard simulated experiments: stepped-sine transmissibility and random-input runs.

These compose the C++ simulator with the excitation and metrics modules; every simulation runs
in C++ with the GIL released, so frequencies are run on a thread pool.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from activeseat import _core, metrics
from activeseat.params import PlantParams
from activeseat.sim import Controller, SimulationOptions, SimulationResult, simulate

#: math.md §5: 1.5 m/s² sine amplitude, limited to 10 mm platform displacement at low frequency.
DEFAULT_ACCELERATION_M_PER_S2 = 1.5
DEFAULT_MAX_DISPLACEMENT_M = 0.010


@dataclass(frozen=True)
class TransmissibilityCurve:
    """Steady-state transmissibility T(f) = output/input amplitude ratio at each drive frequency.

    ``response`` is the ratio on the fundamental (lock-in at the drive frequency); ``rms_ratio``
    is the ratio of the total r.m.s. values over the same window, which also counts the
    harmonics a nonlinear seat (friction, hysteresis, end stops) adds. Where the two differ, the
    output is distorted."""

    frequency: np.ndarray  #: drive frequencies [Hz]
    response: np.ndarray  #: complex T(f) (lock-in over whole periods after settling)
    output: str  #: the output signal, e.g. "driver_acceleration"
    input: str  #: the input signal, "platform_acceleration"
    label: str = ""
    #: r.m.s.(output)/r.m.s.(input) over the lock-in window [-] (None if not measured)
    rms_ratio: np.ndarray | None = None

    @property
    def magnitude(self) -> np.ndarray:
        """|T(f)| [-]."""
        return np.abs(self.response)

    @property
    def phase_deg(self) -> np.ndarray:
        """arg T(f) [deg]."""
        return np.degrees(np.angle(self.response))

    def peak(self) -> tuple[float, float]:
        """(peak |T|, frequency of the peak [Hz]) over the measured grid."""
        i = int(np.argmax(self.magnitude))
        return float(self.magnitude[i]), float(self.frequency[i])

    def at(self, f_hz: float) -> float:
        """|T| interpolated linearly at ``f_hz`` [Hz]."""
        return float(np.interp(f_hz, self.frequency, self.magnitude))


def _dwell_times(
    f: float,
    settle_periods: int,
    min_settle_s: float,
    measure_periods: int,
    min_measure_s: float,
    fade_periods: int,
) -> tuple[float, float, float]:
    period = 1.0 / f
    fade = fade_periods * period
    settle = max(settle_periods * period, min_settle_s)
    measure = math.ceil(max(measure_periods * period, min_measure_s) / period) * period
    t0 = fade + settle
    return fade, t0, t0 + measure


def stepped_sine_transmissibility(
    plant: PlantParams | _core.SeatPlant,
    frequencies_hz: Sequence[float] | None = None,
    *,
    controller_factory: Callable[[], Controller] | None = None,
    acceleration_amplitude_m_per_s2: float = DEFAULT_ACCELERATION_M_PER_S2,
    max_displacement_m: float = DEFAULT_MAX_DISPLACEMENT_M,
    output: str = "driver_acceleration",
    settle_periods: int = 8,
    min_settle_s: float = 4.0,
    measure_periods: int = 10,
    min_measure_s: float = 2.0,
    fade_periods: int = 2,
    options: SimulationOptions | None = None,
    workers: int | None = None,
    label: str = "",
) -> TransmissibilityCurve:
    """Stepped-sine transmissibility: one simulation per frequency, from rest.

    Each dwell is a sine with a cosine fade-in of ``fade_periods`` periods, amplitude
    ``acceleration_amplitude_m_per_s2`` capped at ``max_displacement_m`` of platform displacement,
    then ``max(settle_periods periods, min_settle_s)`` to settle, then a lock-in over a whole
    number of periods lasting at least ``max(measure_periods periods, min_measure_s)``.
    ``controller_factory`` makes a fresh controller per frequency (default: passive). The seat is
    nonlinear (friction, hysteresis), so T depends on the amplitude: state it with the result.
    """
    if frequencies_hz is None:
        frequencies_hz = np.geomspace(0.5, 10.0, 25)
    freqs = np.asarray(frequencies_hz, dtype=float)
    if freqs.ndim != 1 or freqs.size == 0 or not np.all(np.isfinite(freqs)) or np.any(freqs <= 0):
        raise ValueError("frequencies_hz: must be a non-empty 1-D array of finite values > 0")
    for name, v in (
        ("acceleration_amplitude_m_per_s2", acceleration_amplitude_m_per_s2),
        ("max_displacement_m", max_displacement_m),
    ):
        if not math.isfinite(v) or v <= 0:
            raise ValueError(f"{name} = {v} (must be finite and > 0)")
    if output not in _core.simulation_signal_names():
        raise ValueError(f"output = '{output}' (not a simulation signal)")
    if isinstance(plant, PlantParams):
        plant = _core.SeatPlant(plant)

    def one(f: float) -> complex:
        w = 2.0 * math.pi * f
        amp_x = min(acceleration_amplitude_m_per_s2 / w**2, max_displacement_m)
        fade, t0, t1 = _dwell_times(
            f, settle_periods, min_settle_s, measure_periods, min_measure_s, fade_periods
        )
        exc = _core.SineExcitation(
            _core.SineParams(
                frequency_hz=f, displacement_amplitude_m=amp_x, duration_s=t1, fade_in_s=fade
            )
        )
        opt = options if options is not None else SimulationOptions()
        ctrl = controller_factory() if controller_factory is not None else None
        res = simulate(plant, exc, ctrl, options=opt, t_end_s=t1)
        if not res.ok:
            raise RuntimeError(f"simulation at {f:g} Hz failed: {res.status.name}: {res.message}")
        r = metrics.stepped_sine_ratio(
            res.platform_acceleration, res.outputs[output], timepts=res.time, f=f, t0=t0, t1=t1
        )
        win = (res.time >= t0) & (res.time < t1)
        rms_in = float(np.sqrt(np.mean(res.platform_acceleration[win] ** 2)))
        rms_out = float(np.sqrt(np.mean(res.outputs[output][win] ** 2)))
        return complex(r.ratio), rms_out / rms_in

    n_workers = workers if workers is not None else min(len(freqs), os.cpu_count() or 1)
    with ThreadPoolExecutor(max_workers=max(1, n_workers)) as pool:
        pairs = list(pool.map(one, freqs))
    response = np.array([p[0] for p in pairs], dtype=complex)
    rms_ratio = np.array([p[1] for p in pairs], dtype=float)
    return TransmissibilityCurve(
        freqs, response, output, "platform_acceleration", label, rms_ratio=rms_ratio
    )


@dataclass(frozen=True)
class RideMetrics:
    """ISO 2631-1 / ISO 10326-1 figures of one run (Wk weighting, seat = driver acceleration)."""

    a_w_platform_m_per_s2: float
    a_w_seat_m_per_s2: float
    seat: float
    vdv_seat_m_per_s175: float
    crest_factor_seat: float
    max_abs_deformation_m: float
    max_abs_actuator_force_N: float

    def as_dict(self) -> dict[str, float]:
        return dict(self.__dict__)


def ride_metrics(result: SimulationResult, seat_signal: str = "driver_acceleration") -> RideMetrics:
    """Wk-weighted r.m.s. of platform and seat, SEAT, seat VDV and crest factor, peaks."""
    fs = result.sample_rate_hz
    a_p = result.platform_acceleration
    a_s = result.outputs[seat_signal]
    return RideMetrics(
        a_w_platform_m_per_s2=metrics.weighted_rms(a_p, fs),
        a_w_seat_m_per_s2=metrics.weighted_rms(a_s, fs),
        seat=metrics.seat(a_p, a_s, fs),
        vdv_seat_m_per_s175=metrics.vdv(a_s, fs),
        crest_factor_seat=metrics.crest_factor(a_s, fs),
        max_abs_deformation_m=float(np.max(np.abs(result.deformation))),
        max_abs_actuator_force_N=float(np.max(np.abs(result.actuator_force))),
    )
