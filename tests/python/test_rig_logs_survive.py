"""A log that activeseatd says it wrote can be loaded (issue 18, items 1-3): after a SIGKILL of the
daemon (HDF5 and CSV), with a planted final CSV name, and on a full disk (a 2 MiB tmpfs; only as
root where mounting works). The daemon is a real process on the sim backend; the logs are read
back with activeseat.io.load_log."""

from __future__ import annotations

import os
import subprocess
import time
import uuid
from pathlib import Path

import pytest
from rig_test_config import STALL_TOLERANT_SUPERVISOR

from activeseat import io, rig

ROOT = Path(__file__).resolve().parents[2]
CONTROLLER = ROOT / "data" / "controllers" / "default.toml"


def _config(tmp_path: Path, log_dir: Path, extra: str = "") -> tuple[Path, Path]:
    sock = tmp_path / "d.sock"
    cfg = tmp_path / "sim.toml"
    cfg.write_text(
        f'backend = "sim"\ncontroller_file = "{CONTROLLER}"\n'
        "[sim]\nsine_hz = 2\nsine_amplitude_m = 0.004\n[rt]\npriority = 0\n"
        + STALL_TOLERANT_SUPERVISOR
        + f'[log]\ndir = "{log_dir}"\nflush_interval_s = 0.2\n{extra}'
        f'[control]\nsocket = "{sock}"\n'
    )
    return cfg, sock


def _wait_records(client: rig.RigClient, at_least: int, timeout_s: float = 20.0) -> dict:
    deadline = time.monotonic() + timeout_s
    while True:
        logging = client.status()["logging"]
        if logging["records"] >= at_least:
            return logging
        assert time.monotonic() < deadline, logging
        time.sleep(0.05)


@pytest.mark.parametrize("fmt", ["hdf5", "csv"])
def test_kill_9_while_logging_leaves_a_loadable_log(tmp_path, fmt):
    cfg, sock = _config(tmp_path, tmp_path)
    proc = rig.start_daemon(cfg, socket_path=sock)
    try:
        with rig.RigClient(sock) as client:
            name = "killed.h5" if fmt == "hdf5" else "killed.csv"
            path = Path(client.start_log(name)["path"])
            _wait_records(client, 1500)
            # 250 more records, at least 0.5 s of the loop (it never runs ahead of real time):
            # more than two flush intervals, also on a loaded machine, where a sleep may pass
            # while the writer does not run.
            _wait_records(client, 1750)
        proc.kill()
    finally:
        proc.stop()
    # HDF5 is written at its final name; a CSV log stays in its part file until stop_log.
    on_disk = path if fmt == "hdf5" else path.with_name(path.name + ".part")
    assert on_disk.is_file(), sorted(p.name for p in tmp_path.iterdir())
    with pytest.warns(io.IncompleteLogWarning):
        log = io.load_log(on_disk)
    meta = log.metadata
    print(f"{fmt}: {len(log.data)} rows loaded after SIGKILL, metadata records {meta['records']}")
    assert meta["complete"] is False
    assert meta["records"] >= 1000  # flushed at least every 0.2 s while > 1500 rows came in
    assert len(log.data) == meta["records"]
    # The rows are the loop's cycles in order, none missing in between.
    cycles = log.data["cycle"].to_numpy()
    assert (cycles[1:] - cycles[:-1] == 1).all()


def test_a_planted_final_csv_name_gets_a_new_unique_name(tmp_path):
    cfg, sock = _config(tmp_path, tmp_path)
    with rig.start_daemon(cfg, socket_path=sock) as proc, rig.RigClient(sock) as client:
        path = Path(client.start_log("run.csv")["path"])
        assert path == tmp_path / "run.csv"
        _wait_records(client, 200)
        path.write_text("planted\n")  # someone creates the final name meanwhile
        stopped = client.stop_log()
        client.shutdown()
        assert proc.stop(timeout_s=30) == 0
    assert path.read_text() == "planted\n"  # never replaced
    final = Path(stopped["path"])
    assert final.parent == tmp_path and final.name == "run-1.csv", stopped
    assert not (tmp_path / "run.csv.part").exists()
    log = io.load_log(final)
    assert log.metadata["complete"] is True
    assert len(log.data) == stopped["records"] == log.metadata["records"]


def _mount_tmpfs(where: Path, size: str) -> str | None:
    """Mounts a tmpfs at `where`; None on success, else why not."""
    if os.geteuid() != 0:
        return "not root: cannot mount a tmpfs"
    where.mkdir()
    r = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={size}", f"as-{uuid.uuid4().hex[:8]}", str(where)],
        capture_output=True,
        text=True,
        check=False,
    )
    return None if r.returncode == 0 else f"mount -t tmpfs failed: {r.stderr.strip()}"


@pytest.mark.parametrize("fmt", ["hdf5", "csv"])
def test_a_full_disk_keeps_the_log_loadable_up_to_the_last_flush(tmp_path, fmt):
    logs = tmp_path / "full"
    why = _mount_tmpfs(logs, "2m")
    if why:
        pytest.skip(why)
    try:
        cfg, sock = _config(tmp_path, logs, "reserve_bytes = 65536\n")
        with rig.start_daemon(cfg, socket_path=sock) as proc, rig.RigClient(sock) as client:
            name = "full.h5" if fmt == "hdf5" else "full.csv"
            client.start_log(name)
            deadline = time.monotonic() + 120
            while client.status()["logging"]["ok"]:
                assert time.monotonic() < deadline, "the 2 MiB tmpfs did not fill up"
                time.sleep(0.1)
            failed = client.status()["logging"]
            with pytest.raises(rig.RigError) as err:
                client.stop_log()
            assert err.value.code == "io_error"
            client.shutdown()
            assert proc.stop(timeout_s=30) == 4  # the exit status of a failed log
        print(f"{fmt}: full disk: {failed['error']}")
        assert "disk space" in failed["error"] or "No space" in failed["error"], failed
        files = [p for p in logs.iterdir() if not p.name.endswith(".reserve")]
        assert len(files) == 1, files
        with pytest.warns(io.IncompleteLogWarning):
            log = io.load_log(files[0])
        meta = log.metadata
        print(f"{fmt}: {len(log.data)} rows loadable of {meta['records']} in the metadata")
        assert meta["complete"] is False and meta["write_error"]
        assert meta["records"] > 1000  # a 2 MiB disk holds some seconds of the 1 kHz loop
        assert len(log.data) == meta["records"]
        assert not list(logs.glob("*.reserve"))  # the reserve is released
    finally:
        subprocess.run(["umount", "-l", str(logs)], check=False)
