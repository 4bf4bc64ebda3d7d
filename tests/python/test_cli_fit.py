"""`activeseat fit` end to end on the shipped synthetic rig logs: the params TOML it writes loads
and carries values within 3 standard errors of the true values recorded in the logs (regression data
made by the library's own simulator, activeseat.simulate, through tools/make_rig_logs.py; the
independent check of a log is test_rig_logs_model.py), the report table and the
overlay plot are produced, and bad arguments fail with a message. Also the alternative inputs:
component logs that record the suspension height instead of the deformation, and plant logs driven
by a measured actuator force instead of the command."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from activeseat import cli, identify, io
from activeseat.params import load_params

LOGS = Path(__file__).resolve().parents[2] / "data" / "rig_logs"

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _check_within(values: dict[str, float], report: dict, truth: dict[str, float]) -> None:
    params = report["parameters"]
    for name, value in values.items():
        se = params[name]["std_error"]
        assert se is not None and se > 0, name
        assert abs(value - truth[name]) <= 3.0 * se, f"{name} = {value} ± {se}, true {truth[name]}"


def test_fit_component_cli_writes_params_report_and_plot(tmp_path: Path):
    out = tmp_path / "fit"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "activeseat.cli",
            "fit",
            str(LOGS / "component_sweep_1khz.h5"),
            "--validation",
            str(LOGS / "component_sine_500hz.csv"),
            "--out",
            str(out),
            "--no-progress",
        ],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    truth = io.load_log(LOGS / "component_sweep_1khz.h5").metadata["true_values"]
    report = json.loads((out / "identified_component.json").read_text())
    assert report["status"] == "converged" and report["model"] == "component"
    # The report table on the terminal lists every free parameter with its standard error.
    for name in report["free_names"]:
        row = next(line for line in proc.stdout.splitlines() if line.startswith(name + " "))
        value, se = (float(v) for v in row.split()[1:3])
        assert value == pytest.approx(report["parameters"][name]["value"], rel=1e-5)
        assert se == pytest.approx(report["parameters"][name]["std_error"], rel=1e-2)
    assert "validation: NRMSE" in proc.stdout
    # The params TOML loads and holds the identified values (the names of the params schema).
    params = load_params(out / "identified_component.toml")
    bw, fr = params.bouc_wen, params.friction
    values = {
        "f_c_N": fr.f_c_N,
        "v_eps_m_per_s": fr.v_eps_m_per_s,
        "c_h_N_s_per_m": bw.c_h_N_s_per_m,
        "alpha_N_per_m": bw.alpha_N_per_m,
        "beta_per_m": bw.beta_per_m,
        "gamma_per_m": bw.gamma_per_m,
    }
    _check_within(values, report, truth)
    assert bw.A == truth["A"] and bw.n == truth["n"]  # fixed at 1 by default
    png = out / "identified_component_overlay.png"
    assert png.read_bytes()[:8] == PNG_MAGIC and png.stat().st_size > 20_000


def test_fit_plant_cli_in_process_with_fixed_mass(tmp_path: Path, capsys):
    sweeps = [str(LOGS / f"plant_sweep_{a}_1khz.h5") for a in ("small", "large")]
    truth = io.load_log(sweeps[0]).metadata["true_values"]
    toml = tmp_path / "seat.toml"
    argv = ["fit", *sweeps, "--model", "1dof", "--fix", f"m_kg={truth['m_kg']}"]
    argv += ["--starts", "1", "--out", str(toml), "--no-progress"]
    assert cli.main(argv) == 0
    assert "plant_1dof: converged" in capsys.readouterr().out
    report = json.loads((tmp_path / "seat.json").read_text())
    assert report["parameters"]["m_kg"] == {"value": truth["m_kg"], "std_error": 0.0, "fixed": True}
    params = load_params(toml)
    assert params.driver_seat.m_d_kg + params.driver_seat.m_s_kg == pytest.approx(truth["m_kg"])
    values = {
        "k_N_per_m": params.suspension.k_s_N_per_m,
        "c_N_s_per_m": params.suspension.c_s_N_s_per_m,
        "f_c_N": params.friction.f_c_N,
        "alpha_N_per_m": params.bouc_wen.alpha_N_per_m,
        "beta_per_m": params.bouc_wen.beta_per_m,
        "gamma_per_m": params.bouc_wen.gamma_per_m,
    }
    _check_within(values, report, truth)
    assert (tmp_path / "seat_overlay.png").read_bytes()[:8] == PNG_MAGIC


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--set", "bogus=1"], "no parameter named 'bogus'"),
        (["--set", "f_c_N"], "expected NAME=VALUE"),
        (["--fix", "f_c_N=abc"], "not a number"),
        (["--model", "1dof"], "schema 'component'"),
        ([str(LOGS / "plant_random_500hz.csv")], "mix schemas"),
        (["--h0", "0.15", "--model", "1dof"], "component logs only"),
    ],
)
def test_fit_cli_bad_arguments(tmp_path: Path, capsys, argv, message):
    log = str(LOGS / "component_sine_500hz.csv")
    rc = cli.main(["fit", log, *argv, "--out", str(tmp_path), "--no-progress"])
    assert rc == 2
    assert message in capsys.readouterr().err


def test_fit_cli_not_identifiable_writes_no_params(tmp_path: Path, capsys):
    # Monotone motion: z follows x on one branch, so β and γ enter only as β + γ.
    t = np.arange(0, 1.0, 1e-3)
    x = 0.01 * t + 0.01 * t**2
    v = 0.01 + 0.02 * t
    z = (1 - np.exp(-150.0 * x)) / 150.0  # ż = ẋ(1 − (β+γ) z), β + γ = 150
    force = 30 * np.tanh(v / 0.005) + 400 * v + 4000 * z
    log = io.save_log(
        tmp_path / "monotone.csv",
        {"time": t, "deformation": x, "deformation_rate": v, "force": force},
        {"schema": "component"},
    )
    out = tmp_path / "out"
    assert cli.main(["fit", str(log), "--starts", "1", "--out", str(out)]) == 1
    captured = capsys.readouterr()
    assert "not_identifiable" in captured.out and "no params written" in captured.err
    report = json.loads((out / "identified_component.json").read_text())
    assert report["status"] == "not_identifiable"
    assert {"beta_per_m", "gamma_per_m"} <= set(report["unidentifiable"])
    assert report["parameters"]["beta_per_m"]["value"] is None  # NaN written as null
    assert not (out / "identified_component.toml").exists()
    assert (out / "identified_component_overlay.png").read_bytes()[:8] == PNG_MAGIC


def test_fit_cli_missing_log(tmp_path: Path, capsys):
    assert cli.main(["fit", str(tmp_path / "none.csv"), "--out", str(tmp_path)]) == 2
    assert "log file not found" in capsys.readouterr().err


def test_shipped_logs_resolve_by_name():
    assert "component_sweep_1khz.h5" in io.shipped_logs()
    by_name = io.load_log("component_sweep_1khz.h5")
    assert by_name.path == io.rig_logs_dir() / "component_sweep_1khz.h5"
    assert by_name.path.resolve() == (LOGS / "component_sweep_1khz.h5").resolve()


# ---- height as the motion input --------------------------------------------------------------


H0_M = 0.15


def _height_log(log, h0_in_metadata=True, with_rate=False):
    cols = {"time": log.column("time"), "height": H0_M + log.column("deformation")}
    if with_rate:
        cols["deformation_rate"] = log.column("deformation_rate")
    cols["force"] = log.column("force")
    meta = {"schema": "component", "name": "height_log"}
    if h0_in_metadata:
        meta["h0_m"] = H0_M
    return io.make_log(cols, meta)


def test_component_fit_from_height_equals_fit_from_deformation():
    # Without a rate column the rate is differentiated from the motion, and with k0 and f0
    # free the deformation enters the force directly: both paths must see x = h − h0.
    log = io.load_log(LOGS / "component_sine_500hz.csv")
    no_rate = io.make_log(log.data.drop(columns="deformation_rate"), log.metadata)
    kwargs = {"free": ["k0_N_per_m", "f0_N"], "progress": False}
    ref = identify.fit_component(no_rate, **kwargs)
    assert ref.ok, ref.message
    for height, h0 in ((_height_log(log), None), (_height_log(log, False), H0_M)):
        res = identify.fit_component(height, h0_m=h0, **kwargs)
        assert res.ok, res.message
        for name, value in ref.params.items():
            assert res.params[name] == pytest.approx(value, rel=1e-6, abs=1e-9), name
        pred = identify.predict_component(height, res)["force"]
        np.testing.assert_allclose(
            pred, identify.predict_component(no_rate, ref)["force"], rtol=1e-6, atol=1e-6
        )
    # h0 too large by Δ shifts x by −Δ, which the offset absorbs (f0 + k0·Δ); k0 is unchanged.
    shifted = identify.fit_component(_height_log(log, False), h0_m=H0_M + 0.01, **kwargs)
    assert shifted.params["k0_N_per_m"] == pytest.approx(ref.params["k0_N_per_m"], rel=1e-5)
    assert shifted.params["f0_N"] == pytest.approx(
        ref.params["f0_N"] + 0.01 * ref.params["k0_N_per_m"], rel=1e-4, abs=1e-6
    )


def test_height_log_without_h0_is_rejected():
    log = io.load_log(LOGS / "component_sine_500hz.csv")
    with pytest.raises(ValueError, match="no h0_m"):
        identify.fit_component(_height_log(log, False, with_rate=True))
    with pytest.raises(ValueError, match="h0_m = nan"):
        identify.fit_component(_height_log(log, False, with_rate=True), h0_m=float("nan"))
    with pytest.raises(ValueError, match="at least one of deformation, height"):
        io.make_log({"time": [0.0, 1.0], "force": [0.0, 1.0]}, {"schema": "component"})


# ---- actuator force as the plant drive -------------------------------------------------------


def test_plant_fit_driven_by_measured_actuator_force(tmp_path: Path):
    # The shipped sweeps were simulated with a constant force gain and no actuator dynamics, so
    # the actuator force is k_u·u exactly; logged as a force, the fit needs no k_u.
    logs = []
    for a in ("small", "large"):
        log = io.load_log(LOGS / f"plant_sweep_{a}_1khz.h5")
        truth = log.metadata["true_values"]
        data = log.data.drop(columns="command")
        data["actuator_force"] = truth["k_u_N_per_V"] * log.column("command")
        logs.append(io.make_log(data, log.metadata))
    assert identify.plant_drive(logs[0]) == "actuator_force"
    # This "force" is the held command scaled, so it is continued by zero-order hold (the
    # default for a measured actuator_force is bandlimited).
    result = identify.fit_plant(
        logs,
        initial={"m_kg": truth["m_kg"]},
        interpolation={"actuator_force": "zoh"},
        progress=False,
    )
    assert result.ok, result.message
    assert result.fixed["k_u_N_per_V"] and result.params["k_u_N_per_V"] == 1.0
    for name in ("k_N_per_m", "c_N_s_per_m", "f_c_N", "alpha_N_per_m", "beta_per_m"):
        se = result.std_errors[name]
        assert abs(result.params[name] - truth[name]) <= 3.0 * se, name
    base = load_params("paper_nominal")
    params = identify.to_plant_params(result, base)
    assert params.scissor.k_T_N_m_per_V == base.scissor.k_T_N_m_per_V  # gain not identified
    assert params.suspension.k_s_N_per_m == result.params["k_N_per_m"]
    mixed = [logs[0], io.load_log(LOGS / "plant_sweep_large_1khz.h5")]
    with pytest.raises(ValueError, match="fit them separately"):
        identify.fit_plant(mixed, initial={"m_kg": truth["m_kg"]})
