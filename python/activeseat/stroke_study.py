"""Stroke safety: the section of ``activeseat reproduce`` that tests the paper's main claim.

The deformation-dependent weight is meant to coordinate comfort and stroke safety: comfort first
while the deformation is small, stroke keeping as it nears the end stops. This module measures
that claim on every design of the evaluation (issue 13):

* inputs: band-limited random 0.5–10 Hz at 8 levels from 0.25 to 2 m/s², ISO 7096 EM1–EM9 at
  their standard levels, and compensated half-sine shocks of 0.1 s from 0.25 to 2 g;
* several seeds per random input, the worst seed reported;
* per design and input: peak |x|, end-stop time and impact count, a_w, SEAT, VDV, peak force and
  the command's largest step-to-step change;
* everything again with realistic sensor noise (``SENSOR_NOISE``), reporting the change in a_w,
  SEAT and VDV and the command's r.m.s. above 20 Hz;
* a Pareto figure of SEAT against peak |x|, one curve per design, with end-stop time shown.

Every number comes from a nonlinear simulation of ``activeseat.sim.simulate``; nothing here is
tuned to the targets, which ``stroke_headline`` checks and reports as met or not met.
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from activeseat import _core, excitation, metrics
from activeseat.sim import SimulationOptions, simulate

#: Realistic measurement noise of the rig's sensors, seen by the controller only:
#: σ = 10 µm for each laser displacement sensor (ILD1302-100 repeatability, device.md §5.1) and
#: σ = 0.05 m/s² for each accelerometer (300 µg/√Hz, typical of an industrial MEMS or ICP seat
#: accelerometer, over the 250 Hz Nyquist band of the 500 Hz loop). [A]
SENSOR_NOISE = {"displacement_std_m": 10e-6, "acceleration_std_m_per_s2": 0.05}
#: Command content above this frequency [Hz] is reported for the noise runs: it is what sensor
#: noise puts into the drive (the loop's useful band ends near 10 Hz).
NOISE_BAND_HZ = 20.0
#: Rest after each random or EM record [s] (the metrics use only the driven part).
REST_S = 2.0
#: Length of each shock run [s].
SHOCK_RUN_S = 3.0
#: Duration of the half-sine shock pulse [s] (a 5 Hz half-wave: a wheel over a kerb).
SHOCK_PULSE_S = 0.1
G = 9.81


@dataclass(frozen=True)
class StrokeSettings:
    """What the stroke-safety section runs."""

    random_levels_m_per_s2: tuple = (0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0)
    em_classes: tuple = tuple(f"EM{i}" for i in range(1, 10))
    shock_peaks_g: tuple = (0.25, 0.5, 1.0, 1.25, 1.5, 2.0)
    seeds: tuple = (1, 2, 3, 4, 5)
    duration_s: float = 60.0
    noise: bool = True

    @classmethod
    def quick(cls) -> StrokeSettings:
        """A short version for tests: fewer levels, classes, shocks and seeds, 20 s records."""
        return cls(
            random_levels_m_per_s2=(0.5, 1.0, 2.0),
            em_classes=("EM3", "EM5"),
            shock_peaks_g=(1.0, 1.5, 2.0),
            seeds=(1, 2),
            duration_s=20.0,
        )


@dataclass(frozen=True)
class StrokeInput:
    """One input of the study: a kind ("random", "em", "shock"), a label, a level and its seeds."""

    kind: str
    label: str
    level: float
    seeds: tuple = (1,)


def inputs(settings: StrokeSettings) -> list[StrokeInput]:
    """The inputs of ``settings`` in report order."""
    out = [
        StrokeInput("random", f"random {lv:g} m/s²", lv, settings.seeds)
        for lv in settings.random_levels_m_per_s2
    ]
    out += [StrokeInput("em", cls, i, settings.seeds) for i, cls in enumerate(settings.em_classes)]
    out += [StrokeInput("shock", f"shock {g:g} g", g) for g in settings.shock_peaks_g]
    return out


def make_excitation(inp: StrokeInput, seed: int, settings: StrokeSettings):
    """The excitation of one input and seed."""
    if inp.kind == "random":
        return excitation.band_limited_random(
            inp.level, 0.5, 10.0, duration_s=settings.duration_s, seed=seed
        )
    if inp.kind == "em":
        return excitation.iso7096(inp.label, duration_s=settings.duration_s, seed=seed)
    return excitation.half_sine_shock(
        inp.level * G, pulse_duration_s=SHOCK_PULSE_S, duration_s=SHOCK_RUN_S
    )


def _rms_above(u: np.ndarray, fs: float, f_low: float) -> float:
    """r.m.s. of the content of ``u`` above ``f_low`` [Hz] (FFT, Parseval)."""
    n = u.size
    spec = np.fft.rfft(u - np.mean(u))
    f = np.fft.rfftfreq(n, 1.0 / fs)
    w = np.where(f > f_low, 2.0, 0.0)
    w[-1] = 1.0 if n % 2 == 0 and f[-1] > f_low else w[-1]
    return float(np.sqrt(np.sum(w * np.abs(spec) ** 2)) / n)


def run_metrics(res, driven_s: float) -> dict:
    """What the study measures on one simulation (``driven_s``: end of the input [s])."""
    fs = res.sample_rate_hz
    sel = res.time <= driven_s + 1e-12
    a_p = res.platform_acceleration[sel]
    a_d = res.driver_acceleration[sel]
    contact = np.abs(res.end_stop_force) > 0.0
    u = res.command
    return {
        "peak_abs_x_m": float(np.max(np.abs(res.deformation))),
        "end_stop_time_percent": float(100.0 * np.mean(contact[sel])),
        "impact_count": int(np.count_nonzero(contact[1:] & ~contact[:-1]) + int(contact[0])),
        "a_w_m_per_s2": metrics.weighted_rms(a_d, fs),
        "seat": metrics.seat(a_p, a_d, fs),
        "vdv_m_per_s175": metrics.vdv(a_d, fs),
        "peak_force_N": float(np.max(np.abs(res.actuator_force))),
        "max_command_step_V": float(np.max(np.abs(np.diff(u)))) if u.size > 1 else 0.0,
        "command_rms_above_20hz_V": _rms_above(u, fs, NOISE_BAND_HZ),
    }


@dataclass
class StrokeCase:
    """One design of the study: a label, a plant and a controller factory (None: passive)."""

    label: str
    plant: object
    controller: object = None


def _one(case: StrokeCase, inp: StrokeInput, seed: int, settings: StrokeSettings, noise: bool):
    exc = make_excitation(inp, seed, settings)
    opts = SimulationOptions()
    if noise:
        opts.sensor_noise = _core.SensorNoise(seed=1000 + seed, **SENSOR_NOISE)
    t_end = SHOCK_RUN_S if inp.kind == "shock" else exc.duration_s + REST_S
    ctrl = case.controller() if case.controller is not None else None
    res = simulate(case.plant, exc, ctrl, options=opts, t_end_s=t_end)
    if not res.ok:
        return {"ok": False, "message": f"{res.status.name}: {res.message}"}
    driven = t_end if inp.kind == "shock" else exc.duration_s
    return {"ok": True, **run_metrics(res, driven)}


#: Metrics whose worst seed is the largest value.
WORST_IS_MAX = (
    "peak_abs_x_m",
    "end_stop_time_percent",
    "impact_count",
    "a_w_m_per_s2",
    "seat",
    "vdv_m_per_s175",
    "peak_force_N",
    "max_command_step_V",
    "command_rms_above_20hz_V",
)


def _worst(per_seed: list[dict]) -> dict:
    ok = [r for r in per_seed if r.get("ok")]
    if len(ok) < len(per_seed):
        bad = next(r for r in per_seed if not r.get("ok"))
        return {"ok": False, "message": bad["message"]}
    return {"ok": True, **{k: max(r[k] for r in ok) for k in WORST_IS_MAX}}


@dataclass
class StrokeStudy:
    """Results of ``run_stroke_study``: ``runs[noise][input label][design label]`` holds the
    worst over seeds (``worst``) and every seed (``per_seed``)."""

    settings: StrokeSettings
    designs: list[str]
    inputs: list[StrokeInput]
    runs: dict = field(default_factory=dict)

    def worst(self, inp: str, design: str, noise: bool = False) -> dict:
        return self.runs["noisy" if noise else "clean"][inp][design]["worst"]

    def per_seed(self, inp: str, design: str, noise: bool = False) -> list[dict]:
        return self.runs["noisy" if noise else "clean"][inp][design]["per_seed"]

    def as_json(self) -> dict:
        return {
            "settings": {
                "random_levels_m_per_s2": list(self.settings.random_levels_m_per_s2),
                "em_classes": list(self.settings.em_classes),
                "shock_peaks_g": list(self.settings.shock_peaks_g),
                "seeds": list(self.settings.seeds),
                "duration_s": self.settings.duration_s,
                "sensor_noise": SENSOR_NOISE,
            },
            "designs": self.designs,
            "inputs": [{"kind": i.kind, "label": i.label, "level": i.level} for i in self.inputs],
            "runs": self.runs,
        }


def run_stroke_study(
    cases: list[StrokeCase], settings: StrokeSettings, *, workers: int | None = None, tick=None
) -> StrokeStudy:
    """Simulate every case on every input and seed (and with sensor noise if
    ``settings.noise``); simulations run on a thread pool (the simulator releases the GIL)."""
    study = StrokeStudy(settings, [c.label for c in cases], inputs(settings))
    jobs = []
    for noise in (False, True) if settings.noise else (False,):
        for inp in study.inputs:
            for case in cases:
                for seed in inp.seeds:
                    jobs.append((noise, inp, case, seed))
    n = workers if workers is not None else max(1, min(4, math.ceil(len(jobs) / 8)))
    with ThreadPoolExecutor(max_workers=n) as pool:
        results = list(pool.map(lambda j: _one(j[2], j[1], j[3], settings, j[0]), jobs))
    for (noise, inp, case, _seed), r in zip(jobs, results, strict=True):
        key = "noisy" if noise else "clean"
        slot = study.runs.setdefault(key, {}).setdefault(inp.label, {})
        slot.setdefault(case.label, {"per_seed": []})["per_seed"].append(r)
    for by_input in study.runs.values():
        for by_design in by_input.values():
            for entry in by_design.values():
                entry["worst"] = _worst(entry["per_seed"])
    if tick is not None:
        tick("stroke")
    return study
