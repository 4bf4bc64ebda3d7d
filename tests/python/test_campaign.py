"""Campaigns: the same study on every executor gives the same numbers, resume, invalid studies."""

from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import activeseat as a
from activeseat import campaign, metrics

STUDY = {
    "study": {
        "name": "small",
        "sampling": "lhs",
        "samples": 3,
        "seed": 7,
        "duration_s": 6.0,
        "batch_size": 2,
    },
    "axes": {
        "m_d_kg": {"min": 50.0, "max": 110.0},
        "delay_s": {"min": 0.0, "max": 0.02},
        "excitation": ["EM5", "random:1.0"],
        "controller": ["passive", "default"],
    },
}


def _numbers(df: pd.DataFrame) -> pd.DataFrame:
    return df.drop(columns=["wall_s"]).sort_values("run_id").reset_index(drop=True)


@pytest.fixture(scope="module")
def serial():
    return campaign.run_study(STUDY, executor="serial", progress=False)


def test_expand_crosses_lists_and_stratifies_the_samples(serial):
    study = campaign.load_study(STUDY)
    runs = campaign.expand(study)
    assert len(runs) == 2 * 2 * 3
    assert len({r["run_id"] for r in runs}) == len(runs)
    # Latin hypercube: each of the 3 strata of every continuous axis holds exactly one sample,
    # and every (excitation, controller) pair sees the same samples (paired comparison).
    for axis, (lo, hi) in (("m_d_kg", (50.0, 110.0)), ("delay_s", (0.0, 0.02))):
        for combo in {(r["excitation"], r["controller"]) for r in runs}:
            v = [r[axis] for r in runs if (r["excitation"], r["controller"]) == combo]
            strata = sorted(int((x - lo) / (hi - lo) * 3) for x in v)
            assert strata == [0, 1, 2]
    assert len(serial.results) == len(runs) and serial.ran == len(runs)


def test_a_run_equals_a_direct_simulation(serial):
    row = serial.results.query("controller == 'default' and excitation == 'EM5'").iloc[0]
    plant = a.params.scaled_plant(a.load_params("paper_nominal"), m_d_kg=row["m_d_kg"])
    exc = a.excitation.iso7096("EM5", duration_s=6.0, seed=7)
    f = a._core.load_controller_file(str(a.params.data_dir() / "controllers" / "default.toml"))
    res = a.simulate(
        plant,
        exc,
        a.AdaptiveWeightedController(f.controller),
        t_end_s=6.0 + campaign.REST_S,
        delay_s=row["delay_s"],
    )
    sel = res.time <= 6.0
    fs = res.sample_rate_hz
    seat = metrics.seat(res.platform_acceleration[sel], res.driver_acceleration[sel], fs)
    assert row["seat"] == pytest.approx(seat, rel=1e-12)
    assert row["max_abs_x_m"] == pytest.approx(np.max(np.abs(res.deformation[sel])), rel=1e-12)
    assert row["peak_force_N"] <= plant.actuator.F_max_N


@pytest.mark.parametrize("executor", ["local", "threads", "dask", "ray"])
def test_executors_match_the_serial_run_bit_for_bit(serial, executor):
    if executor == "dask":
        pytest.importorskip("distributed")
    if executor == "ray":
        pytest.importorskip("ray")
    r = campaign.run_study(STUDY, executor=executor, workers=2, progress=False)
    assert r.executor == executor
    pd.testing.assert_frame_equal(_numbers(r.results), _numbers(serial.results), check_exact=True)


