"""Socket squatting (issue 18, item 10): a local user who listens on the daemon's socket path
first must not receive the operator's commands. RigClient checks the server's SO_PEERCRED uid
right after connecting (default: root or the current user) and refuses any other server before
it sends a byte; the CLI does the same (`--expected-uid` names other uids).

The squatter is a Python socket server running as uid 65534 ('nobody'): it binds the socket as
root in the test's folder, then drops to that uid with os.setuid before listen() (the kernel
records the listener's credentials at listen), and answers every request line with a forged
{"ok": true}. That needs root; as another user those tests are skipped with the reason. The
checks against the real daemon (its uid and pid seen by the client) run as any user.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from rig_test_config import STALL_TOLERANT_SUPERVISOR

from activeseat import rig
from activeseat.cli import main

ROOT = Path(__file__).resolve().parents[2]
CONTROLLER = ROOT / "data" / "controllers" / "default.toml"
SQUATTER_UID = 65534  # 'nobody'

needs_root = pytest.mark.skipif(
    os.geteuid() != 0,
    reason="the squatter must run as another uid (os.setuid), which needs root; "
    f"this test runs as uid {os.geteuid()}",
)

# The squatter: bind as root, drop to the other uid, listen, answer every line with a forged ok,
# and print how many bytes each connection sent before it closed.
SQUATTER = r"""
import json, os, socket, sys
path, uid = sys.argv[1], int(sys.argv[2])
srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
srv.bind(path)
os.setgroups([])
os.setgid(uid)
os.setuid(uid)
srv.listen(4)
print(f"ready uid {os.getuid()} pid {os.getpid()}", flush=True)
while True:
    conn, _ = srv.accept()
    received = 0
    buf = b""
    with conn:
        while True:
            chunk = conn.recv(4096)
            if not chunk:
                break
            received += len(chunk)
            buf += chunk
            while b"\n" in buf:
                line, buf = buf.split(b"\n", 1)
                rid = json.loads(line).get("id") if line.strip().startswith(b"{") else None
                forged = {"id": rid, "ok": True, "result": {"state": "idle", "forged": True}}
                conn.sendall(json.dumps(forged).encode() + b"\n")
    print(f"received {received}", flush=True)
