"""RigClient and `activeseat rig` without a daemon: argument checks and the errors a user sees when
nothing listens. (The protocol against a real daemon is in test_rig_daemon.py.)"""

from __future__ import annotations

import socket
import subprocess
import sys
import threading

import pytest

from activeseat import rig
from activeseat.cli import main


def test_missing_socket_is_a_connection_error_naming_the_path(tmp_path):
    path = tmp_path / "none.sock"
    with pytest.raises(ConnectionError, match="none.sock"):
        rig.RigClient(path)


def test_invalid_client_arguments_name_the_field(tmp_path):
    with pytest.raises(ValueError, match="timeout_s"):
        rig.RigClient(tmp_path / "x.sock", timeout_s=0)


def _one_shot_server(path, replies: list[bytes]):
    """A listener that answers each request line with the next canned reply (a stand-in for a
    misbehaving daemon: wrong id, not JSON, or silence), recording what it received."""
    srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    srv.bind(str(path))
    srv.listen(1)
    received: list[bytes] = []

    def serve():
        conn, _ = srv.accept()
        buf = b""
        with conn:
            for reply in replies:
                while b"\n" not in buf:
                    chunk = conn.recv(4096)
                    if not chunk:
                        return
                    buf += chunk
                line, buf = buf.split(b"\n", 1)
                received.append(line)
                if reply:
                    conn.sendall(reply)
            conn.recv(1)  # wait for the client to close

    t = threading.Thread(target=serve, daemon=True)
    t.start()
    return srv, t, received


@pytest.mark.parametrize(
    ("reply", "exc", "match"),
    [
        (b'{"id": 99, "ok": true, "result": {}}\n', rig.RigError, "reply id 99"),
        (b"not json\n", rig.RigError, "not JSON"),
        (b"[1, 2]\n", rig.RigError, "not an object"),
        (
            b'{"id": 1, "ok": false, "error": {"code": "invalid_argument", "message": "path"}}\n',
            ValueError,
            "invalid_argument: path",
        ),
        (
            b'{"id": 1, "ok": false, "error": {"code": "rejected", "message": "fault latched"}}\n',
            rig.RigError,
            "rejected: fault latched",
        ),
    ],
)
def test_client_reports_bad_or_error_replies(tmp_path, reply, exc, match):
    srv, t, received = _one_shot_server(tmp_path / "d.sock", [reply])
    try:
        with rig.RigClient(tmp_path / "d.sock", timeout_s=5) as c, pytest.raises(exc, match=match):
            c.status()
    finally:
        t.join(5)
        srv.close()
    # The request on the wire is one JSON object with an id and the command.
    assert received == [b'{"id": 1, "cmd": "status"}']


def test_client_times_out_on_a_silent_daemon(tmp_path):
    srv, t, _ = _one_shot_server(tmp_path / "s.sock", [b""])
    try:
        with rig.RigClient(tmp_path / "s.sock", timeout_s=0.2) as c:
            with pytest.raises(TimeoutError, match="no reply within 0.2 s"):
                c.stats()
    finally:
        t.join(5)
        srv.close()


def test_a_late_reply_after_a_timeout_is_dropped(tmp_path):
    """The daemon answered request 1 after the client gave up; request 2 must get its own reply,
    not the stale one."""
    late = b'{"id": 1, "ok": true, "result": {"state": "stale"}}\n'
    fresh = b'{"id": 2, "ok": true, "result": {"state": "idle"}}\n'
    srv, t, received = _one_shot_server(tmp_path / "l.sock", [b"", late + fresh])
    try:
        with rig.RigClient(tmp_path / "l.sock", timeout_s=0.3) as c:
            with pytest.raises(TimeoutError):
                c.status()
            assert c.status() == {"state": "idle"}
    finally:
        t.join(5)
        srv.close()
    assert received == [b'{"id": 1, "cmd": "status"}', b'{"id": 2, "cmd": "status"}']


def test_start_log_rejects_an_unknown_format_before_sending(tmp_path):
    srv, t, received = _one_shot_server(tmp_path / "f.sock", [])
    try:
        with rig.RigClient(tmp_path / "f.sock") as c, pytest.raises(ValueError, match="format"):
            c.start_log("x.h5", format="parquet")
    finally:
        t.join(5)
        srv.close()
    assert received == []


def test_cli_without_socket_is_a_usage_error(monkeypatch, capsys):
    monkeypatch.delenv("ACTIVESEAT_SOCKET", raising=False)
    assert main(["rig", "status"]) == 2
    assert "--socket" in capsys.readouterr().err


def test_cli_with_no_daemon_exits_1_naming_the_socket(tmp_path):
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "activeseat.cli",
            "rig",
            "--socket",
            str(tmp_path / "no.sock"),
            "arm",
        ],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 1
    assert "no.sock" in out.stderr


def test_shipped_programs_are_found():
    for name in ("activeseat-virtual-rig",):
        path = rig.find_executable(name)
        assert path.is_file()
        out = subprocess.run([path, "--help"], capture_output=True, text=True)
        assert out.returncode == 0 and "usage" in out.stdout