def test_resume_after_interruption(tmp_path, serial):
    out = tmp_path / "study"
    first = campaign.run_study(STUDY, out, executor="serial", progress=False, max_batches=2)
    assert first.ran == 4 and first.skipped == 0
    assert len(list((out / "parts").glob("part-*.parquet"))) == 2
    second = campaign.run_study(STUDY, out, executor="local", workers=2, progress=False)
    assert second.skipped == 4 and second.ran == len(serial.results) - 4
    pd.testing.assert_frame_equal(
        _numbers(second.results), _numbers(serial.results), check_exact=True
    )
    df, study = campaign.load_results(out)
    assert study["name"] == "small" and len(df) == len(serial.results)
    # The parts folder is one Parquet dataset: pandas reads it whole (temporary files hidden).
    loaded = campaign.load_results(out)
    assert loaded.study == study
    direct = pd.read_parquet(out / "parts").sort_values("run_id").reset_index(drop=True)
    pd.testing.assert_frame_equal(_numbers(direct), _numbers(loaded.frame), check_exact=True)


def test_a_folder_from_before_parts_resumes(tmp_path, serial):
    """Parts at the top level of the folder (written before parts/ existed) are read, and a
    resumed study adds its parts in parts/ without redoing them."""
    out = tmp_path / "old"
    campaign.run_study(STUDY, out, executor="serial", progress=False, max_batches=1)
    for p in (out / "parts").glob("part-*.parquet"):
        p.rename(out / p.name)
    (out / "parts").rmdir()
    again = campaign.run_study(STUDY, out, executor="serial", progress=False)
    assert again.skipped == 2 and again.ran == len(serial.results) - 2
    pd.testing.assert_frame_equal(
        _numbers(again.results), _numbers(serial.results), check_exact=True
    )
    third = campaign.run_study(STUDY, out, executor="serial", progress=False)
    assert third.ran == 0 and third.skipped == len(serial.results)
    other = {**STUDY, "study": {**STUDY["study"], "name": "other"}}
    with pytest.raises(ValueError, match="another study"):
        campaign.run_study(other, out, executor="serial", progress=False)


@pytest.mark.parametrize(
    ("patch", "needle"),
    [
        ({"study": {"sampling": "sobol"}}, "study.sampling"),
        ({"study": {"samples": 0}}, "study.samples"),
        ({"study": {"colour": 1}}, "study.colour"),
        ({"axes": {"mass": [70.0]}}, "axes.mass"),
        ({"axes": {"m_d_kg": {"min": 90.0, "max": 50.0}}}, "axes.m_d_kg.max"),
        ({"axes": {"m_d_kg": [70.0, -1.0]}}, "axes.m_d_kg[1]"),
        ({"axes": {"excitation": ["EM3", "bumpy"]}}, "axes.excitation[1]"),
        ({"axes": {"controller": ["nope.toml"]}}, "axes.controller[0]"),
        ({"study": {"sampling": "grid"}}, "points"),
        ({"axes": {"displacement_noise_m": [-1e-4]}}, "axes.displacement_noise_m[0]"),
        # Hostile values: a name that would write outside out/campaign, absurd sizes.
        ({"study": {"name": "../../../x"}}, "study.name"),
        ({"study": {"name": ".hidden"}}, "study.name"),
        ({"study": {"name": ""}}, "study.name"),
        ({"study": {"samples": 10**9}}, "study.samples"),
        (
            {
                "study": {"sampling": "grid"},
                "axes": {
                    "m_d_kg": {"min": 50.0, "max": 90.0, "points": 2000},
                    "delay_s": {"min": 0.0, "max": 0.02, "points": 1},
                    "seed": list(range(600)),
                },
            },
            "runs (at most 1,000,000",
        ),
    ],
)
def test_invalid_study_names_the_field(patch, needle):
    data = {"study": {**STUDY["study"]}, "axes": {**STUDY["axes"]}}
    for table, values in patch.items():
        data[table].update(values)
    with pytest.raises(ValueError, match=re.escape(needle)):
        campaign.load_study(data)


