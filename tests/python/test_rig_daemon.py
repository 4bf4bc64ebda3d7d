"""activeseatd as a real process against activeseat-virtual-rig (udp backend on 127.0.0.1): the
telemetry it writes loads with activeseat.io.load_log (HDF5 and CSV), has every cycle, and the
logged signals round-trip into activeseat.identify.fit_plant. The closed-loop, SIGTERM and SIGKILL
cases at the C++ level are in tests/cpp/test_device_daemon.cpp."""

from __future__ import annotations

import re
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from rig_test_config import (
    LOCK_STEP_READ_TIMEOUT_S,
    LOCK_STEP_WATCHDOG_FRAMES,
    STALL_TOLERANT_SUPERVISOR,
    call_when_up,
)

from activeseat import excitation as ex
from activeseat import identify, io
from activeseat.params import load_params
from activeseat.rig import find_executable

ROOT = Path(__file__).resolve().parents[2]
CONTROLLER = ROOT / "data" / "controllers" / "default.toml"
SINE_HZ, SINE_AMP_M = 1.5, 0.008


def _binary(name: str) -> Path:
    return find_executable(name)  # FileNotFoundError (a failure, not a skip) if not built


def _wait_cycles(client, n: int, timeout_s: float = 30.0) -> None:
    """Polls status until the RT loop has run `n` more cycles (the deadline only stops a hang)."""
    until = client.status()["cycle"] + n
    deadline = time.monotonic() + timeout_s
    while (cycle := client.status()["cycle"]) < until:
        assert time.monotonic() < deadline, (
            f"cycle {cycle} after {timeout_s} s, waiting for {until}"
        )
        time.sleep(0.01)


