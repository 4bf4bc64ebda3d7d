"""Warnings and errors a user can act on (issue 14 item 5): mass-fixed warnings, the full
non-identifiable set, Ceres output routed to logging, column aliases, unreadable files and a
failed fit that writes nothing."""

from __future__ import annotations

import logging
import warnings
from pathlib import Path

import numpy as np
import pytest

from activeseat import cli, identify, io

LOGS = Path(__file__).resolve().parents[2] / "data" / "rig_logs"

TRUTH = {"m_kg": 3.0, "k_N_per_m": 4e4, "c_N_s_per_m": 15.0, "alpha_N_per_m": 6e4}
TRUTH |= {"beta_per_m": 600.0, "gamma_per_m": -900.0}


def _force_log(column: str = "actuator_force", truth=TRUTH, scale: float = 1.0):
    t = np.arange(0, 1.5, 1 / 600)
    f = scale * (30 * np.sin(2 * np.pi * 9 * t) + 20 * np.sin(2 * np.pi * 31 * t + 0.5))
    x = identify.simulate(truth, {"time": t, "actuator_force": f}, friction=False)["deformation"]
    return io.make_log({"time": t, column: f, "deformation": x}, {"schema": "plant"})


def test_force_is_an_alias_of_actuator_force_in_plant_logs(tmp_path):
    log = _force_log("force")
    assert "actuator_force" in log.data and "force" not in log.data
    path = tmp_path / "measured.csv"
    path.write_text(
        '# schema = "plant"\ntime,force,x\n'
        + "".join(f"{k / 100},{k % 3},{k % 5}\n" for k in range(9))
    )
    assert list(io.load_log(path).data.columns) == ["time", "actuator_force", "deformation"]
    with pytest.raises(ValueError, match=r"'forse' \(did you mean 'force'\?\)"):
        io.make_log({"time": [0, 1], "forse": [0, 1], "deformation": [0, 1]}, {"schema": "plant"})


def test_force_driven_fit_frees_the_mass_and_warns_when_it_is_fixed():
    log = _force_log()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a free mass: no warning
        res = identify.fit_plant(log, friction=False, initial=TRUTH, progress=False)
    assert not res.fixed["m_kg"] and res.params["m_kg"] == pytest.approx(3.0, rel=1e-6)
    with pytest.warns(identify.IdentificationWarning, match="m_kg is fixed at 80 kg"):
        identify.fit_plant(log, friction=False, fixed=["m_kg"], progress=False, max_iterations=3)


def test_command_fit_with_the_default_mass_warns():
    log = io.load_log(LOGS / "plant_sweep_small_1khz.h5")
    short = io.make_log(log.data.iloc[:600], log.metadata)
    with pytest.warns(identify.IdentificationWarning, match="default 80 kg"):
        identify.fit_plant(short, progress=False, max_iterations=2)


def test_not_identifiable_lists_the_whole_scale_invariant_set():
    """With m and k_u both free the response depends on m, k, c, f_c, α and k_u only through
    their ratios to m (plant_fit.hpp): every one of them is in the near-null space."""
    log = io.load_log(LOGS / "plant_sweep_small_1khz.h5")
    short = io.make_log(log.data.iloc[:1500], log.metadata)
    truth = log.metadata["true_values"]
    res = identify.fit_plant(short, initial=truth, free=["m_kg"], progress=False)
    assert res.status == identify.FitStatus.not_identifiable
    scale_set = {"m_kg", "k_N_per_m", "c_N_s_per_m", "f_c_N", "alpha_N_per_m", "k_u_N_per_V"}
    assert scale_set <= set(res.unidentifiable), res.unidentifiable
    for name in scale_set:
        assert name in res.message


