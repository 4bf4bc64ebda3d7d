"""Talking to the rig daemon: :class:`RigClient` for the control socket of ``activeseatd``, and
:class:`RigProcess` to start the daemon or the virtual rig (``activeseat-virtual-rig``) as real
processes, for notebooks, tests and demos.

The control socket speaks JSON lines (docs/rig.md, "Control socket"): one request object per line,
``{"id": n, "cmd": "status", ...}``, and exactly one reply per request,
``{"id": n, "ok": true, "result": {...}}`` or
``{"id": n, "ok": false, "error": {"code", "message"}}``.
:meth:`RigClient.request` returns ``result`` or raises :class:`RigError` (a ``RuntimeError``);
errors caused by the request itself (codes ``bad_request``, ``unknown_command``,
``invalid_argument``) raise :class:`RigRequestError`, which is also a ``ValueError``.

Example::

    from activeseat import rig

    with rig.RigClient("/run/activeseat/activeseatd.sock") as client:
        print(client.status()["state"])
        client.arm()
        client.start_log("sweep.h5")
        client.start_excitation("stepped_sine:0.5:10:1.0")
"""

from __future__ import annotations

import errno
import itertools
import json
import os
import shutil
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

#: The daemon's default control socket (``[control] socket``; its directory is created 0750).
DEFAULT_SOCKET = "/run/activeseat/activeseatd.sock"

#: The daemon's states (``status()["state"]``).
STATES = ("idle", "armed", "running", "disarming", "fault")

#: Error codes of requests that were wrong in themselves (raised as RigRequestError).
REQUEST_ERRORS = ("bad_request", "unknown_command", "invalid_argument")


class RigError(RuntimeError):
    """The daemon answered a request with an error. ``code`` is the error code of the protocol
    (``rejected``, ``unauthorized``, ``io_error`` — the log could not be written —, ``internal``,
    …), ``message`` the daemon's text and ``reply`` the whole reply object."""

    def __init__(self, cmd: str, code: str, message: str, reply: dict | None = None):
        super().__init__(f"{cmd}: {code}: {message}")
        self.cmd = cmd
        self.code = code
        self.message = message
        self.reply = reply or {}


class RigRequestError(RigError, ValueError):
    """The request itself was invalid (``bad_request``, ``unknown_command``,
    ``invalid_argument``): the message names the offending field and value."""


class RigPeerError(PermissionError):
    """The process listening on the control socket runs as a uid the client does not expect
    (socket squatting: another local user created the socket first). Raised by
    :class:`RigClient` right after connecting, before any request is sent. ``socket_path``,
    ``uid``, ``pid`` and ``expected_uids`` say who was found where."""

    def __init__(self, socket_path, uid: int, pid: int, expected_uids: frozenset[int]):
        want = ", ".join(str(u) for u in sorted(expected_uids))
        super().__init__(
            f"socket_path = '{socket_path}': the server is not the rig daemon's user: its peer "
            f"uid is {uid} (pid {pid}), expected uid {want}; another user may have created this "
            f"socket first. Nothing was sent. If the daemon runs as uid {uid}, pass "
            f"expected_uid={uid} (CLI: --expected-uid {uid})"
        )
        self.socket_path = socket_path
        self.uid = uid
        self.pid = pid
        self.expected_uids = expected_uids


def _check_uid(name: str, u) -> int:
    if isinstance(u, bool) or not isinstance(u, int) or not (0 <= u <= 0x7FFFFFFF):
        raise ValueError(f"{name} = {u!r} (must be a uid, an integer in [0, 2^31))")
    return u


def _expected_uids(expected_uid, expected_uids) -> frozenset[int]:
    """The uids RigClient accepts as the server's: ``expected_uid`` and/or ``expected_uids``, or
    by default root and the current user."""
    if expected_uid is None and expected_uids is None:
        return frozenset({0, os.getuid()})
    uids = set()
    if expected_uid is not None:
        uids.add(_check_uid("expected_uid", expected_uid))
    if expected_uids is not None:
        if isinstance(expected_uids, (str, bytes)) or not hasattr(expected_uids, "__iter__"):
            raise TypeError(f"expected_uids = {expected_uids!r} (must be a collection of uids)")
        uids.update(_check_uid("expected_uids", u) for u in expected_uids)
        if expected_uid is None and not uids:
            raise ValueError("expected_uids = [] (must name at least one uid)")
    return frozenset(uids)


