"""The C++ batch runner (engine "cpp", streamed metrics) against the Python reference path
(engine "python": simulate, then the metrics module on the recorded signals)."""

from __future__ import annotations

import math

import pytest

from activeseat import _core, campaign

STUDY = {
    "name": "engines",
    "plant": "paper_nominal",
    "seed": 5,
    "duration_s": 4.0,
    "batch_size": 4,
}
FLOATS = (
    "a_w_platform_m_per_s2",
    "a_w_seat_m_per_s2",
    "seat",
    "vdv_seat_m_per_s175",
    "a8_m_per_s2",
    "peak_force_N",
    "rms_force_N",
    "max_abs_x_m",
    "end_stop_time_percent",
    "saturation_time_percent",
)
RUNS = [
    {"controller": "passive", "excitation": "EM3", "m_d_kg": 55.0},
    {"controller": "default", "excitation": "EM5", "m_d_kg": 95.0, "delay_s": 0.015},
    {"controller": "skyhook", "excitation": "random:1.5", "f_c_N": 25.0},
    # hard enough for the end stops and the voltage limit
    {"controller": "default", "excitation": "random:6.0", "seed": 9},
    {"controller": "passive", "excitation": "random:6.0", "seed": 9, "bw_alpha_N_per_m": 900.0},
    {
        "controller": "default",
        "excitation": "road:C:10",
        "displacement_noise_m": 2e-4,
        "acceleration_noise_m_per_s2": 0.2,
    },
    {"controller": "default", "excitation": "shock:20"},
]


@pytest.fixture(scope="module")
def both():
    cpp = campaign.run_batch(STUDY, RUNS)
    py = [campaign.simulate_run(STUDY, r, engine="python") for r in RUNS]
    return cpp, py


def test_cpp_batch_equals_the_python_reference_to_round_off(both):
    cpp, py = both
    for a, b in zip(cpp, py, strict=True):
        assert a.keys() == b.keys()
        assert a["ok"] and b["ok"], (a["message"], b["message"])
        for key in FLOATS:
            assert math.isclose(a[key], b[key], rel_tol=1e-10, abs_tol=1e-12), (key, a, b)
        for key in ("end_stop_hits", "stable", "message", *RUNS[0]):
            assert a.get(key) == b.get(key), key


def test_the_runs_exercise_contact_saturation_and_settling(both):
    cpp, _ = both
    # Else the comparison above would not cover the end-stop, saturation and stability metrics.
    assert any(r["end_stop_hits"] > 0 for r in cpp)
    assert any(r["saturation_time_percent"] > 0 for r in cpp)
    assert all(r["stable"] for r in cpp)


def test_engine_and_runs_are_checked():
    with pytest.raises(ValueError, match="engine"):
        campaign.run_batch(STUDY, RUNS[:1], engine="fortran")
    exc = campaign.make_excitation("EM3", 1.0, 1)
    bad = _core.BatchRun(
        plant=campaign.axes._base_params("paper_nominal"), excitation=exc, record_s=-1
    )
    good = _core.BatchRun(
        plant=campaign.axes._base_params("paper_nominal"), excitation=exc, record_s=1
    )
    with pytest.raises(ValueError, match=r"runs\[1\]\.record_s"):
        _core.run_batch([good, bad])

    class Mine(_core.Controller):
        def step(self, sensors):
            return 0.0

    with pytest.raises(ValueError, match="C\\+\\+ controller"):
        _core.BatchRun(controller=Mine())


def test_substeps_is_a_validated_study_setting():
    spec = {"study": {"substeps": 0}, "axes": {"m_d_kg": [70.0]}}
    with pytest.raises(ValueError, match="study.substeps"):
        campaign.load_study(spec)
    spec["study"]["substeps"] = 2
    assert campaign.load_study(spec).to_dict()["substeps"] == 2


def test_plant_is_a_categorical_axis():
    spec = {
        "study": {"name": "plants", "sampling": "grid", "duration_s": 4.0, "seed": 2},
        "axes": {
            "plant": ["paper_nominal", "passive_seat"],
            "m_d_kg": {"min": 60.0, "max": 90.0, "points": 2},
            "controller": ["passive"],
            "excitation": ["EM3"],
        },
    }
    df = campaign.run_study(spec, executor="serial", progress=False).results
    assert sorted(df["plant"].unique()) == ["paper_nominal", "passive_seat"]
    assert df["ok"].all() and len(df) == 4
    # Each row is the run of its own plant: the Python reference with that plant set loaded.
    study = campaign.load_study(spec).to_dict()
    for _, row in df.iterrows():
        run = {k: row[k] for k in ("plant", "m_d_kg", "controller", "excitation")}
        ref = campaign.simulate_run(study, run, engine="python")
        assert math.isclose(row["seat"], ref["seat"], rel_tol=1e-10)
        assert math.isclose(row["max_abs_x_m"], ref["max_abs_x_m"], rel_tol=1e-10)
    seat = df.groupby("plant")["seat"].mean()
    assert seat["paper_nominal"] != seat["passive_seat"]
    spec["axes"]["plant"] = ["paper_nominal", "no_such_seat"]
    with pytest.raises(ValueError, match=r"axes\.plant\[1\]"):
        campaign.load_study(spec)
