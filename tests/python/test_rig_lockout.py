"""No client can stop the operator from disarming (issue 18, items 4-5): idle connections that
fill every slot (slowloris), a burst of requests in one write, and a queue of slow commands. The
daemon is a real process (sim backend); the operator's `disarm` latency is printed and only a
generous bound (1 s) is asserted, so a loaded machine does not fail the tests."""

from __future__ import annotations

import json
import socket
import threading
import time
from pathlib import Path

from rig_test_config import STALL_TOLERANT_SUPERVISOR

from activeseat import rig

ROOT = Path(__file__).resolve().parents[2]
CONTROLLER = ROOT / "data" / "controllers" / "default.toml"
SLOTS = 16 + 4  # kMaxControlClients + kReservedControlClients


def _daemon(tmp_path: Path, extra: str = "") -> tuple[rig.RigProcess, Path]:
    sock = tmp_path / "d.sock"
    cfg = tmp_path / "sim.toml"
    cfg.write_text(
        f'backend = "sim"\ncontroller_file = "{CONTROLLER}"\n'
        "[sim]\nsine_amplitude_m = 0.0\n[rt]\npriority = 0\n"
        + STALL_TOLERANT_SUPERVISOR
        + f'[log]\ndir = "{tmp_path}"\n[control]\nsocket = "{sock}"\n{extra}'
    )
    return rig.start_daemon(cfg, socket_path=sock), sock


def _connect(sock: Path) -> socket.socket:
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.settimeout(10.0)
    try:
        rig._connect_unix(s, sock, 10.0)  # retried while the listen queue is full (loaded CI)
    except OSError:
        s.close()
        raise
    return s


def _disarm_latency(sock: Path) -> float:
    """A fresh connection sends `disarm`; the seconds until its reply, which must be ok."""
    t0 = time.monotonic()
    with rig.RigClient(sock, timeout_s=10.0) as c:
        reply = c.disarm()
    dt = time.monotonic() - t0
    assert reply["state"] in ("disarming", "idle"), reply
    return dt


def _arm(sock: Path) -> None:
    with rig.RigClient(sock) as c:
        c.arm()
        c.wait_for("running", timeout_s=10.0)


def test_idle_connections_in_every_slot_do_not_lock_out_disarm(tmp_path):
    proc, sock = _daemon(tmp_path)
    idle: list[socket.socket] = []
    try:
        _arm(sock)
        for _ in range(SLOTS):  # the regular and the reserved slots, all held idle
            idle.append(_connect(sock))
        time.sleep(0.3)
        dt = _disarm_latency(sock)
        print(f"disarm with {SLOTS} idle connections holding every slot: {dt * 1e3:.1f} ms")
        assert dt <= 1.0
        # One of the idle ones made room: it got a "rejected" line and was closed.
        evicted = 0
        for s in idle:
            s.settimeout(0.0)
            try:
                data = s.recv(4096)
            except BlockingIOError:
                continue
            if data:
                assert json.loads(data.splitlines()[0])["error"]["code"] == "rejected"
                evicted += 1
        assert evicted >= 1
    finally:
        for s in idle:
            s.close()
        proc.stop()


def test_idle_connections_are_closed_after_the_idle_timeout(tmp_path):
    proc, sock = _daemon(tmp_path, "idle_timeout_s = 0.5\n")
    try:
        with _connect(sock) as s:
            t0 = time.monotonic()
            data = s.recv(4096)  # blocks until the daemon closes the connection
            dt = time.monotonic() - t0
            rest = s.recv(4096)
        reply = json.loads(data.splitlines()[0])
        print(f"idle connection closed after {dt:.2f} s: {reply['error']['message']}")
        assert reply["error"]["code"] == "rejected" and "idle" in reply["error"]["message"]
        assert 0.3 <= dt <= 5.0 and rest == b""
    finally:
        proc.stop()


def test_a_burst_of_requests_does_not_delay_another_clients_disarm(tmp_path):
    proc, sock = _daemon(tmp_path)
    try:
        _arm(sock)
        flood = _connect(sock)
        # 15,000 requests (about 256 KiB) in one write; the flooder never reads its replies.
        line = b'{"cmd":"load_controller","path":"' + str(CONTROLLER).encode() + b'"}\n'
        burst = line * (256 * 1024 // len(line) + 1)
        sender = threading.Thread(target=lambda: _send_quietly(flood, burst), daemon=True)
        sender.start()
        status_burst = _connect(sock)
        _send_quietly(status_burst, b'{"cmd":"status"}\n' * 15000)
        time.sleep(0.5)
        dt = _disarm_latency(sock)
        print(f"disarm during a 256 KiB burst of load_controller + 15000 status: {dt * 1e3:.1f} ms")
        assert dt <= 1.0
        with rig.RigClient(sock, timeout_s=10.0) as c:
            t0 = time.monotonic()
            c.status()
            print(f"status of a third client meanwhile: {(time.monotonic() - t0) * 1e3:.1f} ms")
            assert time.monotonic() - t0 <= 1.0
        flood.close()
        status_burst.close()
        with rig.RigClient(sock) as c:
            c.shutdown()
        assert proc.stop(timeout_s=30) == 0
    finally:
        proc.stop()


def _send_quietly(s: socket.socket, data: bytes) -> None:
    try:
        s.settimeout(5.0)
        s.sendall(data)
    except OSError:
        pass  # the daemon stops reading from a client beyond its queue limit