def test_failed_starts_go_to_logging_not_stderr(capfd, caplog):
    """A start whose model output is not finite (a very stiff friction term on the 600 Hz
    grid): the Ceres lines are in the result and the logger, never on stderr."""
    log = _force_log()
    caplog.set_level(logging.INFO, logger="activeseat.identify")
    res = identify.fit_plant(
        log,
        initial={**TRUTH, "m_kg": 1.0, "f_c_N": 5e3, "v_eps_m_per_s": 1e-5},
        substeps=1,
        max_iterations=5,
        progress=False,
    )
    err = capfd.readouterr().err
    assert "InitGoogleLogging" not in err and "Terminating" not in err, err
    assert res.stats["failed_starts"] >= 1
    assert res.status == identify.FitStatus.failed
    assert res.solver_log and any("Terminating" in line for line in res.solver_log)
    assert any("Ceres" in r.getMessage() for r in caplog.records)
    assert any("starts failed" in r.getMessage() for r in caplog.records)


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("", "the file is empty"),
        ('# schema = "plant"\n', "only metadata lines"),
        ('# schema = "plant"\ntime,deformation,command\n', "a header row .* but no data rows"),
        ("time,deformation,command\n0,0,0\n", "no metadata 'schema'"),
        ('# schema = "plant"\ntime,deformation,command\n0,0,0\n0.1,0.2', "2 of 3 fields"),
        (
            '# schema = "plant"\ntime,deformation,command\n0,0,0\n0.1,abc,0\n',
            "'abc' is not a number",
        ),
    ],
)
def test_unreadable_csv_raises_value_error_naming_the_file(tmp_path, content, message):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    with pytest.raises(ValueError, match=message) as exc:
        io.load_log(path)
    assert str(path) in str(exc.value)


def test_empty_and_truncated_hdf5_raise_value_error_naming_the_file(tmp_path):
    empty = tmp_path / "empty.h5"
    empty.write_bytes(b"")
    with pytest.raises(ValueError, match="empty") as exc:
        io.load_log(empty)
    assert str(empty) in str(exc.value)
    whole = (LOGS / "plant_sweep_small_1khz.h5").read_bytes()
    cut = tmp_path / "cut.h5"
    cut.write_bytes(whole[: len(whole) // 2])
    with pytest.raises(ValueError, match="truncated") as exc:
        io.load_log(cut)
    assert str(cut) in str(exc.value)
    garbage = tmp_path / "text.h5"
    garbage.write_text("not hdf5")
    with pytest.raises(ValueError, match="not a readable HDF5 file"):
        io.load_log(garbage)


def test_cli_failed_fit_writes_nothing_to_out(tmp_path, capsys):
    """The only start is unstable on the 600 Hz grid (c·h/m = 1e5/1200 ≫ 2.8, the RK4 limit):
    the fit fails and --out is not even created."""
    log = io.save_log(tmp_path / "stiff.csv", _force_log())
    out = tmp_path / "out"
    argv = ["fit", str(log), "--out", str(out), "--starts", "1", "--no-progress"]
    argv += ["--set", "m_kg=1", "--set", "c_N_s_per_m=1e5"]
    assert cli.main(argv) == 1
    assert "nothing written" in capsys.readouterr().err
    assert not out.exists()


def test_cli_fit_whose_params_cannot_be_written_writes_nothing(tmp_path, capsys):
    """A converged fit of a 3 kg toy plant cannot go into the paper_nominal base (m_s = 15 kg):
    the clear error comes before any file is written."""
    log = io.save_log(tmp_path / "toy.csv", _force_log())
    out = tmp_path / "out"
    argv = ["fit", str(log), "--out", str(out), "--starts", "1", "--no-progress"]
    argv += ["--fix", "f_c_N=0"] + [f"--set={k}={v}" for k, v in TRUTH.items()]
    assert cli.main(argv) == 2
    assert "must exceed m_s" in capsys.readouterr().err
    assert not out.exists()


def test_cli_fit_of_a_measured_force_log_with_the_new_options(tmp_path):
    """A seat-sized plant (the paper_nominal base needs m > m_s = 15 kg): 30 kg, the toy
    plant's frequencies and deformation, a softening loop (the params TOML needs β + γ > 0)."""
    seat = {**TRUTH, "m_kg": 30.0, "k_N_per_m": 4e5, "c_N_s_per_m": 150.0}
    seat |= {"alpha_N_per_m": 6e5, "gamma_per_m": 300.0}
    log = io.save_log(tmp_path / "force.csv", _force_log(truth=seat, scale=10.0))
    out = tmp_path / "out"
    argv = ["fit", str(log), "--out", str(out), "--starts", "1", "--no-progress"]
    argv += ["--fix", "f_c_N=0", "--interpolation", "bandlimited", "--skip", "0.05"]
    argv += ["--std-errors", "sandwich"] + [f"--set={k}={v}" for k, v in seat.items()]
    assert cli.main(argv) == 0
    report = (out / "identified_plant_1dof.json").read_text()
    assert '"std_error_method": "sandwich"' in report
    assert (out / "identified_plant_1dof.toml").exists()
    assert not list(out.glob("*.partial*"))
