"""The campaign's mapping from axis values to the plant and the simulation options, checked
against PlantParams built by hand.

Both campaign engines (the C++ batch runner and the Python reference path) get their plant from
the same campaign.runs._setup, so their agreement (test_campaign_batch.py) says nothing about
whether an axis lands on the right field. Here the expected plant is written out from the documented
meaning of each axis (campaign.NUMERIC_AXES, activeseat.params.scaled_plant, math.md):

* m_d_kg: the driver mass m_d.
* k_s_N_per_m: the suspension stiffness, through the scissor's horizontal spring. With the arm
  length L and height h0, tan θ0 = h0/√(L² − h0²) and k_s = k_h·tan²θ0 (math.md eq. 40 without
  preload), so k_h = k_s·(L² − h0²)/h0², computed here from the geometry of the params file.
* c_s_N_s_per_m: the suspension damping, through the Bouc–Wen viscous term (c_s = c_eq = c_h,
  eq. 46) and the suspension's c_s.
* f_c_N, bw_alpha_N_per_m, bw_beta_per_m, bw_gamma_per_m: friction f_c and Bouc–Wen α, β, γ.
* delay_s: a constant actuation delay τ; the two noise axes: the σ of the controller's displacement
  and acceleration sensors, seeded with the run's seed; seed: the excitation record's seed.

The whole parameter tree is compared (save_params of both sides, field by field), so an axis that
also changed an unrelated field would fail too. The base values come from the TOML file read here.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import pytest

from activeseat import campaign
from activeseat.params import load_params, save_params

PARAMS = Path(__file__).resolve().parents[2] / "data" / "params"
STUDY = {"plant": "paper_nominal", "seed": 11, "duration_s": 2.0}


def toml_values(name: str) -> dict:
    """The params file's values by section (each entry is {value = …} or a bare value)."""
    with (PARAMS / f"{name}.toml").open("rb") as f:
        raw = tomllib.load(f)
    return {
        sec: {k: (v["value"] if isinstance(v, dict) and "value" in v else v) for k, v in d.items()}
        for sec, d in raw.items()
        if isinstance(d, dict)
    }


def hand_built(base: str, run: dict):
    """The plant ``run`` should simulate, by the documented meaning of each axis."""
    src = toml_values(base)
    p = load_params(base)
    if "m_d_kg" in run:
        p.driver_seat.m_d_kg = run["m_d_kg"]
    if "k_s_N_per_m" in run:
        L, h0 = src["scissor"]["arm_length_m"], src["scissor"]["h0_m"]
        tan2 = h0**2 / (L**2 - h0**2)
        p.suspension.k_s_N_per_m = run["k_s_N_per_m"]
        p.scissor.k_h_N_per_m = run["k_s_N_per_m"] / tan2
    if "c_s_N_s_per_m" in run:
        p.suspension.c_s_N_s_per_m = run["c_s_N_s_per_m"]
        p.bouc_wen.c_h_N_s_per_m = run["c_s_N_s_per_m"]
    if "f_c_N" in run:
        p.friction.f_c_N = run["f_c_N"]
    for name in ("alpha_N_per_m", "beta_per_m", "gamma_per_m"):
        if f"bw_{name}" in run:
            setattr(p.bouc_wen, name, run[f"bw_{name}"])
    return p


def tree(p, tmp_path: Path, tag: str) -> dict:
    path = save_params(p, tmp_path / f"{tag}.toml")
    with Path(path).open("rb") as f:
        return tomllib.load(f)


def assert_same_plant(got, want, tmp_path):
    a, b = tree(got, tmp_path, "got"), tree(want, tmp_path, "want")
    assert a.keys() == b.keys()
    diffs = []
    for sec in a:
        if not isinstance(a[sec], dict):
            continue  # the set's name
        assert a[sec].keys() == b[sec].keys(), sec
        for k in a[sec]:
            x, y = a[sec][k], b[sec][k]
            same = math.isclose(x, y, rel_tol=1e-12) if isinstance(x, float) else x == y
            if not same:
                diffs.append(f"{sec}.{k}: campaign {x!r}, by hand {y!r}")
    assert not diffs, "\n".join(diffs)


RUNS = [
    ("paper_nominal", {"m_d_kg": 90.0}),
    ("paper_nominal", {"k_s_N_per_m": 6000.0}),
    ("paper_nominal", {"c_s_N_s_per_m": 300.0, "f_c_N": 0.0}),
    ("paper_nominal", {"bw_alpha_N_per_m": 2500.0, "bw_beta_per_m": 90.0, "bw_gamma_per_m": -30.0}),
    (
        "paper_perturbed",
        {"m_d_kg": 55.0, "k_s_N_per_m": 3800.0, "c_s_N_s_per_m": 700.0, "f_c_N": 25.0},
    ),
]


@pytest.mark.parametrize(("base", "run"), RUNS, ids=lambda v: str(v))
def test_plant_axes_land_on_the_documented_fields(base, run, tmp_path):
    want = hand_built(base, run)
    study = dict(STUDY, plant=base)
    plant, *_ = campaign.runs._setup(study, run)
    assert_same_plant(plant, want, tmp_path)
    # The C++ engine's batch gets that same plant.
    assert_same_plant(campaign.runs._batch_run(study, run).plant, want, tmp_path)
    # And each axis did move its field away from the base (a no-op mapping would pass the
    # comparison only if the hand-built side were a no-op too).
    base_tree, want_tree = tree(load_params(base), tmp_path, "b"), tree(want, tmp_path, "w")
    assert base_tree != want_tree


def test_k_s_axis_keeps_the_scissor_relation(tmp_path):
    """k_s = k_h tan²θ0 holds for the shipped sets, and the axis keeps it at the new k_s."""
    for base in ("paper_nominal", "paper_perturbed"):
        src = toml_values(base)
        L, h0 = src["scissor"]["arm_length_m"], src["scissor"]["h0_m"]
        tan2 = h0**2 / (L**2 - h0**2)
        assert src["scissor"]["k_h_N_per_m"] * tan2 == pytest.approx(
            src["suspension"]["k_s_N_per_m"], rel=1e-12
        )
        plant, *_ = campaign.runs._setup(dict(STUDY, plant=base), {"k_s_N_per_m": 5100.0})
        assert plant.scissor.k_h_N_per_m * tan2 == pytest.approx(5100.0, rel=1e-12)


def test_delay_noise_and_seed_axes_set_the_options():
    run = {
        "delay_s": 0.013,
        "displacement_noise_m": 2e-5,
        "acceleration_noise_m_per_s2": 0.03,
        "seed": 5,
    }
    plant, exc, _, opts, _ = campaign.runs._setup(STUDY, run)
    assert opts.delay.kind.name == "constant"
    assert opts.delay.tau_s == 0.013
    assert opts.sensor_noise.displacement_std_m == 2e-5
    assert opts.sensor_noise.acceleration_std_m_per_s2 == 0.03
    assert opts.sensor_noise.seed == 5
    assert "seed 5" in repr(exc)  # the excitation record of the run's seed
    # Without the axes: no noise, the study's seed, and the simulator's default delay (the
    # plant's τ̄: DelayProfile.tau_s NaN).
    _, exc0, _, opts0, _ = campaign.runs._setup(STUDY, {})
    assert opts0.sensor_noise.displacement_std_m == 0.0
    assert opts0.sensor_noise.acceleration_std_m_per_s2 == 0.0
    assert math.isnan(opts0.delay.tau_s)
    assert f"seed {STUDY['seed']}" in repr(exc0)
    assert plant.actuator.tau_bar_s == toml_values("paper_nominal")["actuator"]["tau_bar_s"]