def test_cli_runs_a_study_file_and_reports_errors(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(
        '[study]\nname = "cli"\nsampling = "grid"\nduration_s = 4.0\nbatch_size = 4\n'
        "[axes]\nm_d_kg = { min = 55.0, max = 95.0, points = 3 }\n"
        'controller = ["passive", "default"]\nexcitation = ["EM5"]\n'
    )
    out = tmp_path / "res"
    cmd = [sys.executable, "-m", "activeseat.cli", "campaign", str(path), "--out", str(out)]
    proc = subprocess.run([*cmd, "--no-progress"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert "study 'cli': 6 runs" in proc.stdout
    df, _ = campaign.load_results(out)
    assert sorted(df["m_d_kg"].unique()) == [55.0, 75.0, 95.0]
    assert (out / "seat_ecdf.png").read_bytes()[:4] == b"\x89PNG"
    assert "Campaign 'cli'" in (out / "summary.md").read_text()
    path.write_text('[study]\nsampling = "grid"\n[axes]\nm_d_kg = { min = 55.0, max = 95.0 }\n')
    proc = subprocess.run([*cmd, "--no-progress"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 2 and "axes.m_d_kg.points" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_comfort_fraction_counts_runs_meeting_the_targets(serial):
    df = serial.results
    table = campaign.comfort_fraction(df, {"seat": 0.5})
    for ctrl, g in df.groupby("controller"):
        expected = np.mean((g["seat"] < 0.5) & g["stable"] & g["ok"])
        assert table.loc[ctrl, "meets_targets"] == pytest.approx(expected)
        assert table.loc[ctrl, "seat_worst"] == g["seat"].max()


def test_replay_axis_plays_a_rig_log():
    path = a.io.rig_logs_dir() / "plant_random_500hz.csv"
    log = a.io.load_log(path)
    exc = campaign.make_excitation(f"replay:{path}", 3.0, 1)
    t = log.column("time")
    n = int(np.sum(t <= t[0] + 3.0))
    # Inside the record (past the tapers) the replayed acceleration is the logged one up to the
    # replay's drift removal, which subtracts a cubic from the displacement: a linear function
    # of time in the acceleration (ReplayExcitation, step 2).
    mid = slice(n // 3, 2 * n // 3)
    tt = (t - t[0])[mid]
    diff = exc.evaluate(tt)[2] - log.column("platform_acceleration")[mid]
    line = np.polyval(np.polyfit(tt, diff, 1), tt)
    assert np.max(np.abs(diff - line)) < 1e-6
    with pytest.raises(ValueError, match=r"axes.excitation\[0\].*not found"):
        campaign.load_study({**STUDY, "axes": {"excitation": ["replay:/no/such.csv"]}})


def test_sensor_noise_axes_reach_the_controller():
    study = {
        "study": {**STUDY["study"], "sampling": "grid", "duration_s": 4.0},
        "axes": {
            "displacement_noise_m": [0.0, 2e-4],
            "acceleration_noise_m_per_s2": [0.0, 0.2],
            "controller": ["default"],
            "excitation": ["EM5"],
        },
    }
    df = campaign.run_study(study, executor="serial", progress=False).results
    assert len(df) == 4

    def row(disp: bool, acc: bool):
        q = f"(displacement_noise_m > 0) == {disp} and (acceleration_noise_m_per_s2 > 0) == {acc}"
        return df.query(q).iloc[0]

    quiet, noisy = row(False, False), row(True, True)
    # The noise changes what the controller does (its force), not the platform input.
    assert noisy["a_w_platform_m_per_s2"] == quiet["a_w_platform_m_per_s2"]
    # Each axis on its own reaches the controller: 0.2 mm on the displacements and 0.2 m/s² on
    # the accelerometer move the RMS force by several per cent (about 7 % and 50 %), far more
    # than a rounding difference or a noise that is lost or scaled down on the way.
    f0 = quiet["rms_force_N"]
    for r in (row(True, False), row(False, True), noisy):
        assert r["a_w_platform_m_per_s2"] == quiet["a_w_platform_m_per_s2"]
        assert abs(r["rms_force_N"] - f0) > 0.02 * f0, (r["rms_force_N"], f0)
    assert row(False, True)["rms_force_N"] > f0  # accelerometer noise passes to the actuator
    assert bool(noisy["stable"])