def peer_credentials(sock: socket.socket) -> tuple[int, int, int]:
    """``(pid, uid, gid)`` of the process at the other end of the connected AF_UNIX socket
    ``sock`` (SO_PEERCRED: the server's credentials when it called ``listen``)."""
    raw = sock.getsockopt(socket.SOL_SOCKET, socket.SO_PEERCRED, struct.calcsize("3i"))
    pid, uid, gid = struct.unpack("3i", raw)
    return pid, uid, gid


def _connect_unix(sock: socket.socket, path, timeout_s: float) -> None:
    """``sock.connect(path)``, retried while the daemon's listen queue is full: a Unix socket
    with a timeout fails at once with EAGAIN then instead of waiting (Linux), so the attempt is
    repeated every 10 ms until ``timeout_s`` has passed (the last error is raised)."""
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            sock.connect(str(path))
            return
        except BlockingIOError:
            if time.monotonic() >= deadline:
                raise
            time.sleep(0.01)


class RigClient:
    """A client of the daemon's control socket (a Unix domain socket speaking JSON lines).

    ``socket_path`` is the daemon's ``[control] socket`` (default :data:`DEFAULT_SOCKET`).
    ``timeout_s`` bounds the wait for each reply; a daemon that does not answer in time raises
    ``TimeoutError``, one that is gone raises ``ConnectionError``. The client is not
    thread-safe; use one per thread.

    Right after connecting, the client checks who listens: the server's SO_PEERCRED uid must be
    ``expected_uid`` or one of ``expected_uids`` (default: root or the current user, the usual
    set-ups of the daemon); otherwise it closes the connection without sending anything and
    raises :class:`RigPeerError` naming the socket and the server's uid and pid. That stops a
    local user who created the socket first (socket squatting) from receiving the operator's
    commands and answering them with a forged ``{"ok": true}``.
    """

    def __init__(
        self,
        socket_path: str | os.PathLike = DEFAULT_SOCKET,
        timeout_s: float = 5.0,
        *,
        expected_uid: int | None = None,
        expected_uids: Sequence[int] | None = None,
    ):
        self.socket_path = Path(socket_path)
        if not (timeout_s > 0):
            raise ValueError(f"timeout_s = {timeout_s!r} (must be > 0)")
        self.expected_uids = _expected_uids(expected_uid, expected_uids)
        self.timeout_s = float(timeout_s)
        self._ids = itertools.count(1)
        self._buf = b""
        self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self._sock.settimeout(self.timeout_s)
        try:
            _connect_unix(self._sock, self.socket_path, self.timeout_s)
        except (FileNotFoundError, ConnectionRefusedError) as e:
            self._sock.close()
            raise ConnectionError(
                f"socket_path = '{self.socket_path}': no daemon listens there ({e.strerror})"
            ) from None
        except (BlockingIOError, TimeoutError):
            self._sock.close()
            raise TimeoutError(
                f"socket_path = '{self.socket_path}': the daemon did not accept the connection "
                f"within timeout_s = {self.timeout_s:g} s (its listen queue stayed full)"
            ) from None
        try:
            pid, uid, _ = peer_credentials(self._sock)
        except OSError as e:
            self._sock.close()
            raise ConnectionError(
                f"socket_path = '{self.socket_path}': cannot read the server's credentials "
                f"(SO_PEERCRED: {e.strerror})"
            ) from None
        if uid not in self.expected_uids:
            self._sock.close()
            raise RigPeerError(self.socket_path, uid, pid, self.expected_uids)
        #: The server's pid and uid (SO_PEERCRED).
        self.server_pid = pid
        self.server_uid = uid

    # -- plumbing -------------------------------------------------------------------------------

    def close(self) -> None:
        """Closes the connection (the daemon keeps running)."""
        self._sock.close()

    def __enter__(self) -> RigClient:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _readline(self) -> bytes:
        while b"\n" not in self._buf:
            try:
                chunk = self._sock.recv(65536)
            except TimeoutError:
                raise TimeoutError(
                    f"{self.socket_path}: no reply within {self.timeout_s} s"
                ) from None
            if not chunk:
                raise ConnectionError(f"{self.socket_path}: the daemon closed the connection")
            self._buf += chunk
        line, self._buf = self._buf.split(b"\n", 1)
        return line

    def send_raw(self, line: bytes) -> dict:
        """Sends one raw line (``\\n`` appended if missing) and returns the parsed reply object,
        whatever it says (for protocol tests and debugging)."""
        if not line.endswith(b"\n"):
            line += b"\n"
        try:
            self._sock.sendall(line)
        except (BrokenPipeError, ConnectionResetError) as e:
            raise ConnectionError(f"{self.socket_path}: {e}") from None
        return self._read_reply()

    def _read_reply(self) -> dict:
        raw = self._readline()
        try:
            reply = json.loads(raw)
        except json.JSONDecodeError as e:
            raise RigError("?", "internal", f"the daemon sent a line that is not JSON: {e}") from e
        if not isinstance(reply, dict):
            raise RigError("?", "internal", f"the daemon sent {raw!r}, not an object")
        return reply

    def request(self, cmd: str, **args: Any) -> dict:
        """Sends ``{"id", "cmd", **args}`` and returns the reply's ``result``; raises
        :class:`RigRequestError` / :class:`RigError` for an error reply."""
        if not isinstance(cmd, str) or not cmd:
            raise ValueError(f"cmd = {cmd!r} (must be a non-empty string)")
        rid = next(self._ids)
        payload = {"id": rid, "cmd": cmd}
        for key, value in args.items():
            if value is not None:
                payload[key] = value
        reply = self.send_raw(json.dumps(payload).encode())
        # A reply to an earlier request that timed out arrives late, before this one: drop it.
        while isinstance(reply.get("id"), int) and 0 < reply["id"] < rid:
            reply = self._read_reply()
        if reply.get("id") != rid:
            raise RigError(cmd, "internal", f"reply id {reply.get('id')!r} != request id {rid}")
        if reply.get("ok") is True:
            return reply.get("result", {})
        err = reply.get("error") or {}
        code = str(err.get("code", "internal"))
        cls = RigRequestError if code in REQUEST_ERRORS else RigError
        raise cls(cmd, code, str(err.get("message", "")), reply)

    # -- commands ---------------------------------------------------------------------------------

    def status(self) -> dict:
        """State, latched faults, cycle, backend, controller, logging and excitation."""
        return self.request("status")

    def stats(self) -> dict:
        """Loop statistics: cycles, overruns, I/O errors, log overflows, latency percentiles and
        the jitter histogram."""
        return self.request("stats")

    def arm(self) -> dict:
        """Requests arm (ramped); raises RigError(code='rejected') if the supervisor refuses."""
        return self.request("arm")

    def disarm(self) -> dict:
        """Requests a ramped disarm."""
        return self.request("disarm")

    def reset(self) -> dict:
        """Clears a latched fault (the drive stays disabled until the next arm)."""
        return self.request("reset")

    def load_controller(self, path: str | os.PathLike) -> dict:
        """Loads a controller file (validated by the daemon; swapped between cycles; only while
        idle)."""
        return self.request("load_controller", path=str(Path(path).resolve()))

    def start_log(self, name: str | None = None, format: str | None = None) -> dict:
        """Starts telemetry logging (HDF5 or CSV + metadata) into the daemon's ``[log] dir``;
        returns ``{"path", "name"}``.

        ``name`` is a file *name* in that folder (no directory part; ending in ``.h5`` or
        ``.csv``, which also picks the format unless ``format`` is given); None lets the daemon
        choose a unique one. A path is refused by the daemon (RigRequestError
        ``invalid_argument``). The daemon never overwrites a file."""
        if format is not None and format not in ("hdf5", "csv"):
            raise ValueError(f"format = {format!r} (must be 'hdf5' or 'csv')")
        if name is not None and not isinstance(name, str):
            raise TypeError(f"name = {name!r} (must be a file name string)")
        return self.request("start_log", name=name, format=format)

    def stop_log(self) -> dict:
        """Stops logging; the file is complete when this returns: ``{"path", "records",
        "overflows"}``. A log whose writing failed (e.g. a full disk) raises RigError with code
        ``io_error``; ``status()["logging"]`` has ``ok``, ``error`` and ``dropped`` meanwhile."""
        return self.request("stop_log")

    def start_excitation(self, excitation: str, duration_s: float | None = None) -> dict:
        """Starts a platform excitation profile (sim backend, or the virtual rig):
        ``sine:<f_Hz>:<amp_m_per_s2>``, ``stepped_sine:<f0_Hz>:<f1_Hz>:<amp_m_per_s2>``,
        ``random:<rms_m_per_s2>``, ``EM<n>`` or ``shock:<peak_m_per_s2>``."""
        return self.request("start_excitation", excitation=excitation, duration_s=duration_s)

    def stop_excitation(self) -> dict:
        return self.request("stop_excitation")

    def shutdown(self) -> dict:
        """Asks the daemon to ramp down, write the safe output, flush the log and exit."""
        return self.request("shutdown")

    def wait_for(self, state: str | Sequence[str], timeout_s: float = 10.0) -> dict:
        """Polls ``status`` until the state is ``state`` (or one of them); returns the status.
        Raises TimeoutError naming the last state."""
        wanted = (state,) if isinstance(state, str) else tuple(state)
        for s in wanted:
            if s not in STATES:
                raise ValueError(f"state = {s!r} (one of {', '.join(STATES)})")
        deadline = time.monotonic() + timeout_s
        while True:
            st = self.status()
            if st.get("state") in wanted:
                return st
            if time.monotonic() > deadline:
                raise TimeoutError(
                    f"state is '{st.get('state')}' after {timeout_s} s (waiting for "
                    f"{' or '.join(wanted)}; faults: {st.get('faults')})"
                )
            time.sleep(0.02)


