"""activeseatd's calibration against a UDP box whose conversions are written independently here.

The other udp tests run the daemon against activeseat-virtual-rig, which makes its ADC counts with
the library's own Calibration::ToCounts and reads the DAC with CountsToCommand: a scale error in
cpp/device/calibration.cpp would cancel between the two ends. Here the box is a few lines of
Python in this file: it speaks the frame protocol of docs/rig.md ("Frames", host-clocked: one
sample per command received), makes the ADC counts of known physical values with the documented
formulas of cpp/device/calibration.hpp inverted by hand,

    volts = value / si_per_volt + sensor_zero_V,   counts = round((volts − adc_offset_V) / LSB),

and decodes the DAC counts it receives with the documented output formula inverted,

    counts = round((polarity·u + offset_V) / LSB)  ⇒  u = (counts·LSB − offset_V) / polarity.

The daemon's log must then hold the box's physical values and, per command frame, the command the
box decoded, each within half an LSB (the rounding of one conversion). The calibration is not the
default one (offsets, an 18-bit ADC, negative polarities), so a wrong sign, offset or scale in any
field of the library's conversion fails the test: on these records a 0.2 % scale error of an input
channel and a 1 % one of the output exceed the bounds (asserted on the data). Checked by mutation:
with ToSi/ToCounts scaled by 1.001 and CommandToCounts/CountsToCommand by 1.01 in calibration.cpp
(consistent, so they cancel against the virtual rig), test_rig_daemon.py still passed and this
file failed (errors 6.9e-6 m against a 2.0e-6 m bound, 0.092 V against 1.5e-4 V).
"""

from __future__ import annotations

import math
import socket
import struct
import subprocess
import threading
import zlib
from pathlib import Path

import numpy as np
import pytest
from rig_test_config import LOCK_STEP_READ_TIMEOUT_S, STALL_TOLERANT_SUPERVISOR, call_when_up

from activeseat import io
from activeseat.rig import find_executable

ROOT = Path(__file__).resolve().parents[2]
CONTROLLER = ROOT / "data" / "controllers" / "default.toml"
CYCLES = 1000
PERIOD_S = 0.002

# docs/rig.md "Frames": little-endian header magic, version, type, seq, flags, t_ns; CRC-32 last.
MAGIC, VERSION, COMMAND, SAMPLE = 0x47525341, 1, 1, 2
HEADER = struct.Struct("<IHHIIq")
COMMAND_PAYLOAD = struct.Struct("<Ii")  # echo_sample_seq, dac_counts
SAMPLE_PAYLOAD = struct.Struct("<II4i")  # last_command_seq, status, raw[4]

# The rig calibration of this test, in the daemon's [calibration.<channel>] keys. Channel order of
# docs/rig.md: platform displacement, seat displacement, seat and driver acceleration.
CHANNELS = {
    "platform_displacement": dict(
        adc_volts_per_count=20.0 / 2**18, adc_offset_V=0.012, sensor_zero_V=2.95, si_per_volt=0.026
    ),
    "seat_displacement": dict(
        adc_volts_per_count=20.0 / 65536, adc_offset_V=-0.008, sensor_zero_V=3.05, si_per_volt=-0.05
    ),
    "seat_acceleration": dict(
        adc_volts_per_count=20.0 / 65536, adc_offset_V=0.004, sensor_zero_V=0.02, si_per_volt=9.6
    ),
    "driver_acceleration": dict(
        adc_volts_per_count=20.0 / 65536, adc_offset_V=0.0, sensor_zero_V=-0.015, si_per_volt=-10.4
    ),
}
OUTPUT = dict(dac_volts_per_count=20.0 / 65536, offset_V=0.05, polarity=-1.0)


def physical(k: int) -> list[float]:
    """The box's true values at its sample k [m, m, m/s², m/s²]: slow sines within the sensors'
    windows and the supervisor's stroke limit (|x_s − x_b| ≤ 14 mm < 30 mm)."""
    t = k * PERIOD_S
    return [
        0.006 * math.sin(2 * math.pi * 1.5 * t),
        0.008 * math.sin(2 * math.pi * 1.1 * t + 0.3),
        2.0 * math.sin(2 * math.pi * 2.3 * t + 1.0),
        1.5 * math.sin(2 * math.pi * 0.7 * t + 2.0),
    ]


def adc_counts(value: float, c: dict) -> int:
    volts = value / c["si_per_volt"] + c["sensor_zero_V"]
    return round((volts - c["adc_offset_V"]) / c["adc_volts_per_count"])


def dac_to_volts(counts: int) -> float:
    o = OUTPUT
    return (counts * o["dac_volts_per_count"] - o["offset_V"]) / o["polarity"]


def crc_ok(frame: bytes) -> bool:
    return zlib.crc32(frame[:-4]) == struct.unpack_from("<I", frame, len(frame) - 4)[0]