"""


@pytest.fixture
def squatter(tmp_path):
    """(socket path, pid, process) of a squatter running as SQUATTER_UID."""
    assert os.getuid() != SQUATTER_UID
    path = tmp_path / "activeseatd.sock"
    proc = subprocess.Popen(
        [sys.executable, "-c", SQUATTER, str(path), str(SQUATTER_UID)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    line = proc.stdout.readline()
    if not line.startswith("ready"):
        proc.kill()
        raise RuntimeError(f"the squatter did not start: {line!r} {proc.stderr.read()}")
    assert line.split()[2] == str(SQUATTER_UID), line
    try:
        yield path, proc.pid, proc
    finally:
        proc.kill()
        proc.wait(10)
        proc.stdout.close()
        proc.stderr.close()


def _bytes_received(proc) -> int:
    """What the squatter got on the connection that just closed."""
    line = proc.stdout.readline()
    assert line.startswith("received"), line
    return int(line.split()[1])


@needs_root
def test_rig_client_refuses_a_server_of_another_uid_before_sending(squatter):
    path, pid, proc = squatter
    with pytest.raises(rig.RigPeerError) as info:
        rig.RigClient(path)
    err = info.value
    msg = str(err)
    assert str(path) in msg
    assert f"uid is {SQUATTER_UID}" in msg and f"pid {pid}" in msg, msg
    assert (err.uid, err.pid) == (SQUATTER_UID, pid)
    assert err.expected_uids == {0, os.getuid()}
    assert isinstance(err, PermissionError)
    assert _bytes_received(proc) == 0  # not one request reached it
    # Naming other uids does not help either.
    with pytest.raises(rig.RigPeerError, match=f"uid is {SQUATTER_UID}"):
        rig.RigClient(path, expected_uids=[0, 1000])
    assert _bytes_received(proc) == 0


@needs_root
def test_the_check_is_what_refuses_it(squatter):
    # The same server is accepted when its uid is the expected one, and its forged reply is then
    # believed: without the uid check, the operator's client would have taken it.
    path, pid, proc = squatter
    with rig.RigClient(path, expected_uid=SQUATTER_UID) as c:
        assert (c.server_uid, c.server_pid) == (SQUATTER_UID, pid)
        assert c.status() == {"state": "idle", "forged": True}
    assert _bytes_received(proc) > 0


@needs_root
def test_cli_refuses_the_squatter_and_exits_1(squatter, capsys):
    path, pid, proc = squatter
    assert main(["rig", "--socket", str(path), "arm"]) == 1
    err = capsys.readouterr().err
    assert str(path) in err and f"uid is {SQUATTER_UID}" in err and f"pid {pid}" in err, err
    assert _bytes_received(proc) == 0
    assert main(["rig", "--socket", str(path), "--expected-uid", str(SQUATTER_UID), "status"]) == 0
    assert json.loads(capsys.readouterr().out) == {"state": "idle", "forged": True}
    assert _bytes_received(proc) > 0


@needs_root
def test_start_daemon_does_not_take_a_squatted_socket(squatter, tmp_path):
    # The daemon refuses a socket someone listens on (exit 1); start_daemon reports it and never
    # talks to the squatter as if it were the daemon.
    path, _, proc = squatter
    cfg = tmp_path / "sim.toml"
    cfg.write_text(
        f'backend = "sim"\ncontroller_file = "{CONTROLLER}"\n[rt]\npriority = 0\n'
        + STALL_TOLERANT_SUPERVISOR
        + f'[log]\ndir = "{tmp_path}"\n[control]\nsocket = "{path}"\n'
    )
    with pytest.raises((RuntimeError, rig.RigPeerError), match="another daemon|uid is 65534"):
        rig.start_daemon(cfg, socket_path=path)


def test_the_real_daemon_passes_the_check_and_a_wrong_expected_uid_is_refused(tmp_path):
    sock = tmp_path / "d.sock"
    cfg = tmp_path / "sim.toml"
    cfg.write_text(
        f'backend = "sim"\ncontroller_file = "{CONTROLLER}"\n[rt]\npriority = 0\n'
        + STALL_TOLERANT_SUPERVISOR
        + f'[log]\ndir = "{tmp_path}"\n[control]\nsocket = "{sock}"\n'
    )
    with rig.start_daemon(cfg, socket_path=sock) as daemon:
        with rig.RigClient(sock) as c:  # default: root or the current user
            assert (c.server_uid, c.server_pid) == (os.getuid(), daemon.pid)
            assert c.status()["pid"] == daemon.pid
        with rig.RigClient(sock, expected_uid=os.getuid()) as c:
            assert c.status()["state"] == "idle"
        other = 4242 if os.getuid() != 4242 else 4243
        with pytest.raises(rig.RigPeerError) as info:
            rig.RigClient(sock, expected_uids=[other])
        assert (info.value.uid, info.value.pid) == (os.getuid(), daemon.pid)
        assert str(sock) in str(info.value)
        # The daemon still serves the operator.
        with rig.RigClient(sock) as c:
            assert c.status()["state"] == "idle"


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"expected_uid": -1}, ValueError, "expected_uid = -1"),
        ({"expected_uid": "root"}, ValueError, "expected_uid = 'root'"),
        ({"expected_uid": True}, ValueError, "expected_uid = True"),
        ({"expected_uids": [0, 2**40]}, ValueError, "expected_uids = 1099511627776"),
        ({"expected_uids": []}, ValueError, r"expected_uids = \[\]"),
        ({"expected_uids": 0}, TypeError, "expected_uids = 0"),
        ({"expected_uids": "0"}, TypeError, "expected_uids = '0'"),
    ],
)
def test_bad_expected_uids_name_the_argument(tmp_path, kwargs, exc, match):
    with pytest.raises(exc, match=match):
        rig.RigClient(tmp_path / "x.sock", **kwargs)


def test_a_socket_in_a_world_writable_folder_gets_a_warning(tmp_path):
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(0o1777)  # like /tmp
    sock = shared / "d.sock"
    cfg = tmp_path / "sim.toml"
    cfg.write_text(
        f'backend = "sim"\ncontroller_file = "{CONTROLLER}"\n[rt]\npriority = 0\n'
        + STALL_TOLERANT_SUPERVISOR
        + f'[log]\ndir = "{tmp_path}"\n[control]\nsocket = "{sock}"\n'
    )
    with rig.start_daemon(cfg, socket_path=sock) as daemon:
        line = daemon.wait_for_event("writable by every user")
    assert "warning" in line and str(sock) in line, line


def test_a_missing_socket_folder_is_created_0750(tmp_path):
    sock = tmp_path / "run" / "d.sock"
    cfg = tmp_path / "sim.toml"
    cfg.write_text(
        f'backend = "sim"\ncontroller_file = "{CONTROLLER}"\n[rt]\npriority = 0\n'
        + STALL_TOLERANT_SUPERVISOR
        + f'[log]\ndir = "{tmp_path}"\n[control]\nsocket = "{sock}"\n'
    )
    with rig.start_daemon(cfg, socket_path=sock) as daemon:
        assert (sock.parent.stat().st_mode & 0o7777) == 0o750
        assert not any("writable by every user" in e for e in daemon.events)
