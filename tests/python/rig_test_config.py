"""Configuration shared by the tests that run activeseatd as a real process (test_rig_*.py).

Those daemons run their RT loop on CLOCK_MONOTONIC without SCHED_FIFO (`priority = 0`), on a test
machine that may be loaded. The default overrun budget (2 consecutive overruns, or 10 missed
cycles per 500) latches kFaultOverrun after a scheduling stall of about 22 ms, in any state, and
a latched fault refuses arm and load_controller: a test about something else would fail. The
budgets below are far above any stall; the budgets themselves are tested deterministically
(tests/cpp/test_device_supervisor.cpp; test_device_rt_loop.cpp on the FakeClock).
"""

from __future__ import annotations

import json
import socket
import time
from pathlib import Path

# A [supervisor] table for a daemon config (TOML).
STALL_TOLERANT_SUPERVISOR = (
    "[supervisor]\nmax_consecutive_overruns = 1000000\nmax_overruns_per_window = 1000000\n"
)

# The udp lock-step runs (virtual rig with `--clock host`): the daemon waits this long for the
# rig's answer to each command (a late answer would otherwise be a missed sample and a gap), and
# the rig's watchdog, which counts the periods without a command, bites after 20 s.
LOCK_STEP_READ_TIMEOUT_S = 10.0
LOCK_STEP_WATCHDOG_FRAMES = 10000


def call_when_up(sock_path: Path, request: dict, timeout_s: float = 20.0) -> dict:
    """One JSON request to the daemon's control socket, sent once the socket accepts
    connections (a daemon just started may not have created it yet); the reply as a dict.
    FileNotFoundError or ConnectionRefusedError after ``timeout_s`` (only stops a hung test)."""
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
                s.settimeout(timeout_s)
                s.connect(str(sock_path))
                s.sendall((json.dumps(request) + "\n").encode())
                buf = b""
                while not buf.endswith(b"\n"):
                    chunk = s.recv(65536)
                    if not chunk:
                        break
                    buf += chunk
                return json.loads(buf)
        except (FileNotFoundError, ConnectionRefusedError):
            if time.monotonic() > deadline:
                raise
            time.sleep(0.01)