class Box:
    """Host-clocked box: answers every valid command frame with the next sample frame."""

    def __init__(self):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.2)
        self.port = self.sock.getsockname()[1]
        self.sent: dict[int, list[float]] = {}  # sample seq -> physical values
        self.commands: dict[int, tuple[int, int]] = {}  # echo_sample_seq -> (dac_counts, flags)
        self.bad = 0
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self.run, daemon=True)

    def run(self):
        seq, last_cmd = 0, 0
        chans = list(CHANNELS.values())
        while not self.stop.is_set():
            try:
                frame, addr = self.sock.recvfrom(2048)
            except TimeoutError:
                continue
            if len(frame) != HEADER.size + COMMAND_PAYLOAD.size + 4 or not crc_ok(frame):
                self.bad += 1
                continue
            magic, version, kind, cmd_seq, flags, _ = HEADER.unpack_from(frame)
            if (magic, version, kind) != (MAGIC, VERSION, COMMAND):
                self.bad += 1
                continue
            echo, dac = COMMAND_PAYLOAD.unpack_from(frame, HEADER.size)
            self.commands[echo] = (dac, flags)
            last_cmd = cmd_seq
            seq += 1
            values = physical(seq)
            self.sent[seq] = values
            raw = [adc_counts(v, c) for v, c in zip(values, chans, strict=True)]
            body = HEADER.pack(MAGIC, VERSION, SAMPLE, seq, 0, seq * 2_000_000)
            body += SAMPLE_PAYLOAD.pack(last_cmd, 0, *raw)
            self.sock.sendto(body + struct.pack("<I", zlib.crc32(body)), addr)


def _table(name: str, d: dict) -> str:
    return f"[{name}]\n" + "".join(f"{k} = {v!r}\n" for k, v in d.items())


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("udp_box")
    box = Box()
    box.thread.start()
    cfg = tmp / "rig.toml"
    cfg.write_text(
        f'backend = "udp"\ncontroller_file = "{CONTROLLER}"\n'
        f"[udp]\nbox_port = {box.port}\n"
        f"[rt]\npriority = 0\npaced_read_timeout_s = {LOCK_STEP_READ_TIMEOUT_S}\n"
        f'[log]\ndir = "{tmp}"\nformat = "csv"\nautostart = true\n'
        f'[control]\nsocket = "{tmp / "activeseatd.sock"}"\n'
        + STALL_TOLERANT_SUPERVISOR
        + "".join(_table(f"calibration.{n}", c) for n, c in CHANNELS.items())
        + _table("calibration.output", OUTPUT)
    )
    try:
        daemon = subprocess.Popen(
            [str(find_executable("activeseatd")), "--config", str(cfg), "--cycles", str(CYCLES)],
            stderr=subprocess.PIPE,
            text=True,
        )
        reply = call_when_up(tmp / "activeseatd.sock", {"id": 1, "cmd": "arm"})
        assert reply["ok"], reply
        _, err = daemon.communicate(timeout=120)
        assert daemon.returncode == 0, err
    finally:
        box.stop.set()
        box.thread.join(timeout=5)
        box.sock.close()
    logs = sorted(tmp.glob("activeseat-*.csv"))
    assert len(logs) == 1, logs
    return box, io.load_log(logs[0]).data


def test_every_cycle_used_a_sample_of_the_box(run):
    box, data = run
    assert box.bad == 0
    assert len(data) >= CYCLES
    seqs = data["sequence"].astype(int).to_numpy()
    assert set(seqs) <= set(box.sent)
    np.testing.assert_array_equal(np.diff(seqs), 1)  # lock-step: no gap, no repeat


def test_logged_si_values_are_the_box_physical_values(run):
    box, data = run
    seqs = data["sequence"].astype(int).to_numpy()
    truth = np.array([box.sent[s] for s in seqs])
    for i, (name, c) in enumerate(CHANNELS.items()):
        lsb_si = c["adc_volts_per_count"] * abs(c["si_per_volt"])
        err = np.abs(data[name].to_numpy() - truth[:, i])
        assert err.max() <= 0.5 * lsb_si * (1 + 1e-9) + 1e-15, (name, err.max(), lsb_si)
        assert np.ptp(truth[:, i]) > 500 * lsb_si, name  # the record spans many LSBs
        # A 0.2 % scale error in the library's conversion would exceed the bound on these data.
        wrong = np.abs(1.002 * data[name].to_numpy() - truth[:, i])
        assert wrong.max() > 0.5 * lsb_si, name


def test_logged_commands_are_what_the_box_decodes(run):
    box, data = run
    seqs = data["sequence"].astype(int).to_numpy()
    assert set(seqs) <= set(box.commands)  # every cycle answered its sample
    decoded = np.array([dac_to_volts(box.commands[s][0]) for s in seqs])
    enabled = np.array([box.commands[s][1] & 1 for s in seqs]) == 1  # flags bit 0 drive_enable
    np.testing.assert_array_equal(enabled, data["drive_enable"].to_numpy() == 1)
    lsb = OUTPUT["dac_volts_per_count"]
    err = np.abs(decoded - data["command"].to_numpy())
    assert err.max() <= 0.5 * lsb * (1 + 1e-9), err.max()
    # The drive ran and commanded volts, not LSBs: the comparison is of real signals.
    assert enabled.sum() > CYCLES // 2
    assert np.abs(decoded[enabled]).max() > 0.1
    assert np.abs(1.01 * data["command"].to_numpy() - decoded).max() > 0.5 * lsb  # 1 % scale
    # Disabled: the safe code is the one of 0 V, round(offset_V / LSB) (polarity·0 = 0).
    safe = round(OUTPUT["offset_V"] / lsb)
    assert {box.commands[s][0] for s in seqs[~enabled]} == {safe}