def _run(tmp_path: Path, cycles: int, log_format: str) -> Path:
    """One daemon run of `cycles` cycles, armed, lock-step with the virtual rig; returns the log."""
    rig = subprocess.Popen(
        [
            str(_binary("activeseat-virtual-rig")),
            "--clock", "host",
            "--watchdog-frames", str(LOCK_STEP_WATCHDOG_FRAMES),
            "--sine-hz", str(SINE_HZ),
            "--sine-amp-m", str(SINE_AMP_M),
        ],
        stderr=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    try:
        line = rig.stderr.readline()
        port = int(re.search(r":(\d+) \(clock", line).group(1))
        cfg = tmp_path / "rig.toml"
        cfg.write_text(
            f'backend = "udp"\ncontroller_file = "{CONTROLLER}"\n'
            f"[udp]\nbox_port = {port}\n"
            f"[rt]\npriority = 0\npaced_read_timeout_s = {LOCK_STEP_READ_TIMEOUT_S}\n"
            f'[log]\ndir = "{tmp_path}"\nformat = "{log_format}"\nautostart = true\n'
            f'[control]\nsocket = "{tmp_path / "activeseatd.sock"}"\n'
        )
        daemon = subprocess.Popen(
            [str(_binary("activeseatd")), "--config", str(cfg), "--cycles", str(cycles)],
            stderr=subprocess.PIPE,
            text=True,
        )
        reply = call_when_up(tmp_path / "activeseatd.sock", {"id": 1, "cmd": "arm"})
        assert reply["ok"], reply
        assert reply["id"] == 1
        _, err = daemon.communicate(timeout=120)
        assert daemon.returncode == 0, err
    finally:
        rig.terminate()
        rig.communicate(timeout=30)
    suffix = ".csv" if log_format == "csv" else ".h5"
    logs = sorted(tmp_path.glob(f"activeseat-*{suffix}"))
    assert len(logs) == 1, logs
    return logs[0]


@pytest.fixture(scope="module")
def hdf5_log(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("daemon_h5"), 4000, "hdf5")


def test_hdf5_telemetry_loads_with_every_cycle(hdf5_log):
    log = io.load_log(hdf5_log)
    assert log.schema == "plant"
    meta = log.metadata
    assert meta["format_version"] == 1
    assert meta["sample_rate_hz"] == 500.0
    assert meta["complete"] is True
    assert meta["log_overflows"] == 0
    # 4000 cycles, then the disarm ramp that `--cycles` ends with (ramp_s = 0.5 s: 250 cycles).
    n = meta["records"]
    assert n == 4000 + 250
    assert meta["controller_file"] == CONTROLLER.read_text()
    assert 'backend = "udp"' in meta["config"]
    assert any("arm -> armed" in e for e in meta["events"])
    data = log.data
    assert list(data.columns) == meta["columns"]
    np.testing.assert_array_equal(data["cycle"], np.arange(n))
    ramp = data.iloc[4000:]
    assert (ramp["supervisor_state"].iloc[:-1] == 3).all()  # disarming ...
    assert ramp["supervisor_state"].iloc[-1] == 0 and ramp["drive_enable"].iloc[-1] == 0  # idle
    assert (np.diff(ramp["ramp_gain"]) <= 0).all() and ramp["ramp_gain"].iloc[-1] == 0
    np.testing.assert_array_equal(np.diff(data["sequence"]), 1)  # lock-step: no gap
    # The time column is the loop's sample time; in lock-step it must follow the box's own
    # clock (t_device_ns, stamped by the virtual rig), an independent time base.
    t_dev = data["t_device_ns"].to_numpy() / 1e9
    np.testing.assert_allclose(data["time"] - data["time"][0], t_dev - t_dev[0], atol=1e-9)
    # The columns are the physical signals: x = x_s − x_b, the command is 0 V when disabled.
    np.testing.assert_allclose(
        data["deformation"], data["seat_displacement"] - data["platform_displacement"], atol=1e-15
    )
    assert (data["command"][data["drive_enable"] == 0] == 0).all()
    assert (data["drive_enable"] == 1).sum() > 3000
    assert data.attrs["units"]["seat_acceleration"] == "m/s²"


def test_csv_telemetry_loads_like_the_hdf5_one(tmp_path):
    log = io.load_log(_run(tmp_path, 600, "csv"))
    assert log.schema == "plant"
    assert log.metadata["records"] == 600 + 250  # with the disarm ramp at the end
    np.testing.assert_array_equal(log.data["cycle"], np.arange(850))


def test_logged_data_round_trip_into_fit_plant(hdf5_log):
    """The rig's platform is the known sine of the virtual rig's command line, so its acceleration
    is added on the rig's own clock (t_device_ns); the 1-DOF plant fitted to the deformation, driven
    by that and the logged command, must explain the record. A wrong sign, unit or time base in
    any logged column would break the fit."""
    log = io.load_log(hdf5_log)
    data = log.data.copy()
    t_rig = data["t_device_ns"].to_numpy() / 1e9
    sine = ex.sine(
        SINE_HZ, displacement_amplitude_m=SINE_AMP_M, duration_s=1e9, fade_in_s=1.0
    )  # the virtual rig's excitation (cpp/device/virtual_rig.cpp, VirtualRigExcitation)
    x_b, _, a_b = sine.evaluate(t_rig)
    # The platform sensor saw that motion (to the ADC's resolution, 1.5 µm).
    np.testing.assert_allclose(data["platform_displacement"], x_b, atol=5e-6)
    data["platform_acceleration"] = a_b
    keep = ["time", "deformation", "platform_acceleration", "command"]
    plant_log = io.make_log(data[keep], {"schema": "plant", "sample_rate_hz": 500.0})
    truth = load_params(ROOT / "data" / "params" / "paper_nominal.toml")
    m = truth.driver_seat.m_s_kg + truth.driver_seat.m_d_kg
    result = identify.fit_plant(plant_log, initial={"m_kg": m}, progress=False)
    assert result.ok, result.message
    print("fit_plant on the daemon log:", {k: result.stats[k] for k in ("fit_r2", "fit_nrmse")})
    assert result.stats["fit_r2"] > 0.9, result.stats


def test_rig_client_drives_the_real_daemon(tmp_path):
    """activeseat.rig.RigClient (written against the contract) with the real activeseatd on the
    sim backend: the commands, the error classes of refusals and a complete log at stop_log."""
    from activeseat import rig

    sock = tmp_path / "d.sock"
    cfg = tmp_path / "sim.toml"
    cfg.write_text(
        f'backend = "sim"\ncontroller_file = "{CONTROLLER}"\n'
        "[sim]\nsine_amplitude_m = 0.0\n[rt]\npriority = 0\n"
        f'[log]\ndir = "{tmp_path}"\n[control]\nsocket = "{sock}"\n' + STALL_TOLERANT_SUPERVISOR
    )
    proc = rig.start_daemon(cfg, socket_path=sock)  # returns once the socket answers
    with rig.RigClient(sock) as client:
        st = client.status()
        assert st["state"] == "idle" and st["backend"] == "sim" and st["pid"] == proc.pid
        with pytest.raises(rig.RigError) as refused:
            client.reset()
        assert refused.value.code == "rejected"
        with pytest.raises(rig.RigRequestError) as bad:
            client.start_excitation("sine:2")
        assert bad.value.code == "invalid_argument"
        path = client.start_log("run.h5")["path"]
        assert path == str(tmp_path / "run.h5")
        assert client.arm()["state"] == "armed"
        client.wait_for("running")
        assert client.start_excitation("sine:2:1.0", duration_s=5.0)["name"] == "sine:2:1.0"
        assert client.status()["excitation"]["active"] is True
        # Past the switch-in (25 cycles ahead), the 1 s fade-in and one period at full amplitude,
        # on the plant's clock: the loop's cycles (a sleep may pass without the loop running).
        _wait_cycles(client, 25 + 500 + 250)
        client.stop_excitation()
        client.disarm()
        client.wait_for("idle")
        stopped = client.stop_log()
        assert stopped["path"] == path and stopped["overflows"] == 0
        log = io.load_log(path)
        assert len(log.data) == stopped["records"]
        # The started sine's displacement amplitude A/ω², to the ADC's resolution.
        peak = log.data["platform_displacement"].abs().max()
        assert peak == pytest.approx(1.0 / (2 * np.pi * 2.0) ** 2, abs=2e-5)
        client.shutdown()
    proc.wait_for_event("start_excitation sine:2:1.0")  # the event log on stderr
    assert proc.stop(timeout_s=30) == 0, "\n".join(proc.events[-10:])


def test_help_names_the_shipped_config_templates(tmp_path):
    """``activeseatd --help`` names the shipped templates, which are the ones
    ``rig_config_templates()`` finds, and the sim template runs as it is."""
    from activeseat.rig import rig_config_templates

    out = subprocess.run(
        [str(_binary("activeseatd")), "--help"], capture_output=True, text=True, timeout=30
    )
    assert out.returncode == 0, out.stderr
    m = re.search(r"Configuration templates: (\S+)/sim\.toml .*?(\S+)/udp\.toml", out.stdout)
    assert m, out.stdout
    named = Path(m.group(1))
    templates = rig_config_templates()
    assert set(templates) == {"sim", "udp"}
    for name, path in templates.items():
        assert (named / f"{name}.toml").read_text() == path.read_text()
    run = subprocess.run(
        [str(_binary("activeseatd")), "--config", str(named / "sim.toml"), "--cycles", "50"],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=tmp_path,
    )
    assert run.returncode == 0, run.stdout + run.stderr
