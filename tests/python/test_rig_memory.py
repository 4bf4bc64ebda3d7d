"""Memory stays flat over many command cycles (issue 18, item 6), on the real daemon (sim backend).

Each cycle sends start_excitation ("random:0.5", whose 60 s signal of about 840 kB is generated on
the daemon's worker thread when the start is accepted), stop_excitation, a start_log that is
refused (a path, not a file name), a second start_log refused because a log is open, and a
load_controller that fails (a file that is not TOML: refused, and an event in the open log). A
started excitation fades out over 0.5 s of plant time and a new start is refused until then, so
only about two starts per second of the run are accepted and the rest are refused; every 2500
cycles the log is stopped and a new one started, and a new connection is used every 100 cycles.

10,000 measured cycles after a warm-up of 2,500 (62,500 requests) take about 10 s here, so the
full count of the issue fits the budget (measured: VmRSS 99.2 MiB after 1,000 cycles, flat at
100.5 MiB from about 7,500 cycles on, unchanged up to 40,000 cycles with 54 accepted
excitations; the first thousands of cycles grow the allocator's arenas by about 1 MiB). The
daemon's resident memory (VmRSS of /proc/<pid>/status; the daemon locks its memory, so what it
allocates is resident) is read after the warm-up and at the end; the growth must stay below
RSS_GROWTH_BOUND_KIB (4 MiB; measured 256 KiB: a leak of the signal of each accepted random
excitation would be about 0.8 MB per start, with 10-20 starts accepted here; one of 420 bytes
per cycle 4 MiB). The measured values are printed. The event log of each file is capped: after
thousands of refused load_controller commands its metadata keeps at most 256 events and counts
the rest in `events_dropped`.
Nothing is timed.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from rig_test_config import STALL_TOLERANT_SUPERVISOR

from activeseat import io, rig

ROOT = Path(__file__).resolve().parents[2]
CONTROLLER = ROOT / "data" / "controllers" / "default.toml"

WARMUP = 2_500
CYCLES = WARMUP + 10_000
LOG_EVERY = 2_500
RSS_GROWTH_BOUND_KIB = 4 * 1024
MAX_EVENTS = 256  # kMaxEvents of cpp/device/telemetry_writer.cpp


def _rss_kib(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise AssertionError(f"no VmRSS in /proc/{pid}/status")


def _refused(client: rig.RigClient, code: str, cmd: str, *args) -> None:
    with pytest.raises(rig.RigError) as info:
        getattr(client, cmd)(*args)
    assert info.value.code == code, info.value


def _wait_no_excitation(client: rig.RigClient, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s  # only stops a hung test
    while client.status()["excitation"]["active"]:
        assert time.monotonic() < deadline, "the excitation did not fade out"
        time.sleep(0.02)


def test_memory_stays_flat_over_many_start_stop_cycles(tmp_path):
    logs = tmp_path / "logs"
    logs.mkdir()
    ctrl = tmp_path / "ctrl"
    ctrl.mkdir()
    (ctrl / "bad.toml").write_text("this is [not toml\n")
    sock = tmp_path / "d.sock"
    cfg = tmp_path / "sim.toml"
    cfg.write_text(
        f'backend = "sim"\ncontroller_file = "{CONTROLLER}"\n'
        "[sim]\nsine_amplitude_m = 0.0\n[rt]\npriority = 0\n"
        + STALL_TOLERANT_SUPERVISOR
        + f'[log]\ndir = "{logs}"\nformat = "csv"\nflush_interval_s = 0.5\n'
        + f'[control]\nsocket = "{sock}"\ncontroller_dir = "{ctrl}"\n'
    )
    accepted = 0
    rss = {}
    closed = []
    with rig.start_daemon(cfg, socket_path=sock) as daemon:
        client = rig.RigClient(sock, timeout_s=30.0)
        try:
            client.start_log("run-0.csv")
            for i in range(CYCLES):
                if i == WARMUP:
                    rss["warm"] = _rss_kib(daemon.pid)
                if i % 100 == 0 and i:
                    client.close()
                    client = rig.RigClient(sock, timeout_s=30.0)
                if i % LOG_EVERY == 0 and i:
                    closed.append(client.stop_log())
                    client.start_log(f"run-{i // LOG_EVERY}.csv")
                if i % LOG_EVERY == 0:  # wait for the fade-out: this start must be accepted
                    _wait_no_excitation(client)
                    client.start_excitation("random:0.5")
                    accepted += 1
                else:
                    try:
                        client.start_excitation("random:0.5")
                        accepted += 1
                    except rig.RigError as e:
                        assert e.code == "rejected" and "is running" in e.message, e
                assert client.stop_excitation() == {}
                _refused(client, "invalid_argument", "start_log", "../escape.csv")
                _refused(client, "rejected", "start_log", "another.csv")
                _refused(client, "invalid_argument", "load_controller", ctrl / "bad.toml")
            rss["end"] = _rss_kib(daemon.pid)
            closed.append(client.stop_log())
            st = client.status()
            assert st["state"] == "idle" and st["faults"] == [], st
        finally:
            client.close()
        assert daemon.stop(timeout_s=30) == 0, "\n".join(daemon.events[-10:])
    growth = rss["end"] - rss["warm"]
    print(
        f"\n{CYCLES} cycles ({accepted} excitations accepted): VmRSS after the {WARMUP} "
        f"warm-up cycles {rss['warm']} KiB, at the end {rss['end']} KiB, growth {growth} KiB"
    )
    assert accepted >= CYCLES // LOG_EVERY  # the accepted path ran (its signals were freed again)
    assert growth < RSS_GROWTH_BOUND_KIB, (rss, accepted)

    # The event log of every file stayed capped although thousands of commands were logged.
    assert len(closed) == CYCLES // LOG_EVERY
    assert not list(logs.glob("another*")) and not (tmp_path / "escape.csv").exists()
    for c in closed:
        _, meta = io.load_log(c["path"])
        assert meta["complete"] is True
        assert len(meta["events"]) == MAX_EVENTS, len(meta["events"])
        assert meta["events_dropped"] >= LOG_EVERY - MAX_EVENTS, meta["events_dropped"]
        assert any("load_controller failed" in e for e in meta["events"])