# ---- processes ----------------------------------------------------------------------------------


def rig_config_templates() -> dict[str, Path]:
    """The shipped daemon configurations, by name (``sim``: the simulated rig, no hardware;
    ``udp``: a UDP I/O box, e.g. ``activeseat-virtual-rig``). Copy one and edit it; its
    ``controller_file`` is relative to the file (the shipped ``controllers/default.toml``).

    Returns
    -------
    dict of str to pathlib.Path
        ``{"sim": .../data/rig/sim.toml, "udp": .../data/rig/udp.toml}``.
    """
    from activeseat.params import data_dir

    folder = data_dir() / "rig"
    found = {p.stem: p for p in sorted(folder.glob("*.toml"))}
    if not found:
        raise FileNotFoundError(errno.ENOENT, "no rig configuration templates", str(folder))
    return found


def find_executable(name: str) -> Path:
    """The path of a program shipped with the package (``activeseatd``,
    ``activeseat-virtual-rig``): ``$ACTIVESEAT_BIN_DIR``, then the package's ``bin`` folder
    (next to the compiled module), then ``PATH``. Raises FileNotFoundError naming where it
    looked."""
    looked = []
    env = os.environ.get("ACTIVESEAT_BIN_DIR")
    candidates = [Path(env) / name] if env else []
    from activeseat import _core

    candidates.append(Path(_core.__file__).resolve().parent / "bin" / name)
    for c in candidates:
        looked.append(str(c))
        if c.is_file() and os.access(c, os.X_OK):
            return c
    found = shutil.which(name)
    if found and Path(found).resolve() != Path(sys.argv[0]).resolve():
        return Path(found)
    looked.append("PATH")
    raise FileNotFoundError(f"{name}: not found (looked in {', '.join(looked)})")


