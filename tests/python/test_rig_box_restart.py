"""A restarted I/O box (issue 18, item 11): activeseat-virtual-rig is stopped and started again on
the same port while activeseatd (udp backend) runs. The new rig is a new session (its sequence
numbers start at 0 again): the daemon faults with its own bit (`link`) instead of dropping every
frame as late, resynchronises to the new session, and the operator's reset clears the fault so
the seat can be armed again. The udp counters (bad_frames, late, superseded, seq_jumps,
foreign_session, resyncs) are in `stats`, `status` and the log's events. Nothing is timed: the
deadlines only stop a hung test.
"""

from __future__ import annotations

import re
import time
from pathlib import Path

from rig_test_config import STALL_TOLERANT_SUPERVISOR

from activeseat import io, rig

ROOT = Path(__file__).resolve().parents[2]
CONTROLLER = ROOT / "data" / "controllers" / "default.toml"
COUNTERS = ("bad_frames", "late", "superseded", "seq_jumps", "foreign_session", "resyncs")


def _session(proc: rig.RigProcess) -> int:
    line = next(e for e in proc.events if "listening on" in e)
    return int(re.search(r"session (\d+)\)", line).group(1))


def _poll(client: rig.RigClient, what, timeout_s: float = 30.0) -> dict:
    deadline = time.monotonic() + timeout_s  # only stops a hung test
    while True:
        st = client.status()
        if what(st):
            return st
        assert time.monotonic() < deadline, st
        time.sleep(0.02)


def test_a_restarted_box_faults_with_link_and_the_reset_resynchronises(tmp_path):
    box, port = rig.start_virtual_rig("--watchdog-frames", "100000")
    sock = tmp_path / "d.sock"
    cfg = tmp_path / "udp.toml"
    cfg.write_text(
        f'backend = "udp"\ncontroller_file = "{CONTROLLER}"\n[udp]\nbox_port = {port}\n'
        "[rt]\npriority = 0\n"
        + STALL_TOLERANT_SUPERVISOR
        # a loaded machine may miss box-clocked samples: that budget is not the subject here
        + "max_missed_samples = 1000000\n"
        + f'[log]\ndir = "{tmp_path}"\n[control]\nsocket = "{sock}"\n'
    )
    try:
        with rig.start_daemon(cfg, socket_path=sock) as daemon, rig.RigClient(sock) as c:
            first = _session(box)
            st = _poll(c, lambda s: s["udp"]["delivered"] > 50)
            assert st["udp"]["session"] == first
            assert st["state"] == "idle" and st["faults"] == [], st
            c.start_log("restart.h5")
            box.stop()
            box, _ = rig.start_virtual_rig("--port", str(port), "--watchdog-frames", "100000")
            second = _session(box)
            assert second != first
            st = _poll(c, lambda s: s["udp"]["session"] == second and s["udp"]["resyncs"] >= 1)
            st = _poll(c, lambda s: "link" in s["faults"])
            assert st["state"] == "fault"
            # The new session's samples are delivered, none dropped as late (the old code dropped
            # every frame until the new numbers passed the old ones).
            before = st["udp"]["delivered"]
            st = _poll(c, lambda s: s["udp"]["delivered"] > before + 50)
            assert st["udp"]["late"] == 0, st["udp"]
            assert st["udp"]["foreign_session"] >= 1
            # The operator's reset clears the link fault (retried while the cycle that takes it
            # has no new sample on a loaded machine).
            deadline = time.monotonic() + 30.0
            while True:
                try:
                    assert c.reset()["state"] == "idle"
                    break
                except rig.RigError as e:
                    assert e.code == "rejected", e
                    assert time.monotonic() < deadline, e
                    time.sleep(0.05)
            assert c.status()["faults"] == []
            c.arm()
            assert c.wait_for("running", timeout_s=30.0)["faults"] == []
            c.disarm()
            c.wait_for("idle", timeout_s=30.0)
            stats = c.stats()
            for key in COUNTERS:
                assert isinstance(stats["udp"][key], int), (key, stats["udp"])
                assert isinstance(c.status()["udp"][key], int)
            daemon.wait_for_event("udp link:")
            log = c.stop_log()
            assert daemon.stop(timeout_s=30) == 0
        assert any("udp link counters: " in e and "bad_frames" in e for e in daemon.events)
        _, meta = io.load_log(log["path"])
        events = meta["events"]
        assert any("udp link:" in e and "resynchronisations" in e for e in events), events
        assert any("udp link counters:" in e and "superseded" in e for e in events), events
    finally:
        box.stop()
