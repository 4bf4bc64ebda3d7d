"""Regenerates the synthetic rig logs in data/rig_logs/ with the project's own simulator.

Each log is one simulate() run of a known plant (TRUE_PLANT below: the paper's nominal set with
identification-friendly structure — rigid driver, linear spring, constant force gain, no
actuator low-pass, zero delay, smooth friction — and perturbed values), sampled at 500 Hz or
1 kHz, with Gaussian sensor noise and quantisation added to the logged signals. The metadata of
every file records its provenance (this script, the excitation, the sensors) and the true values
in the names of the fits (activeseat.identify).

    .venv/bin/python tools/make_rig_logs.py [--out data/rig_logs]

The output is deterministic (fixed seeds).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import activeseat
from activeseat import excitation as ex
from activeseat import io
from activeseat.params import ActuatorGainModel, ElasticModel, FrictionModel, load_params

ROOT = Path(__file__).resolve().parent.parent

#: Sensors: (noise standard deviation, quantisation step) per logged column, SI units.
SENSORS = {
    "deformation": (5e-6, 1e-6),  # laser pair: 5 µm noise, 1 µm resolution
    "deformation_rate": (2e-4, 1e-5),  # velocity channel: 0.2 mm/s noise
    "force": (1.0, 0.05),  # load cell: 1 N noise, 0.05 N resolution
    # The shaker controller's acceleration reference, logged quantised: output-error fits take
    # the input as exact, and accelerometer noise would bias them (errors in variables).
    "platform_acceleration": (0.0, 1e-4),
    "command": (0.0, 0.0),  # the logged command is the command sent (exact)
}


def true_plant():
    p = load_params("paper_nominal")
    p.name = "rig_logs_truth"
    p.driver_seat.rigid_driver = True
    p.driver_seat.m_d_kg = 68.0  # m = 83 kg with m_s = 15
    p.suspension.elastic_model = ElasticModel.linear
    p.suspension.k_s_N_per_m = 5000.0
    p.suspension.c_viscous_N_s_per_m = 0.0
    p.friction.model = FrictionModel.smooth
    p.friction.f_c_N = 32.0
    p.friction.v_eps_m_per_s = 0.005
    bw = p.bouc_wen
    bw.enabled = True
    bw.c_h_N_s_per_m = 360.0
    bw.alpha_N_per_m = 4800.0
    bw.A = 1.0
    bw.beta_per_m = 210.0
    bw.gamma_per_m = -40.0
    bw.n = 1.0
    p.actuator.gain_model = ActuatorGainModel.constant
    p.actuator.lowpass_hz = 0.0
    p.actuator.tau_bar_s = 0.0
    p.scissor.k_T_N_m_per_V = 0.42
    return p


def true_values(p) -> dict[str, dict[str, float]]:
    ku = activeseat.SeatPlant(p).force_gain(0.0)
    dissipation = {
        "f_c_N": p.friction.f_c_N,
        "v_eps_m_per_s": p.friction.v_eps_m_per_s,
        "alpha_N_per_m": p.bouc_wen.alpha_N_per_m,
        "A": p.bouc_wen.A,
        "beta_per_m": p.bouc_wen.beta_per_m,
        "gamma_per_m": p.bouc_wen.gamma_per_m,
        "n": p.bouc_wen.n,
    }
    component = {"c_h_N_s_per_m": p.bouc_wen.c_h_N_s_per_m, **dissipation}
    component.update(k0_N_per_m=0.0, f0_N=0.0)
    plant = {
        "m_kg": p.driver_seat.m_d_kg + p.driver_seat.m_s_kg,
        "k_N_per_m": p.suspension.k_s_N_per_m,
        "c_N_s_per_m": p.bouc_wen.c_h_N_s_per_m + p.suspension.c_viscous_N_s_per_m,
        **dissipation,
        "k_u_N_per_V": ku,
    }
    return {"component": component, "plant": plant}


class MultisineCommand(activeseat.Controller):
    """Open-loop actuator command: a sum of sines [V] (the rig's identification signal)."""

    def __init__(self, amplitudes_V, frequencies_hz, phases_rad):
        super().__init__()
        self.terms = list(zip(amplitudes_V, frequencies_hz, phases_rad, strict=True))

    def reset(self):
        pass

    def step(self, sensors):
        t = sensors.time_s
        return float(sum(a * math.sin(2 * math.pi * f * t + ph) for a, f, ph in self.terms))

    def name(self):
        return "multisine_command"


def _sensor(values: np.ndarray, column: str, rng: np.random.Generator) -> np.ndarray:
    sigma, step = SENSORS[column]
    out = values + sigma * rng.standard_normal(values.shape) if sigma > 0 else values.copy()
    if step > 0:
        out = np.round(out / step) * step
    return out


def _run(plant, excitation, rate_hz, t_end_s, controller=None):
    res = activeseat.simulate(
        plant,
        excitation,
        controller,
        sample_time_s=1.0 / rate_hz,
        t_end_s=t_end_s,
        delay_s=0.0,
        substeps=8,
    )
    if not res.ok:
        raise RuntimeError(f"simulation failed: {res.message}")
    if np.max(np.abs(res.end_stop_force)) > 0:
        raise RuntimeError("the motion reached the end stops (outside the fitted model)")
    return res


def _metadata(schema, name, description, rate_hz, seed, excitation_text, truth, extra=None):
    return {
        "schema": schema,
        "name": name,
        "description": description,
        "sample_rate_hz": rate_hz,
        "provenance": {
            "generator": "tools/make_rig_logs.py",
            "simulator": f"activeseat {activeseat.__version__} simulate() (rk4, 8 substeps)",
            "plant": "paper_nominal with rigid driver, linear spring, constant k_u, no "
            "low-pass, zero delay, smooth friction; perturbed values (true_values)",
            "excitation": excitation_text,
            "sensors": {k: {"noise_std": s, "quantisation": q} for k, (s, q) in SENSORS.items()},
            "noise_seed": seed,
        },
        "true_values": truth,
        **(extra or {}),
    }


def component_log(plant, truth, name, exc, exc_text, rate_hz, t_end_s, seed, with_rate=True):
    res = _run(plant, exc, rate_hz, t_end_s)
    rng = np.random.default_rng(seed)
    force = res.friction_force + res.damping_force
    cols = {
        "time": res.time,
        "deformation": _sensor(res.deformation, "deformation", rng),
    }
    if with_rate:
        cols["deformation_rate"] = _sensor(res.deformation_rate, "deformation_rate", rng)
    cols["force"] = _sensor(force, "force", rng)
    meta = _metadata(
        "component",
        name,
        "force-motion record of the gear's friction and Bouc-Wen damping: force = friction_force"
        " + damping_force of the simulated seat",
        rate_hz,
        seed,
        exc_text,
        truth["component"],
    )
    return io.make_log(cols, meta)


def plant_log(plant, truth, name, exc, exc_text, rate_hz, t_end_s, seed, command=None):
    res = _run(plant, exc, rate_hz, t_end_s, command)
    rng = np.random.default_rng(seed)
    cols = {
        "time": res.time,
        "platform_acceleration": _sensor(res.platform_acceleration, "platform_acceleration", rng),
    }
    if command is not None:
        cols["command"] = res.command
    cols["deformation"] = _sensor(res.deformation, "deformation", rng)
    text = exc_text + (f"; command: {command.terms} (V, Hz, rad)" if command is not None else "")
    meta = _metadata(
        "plant",
        name,
        "seat experiment: platform motion and actuator command in, deformation out",
        rate_hz,
        seed,
        text,
        truth["plant"],
    )
    return io.make_log(cols, meta)


def make_all(out: Path) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    plant = true_plant()
    truth = true_values(plant)
    logs = []
    sweep = ex.log_sweep(
        1.0,
        6.0,
        acceleration_amplitude_m_per_s2=1.5,
        duration_s=6.0,
        fade_in_s=0.5,
        fade_out_s=0.5,
    )
    logs.append(
        (
            "component_sweep_1khz.h5",
            component_log(
                plant,
                truth,
                "component_sweep_1khz",
                sweep,
                "log sweep 1-6 Hz, 1.5 m/s², 6 s",
                1000.0,
                6.0,
                11,
            ),
        )
    )
    sine = ex.sine(1.8, 2.0)
    logs.append(
        (
            "component_sine_500hz.csv",
            component_log(
                plant,
                truth,
                "component_sine_500hz",
                sine,
                "sine 1.8 Hz, 2 m/s², 4 s",
                500.0,
                4.0,
                12,
            ),
        )
    )
    cmd_small = MultisineCommand([1.0, 0.7, 0.5], [0.9, 2.3, 4.7], [0.0, 1.1, 2.2])
    cmd_large = MultisineCommand([2.0, 1.4, 1.0], [0.9, 2.3, 4.7], [0.0, 1.1, 2.2])
    logs.append(
        (
            "plant_sweep_small_1khz.h5",
            plant_log(
                plant,
                truth,
                "plant_sweep_small_1khz",
                ex.log_sweep(
                    1.0,
                    8.0,
                    acceleration_amplitude_m_per_s2=0.6,
                    duration_s=6.0,
                    fade_in_s=0.5,
                    fade_out_s=0.5,
                ),
                "log sweep 1-8 Hz, 0.6 m/s², 6 s",
                1000.0,
                6.0,
                21,
                cmd_small,
            ),
        )
    )
    logs.append(
        (
            "plant_sweep_large_1khz.h5",
            plant_log(
                plant,
                truth,
                "plant_sweep_large_1khz",
                ex.log_sweep(
                    1.0,
                    8.0,
                    acceleration_amplitude_m_per_s2=1.2,
                    duration_s=6.0,
                    fade_in_s=0.5,
                    fade_out_s=0.5,
                ),
                "log sweep 1-8 Hz, 1.2 m/s², 6 s",
                1000.0,
                6.0,
                22,
                cmd_large,
            ),
        )
    )
    logs.append(
        (
            "plant_random_500hz.csv",
            plant_log(
                plant,
                truth,
                "plant_random_500hz",
                ex.band_limited_random(1.2, 0.5, 8.0, duration_s=5.0, seed=5, taper_s=0.5),
                "band-limited random 0.5-8 Hz, 1.2 m/s² rms, 5 s (no command)",
                500.0,
                5.0,
                23,
            ),
        )
    )
    paths = []
    for fname, log in logs:
        csv = fname.endswith(".csv")
        kwargs = {"float_format": "%.6g"} if csv else {"signal_dtype": "float32"}
        paths.append(io.save_log(out / fname, log, **kwargs))
    return paths


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "data" / "rig_logs")
    args = parser.parse_args()
    for path in make_all(args.out):
        print(f"{path}  {path.stat().st_size / 1024:.0f} kB")


if __name__ == "__main__":
    main()