class RigProcess:
    """A running daemon or virtual rig: a child process whose stderr lines are collected in
    ``events`` (a reader thread). Use as a context manager or call :meth:`stop`."""

    def __init__(self, argv: Sequence[str], name: str):
        self.name = name
        self.argv = [str(a) for a in argv]
        self.events: list[str] = []
        self._cond = threading.Condition()
        self._proc = subprocess.Popen(
            self.argv,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
            bufsize=1,
        )
        self._reader = threading.Thread(target=self._read_events, daemon=True)
        self._reader.start()

    def _read_events(self) -> None:
        assert self._proc.stderr is not None
        for line in self._proc.stderr:
            with self._cond:
                self.events.append(line.rstrip("\n"))
                self._cond.notify_all()
        with self._cond:
            self._cond.notify_all()

    @property
    def pid(self) -> int:
        return self._proc.pid

    @property
    def returncode(self) -> int | None:
        return self._proc.poll()

    def wait_for_event(self, text: str, timeout_s: float = 10.0) -> str:
        """Waits for a stderr line containing ``text``; returns it. Raises RuntimeError if the
        process exits first (with its last lines) and TimeoutError after ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        seen = 0
        with self._cond:
            while True:
                for line in self.events[seen:]:
                    if text in line:
                        return line
                seen = len(self.events)
                if self._proc.poll() is not None and not self._reader.is_alive():
                    tail = "\n".join(self.events[-10:])
                    raise RuntimeError(
                        f"{self.name} exited with {self._proc.returncode} before '{text}':\n{tail}"
                    )
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError(f"{self.name}: no '{text}' within {timeout_s} s")
                self._cond.wait(min(left, 0.1))

    def stop(self, timeout_s: float = 10.0) -> int:
        """SIGTERM, then waits (SIGKILL after ``timeout_s``); returns the exit code."""
        if self._proc.poll() is None:
            self._proc.send_signal(signal.SIGTERM)
            try:
                self._proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        self._reap()
        return self._proc.returncode

    def kill(self) -> None:
        """SIGKILL (no clean-up: for watchdog tests)."""
        self._proc.kill()
        self._proc.wait()
        self._reap()

    def _reap(self) -> None:  # after the exit: the last stderr lines read, the pipe closed
        self._reader.join(timeout=2.0)
        if self._proc.stderr is not None:
            self._proc.stderr.close()

    def __enter__(self) -> RigProcess:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


def start_virtual_rig(*args: str, timeout_s: float = 10.0) -> tuple[RigProcess, int]:
    """Starts ``activeseat-virtual-rig --port 0 ARGS`` on 127.0.0.1 and returns the process and
    the UDP port it listens on (see ``activeseat-virtual-rig --help`` for the options)."""
    exe = find_executable("activeseat-virtual-rig")
    proc = RigProcess([exe, "--address", "127.0.0.1", "--port", "0", *args], "virtual-rig")
    line = proc.wait_for_event("listening on", timeout_s)
    try:
        port = int(line.split("listening on", 1)[1].split()[0].rsplit(":", 1)[1])
    except (IndexError, ValueError):
        proc.stop()
        raise RuntimeError(f"virtual-rig: cannot read the port from {line!r}") from None
    return proc, port


def start_daemon(
    config: str | os.PathLike,
    *args: str,
    socket_path: str | os.PathLike,
    allow_non_rt: bool = False,
    timeout_s: float = 15.0,
) -> RigProcess:
    """Starts ``activeseatd --config CONFIG [--allow-non-rt] ARGS`` and waits until its control
    socket ``socket_path`` answers ``status``. Raises RuntimeError with the daemon's last stderr
    lines if it exits first. ``allow_non_rt`` lets the daemon drive real hardware without
    SCHED_FIFO and locked memory (not needed for the sim backend or a box on loopback)."""
    exe = find_executable("activeseatd")
    argv = [exe, "--config", str(config), *(["--allow-non-rt"] if allow_non_rt else []), *args]
    proc = RigProcess(argv, "activeseatd")
    deadline = time.monotonic() + timeout_s
    while True:
        if proc.returncode is not None:
            proc.stop()
            tail = "\n".join(proc.events[-10:])
            raise RuntimeError(f"activeseatd exited with {proc.returncode}:\n{tail}")
        try:
            with RigClient(socket_path, timeout_s=2.0) as c:
                c.status()
            return proc
        except (ConnectionError, TimeoutError, FileNotFoundError):
            pass
        except RigPeerError:  # another user's process listens there: not our daemon
            proc.stop()
            raise
        if time.monotonic() > deadline:
            proc.stop()
            raise TimeoutError(f"activeseatd: no control socket at {socket_path} in {timeout_s} s")
        time.sleep(0.05)


def _exec(name: str) -> None:  # console-script shims: run the shipped C++ program
    exe = find_executable(name)
    os.execv(exe, [str(exe), *sys.argv[1:]])


def daemon_main() -> None:
    """``activeseatd`` on PATH: runs the shipped daemon binary with the same arguments."""
    _exec("activeseatd")


def virtual_rig_main() -> None:
    """``activeseat-virtual-rig`` on PATH: runs the shipped virtual rig binary."""
    _exec("activeseat-virtual-rig")
