"""activeseatd arms only a controller whose certificate covers its law (issue 19, item 3): a
hand-edited gain, a version-1 file or a file with no certified level is "uncertified", with the
reason, in status, load_controller and the event log; arm is refused unless the config says
[control].allow_uncertified = true, and then the arming is logged. The daemon is a real process
(sim backend); the files are the shipped default and edits of it."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from rig_test_config import STALL_TOLERANT_SUPERVISOR

from activeseat import _core, rig

ROOT = Path(__file__).resolve().parents[2]
CONTROLLER = ROOT / "data" / "controllers" / "default.toml"
V1 = ROOT / "tests" / "data" / "controller_v1.toml"


def _edit_gain(src: Path, dst: Path) -> None:
    """The issue's hand edit: K = [0, 60, 0, 0] (destabilising), certificate section untouched."""
    text = src.read_text()
    line = next(ln for ln in text.splitlines() if ln.startswith("K = ["))
    dst.write_text(text.replace(line, "K = [0.0, 60.0, 0.0, 0.0]", 1))


@pytest.fixture
def files(tmp_path):
    ctrl = tmp_path / "controllers"
    ctrl.mkdir()
    shutil.copy(CONTROLLER, ctrl / "ok.toml")
    _edit_gain(CONTROLLER, ctrl / "edited.toml")
    shutil.copy(V1, ctrl / "v1.toml")
    return ctrl


def _daemon(tmp_path: Path, ctrl: Path, first: str, allow: bool | None = None):
    sock = tmp_path / "d.sock"
    cfg = tmp_path / "sim.toml"
    extra = "" if allow is None else f"allow_uncertified = {str(allow).lower()}\n"
    cfg.write_text(
        f'backend = "sim"\ncontroller_file = "{ctrl / first}"\n'
        "[sim]\nsine_amplitude_m = 0.0\n[rt]\npriority = 0\n"
        + STALL_TOLERANT_SUPERVISOR
        + f'[log]\ndir = "{tmp_path}"\n[control]\nsocket = "{sock}"\ncontroller_dir = "{ctrl}"\n'
        + extra
    )
    return rig.start_daemon(cfg, socket_path=sock), sock


def test_the_files_are_what_the_test_says(files):
    # Independent of the daemon: the library's own verdict on each file.
    ok = _core.load_controller_file(str(files / "ok.toml"))
    assert _core.certified_level(ok) >= 1 and _core.certificate_mismatch(ok) == ""
    edited = _core.load_controller_file(str(files / "edited.toml"))
    assert list(edited.controller.K) == [0.0, 60.0, 0.0, 0.0]
    assert edited.certificate.highest_level >= 1  # the section still claims it
    assert _core.certified_level(edited) == 0  # but the digest says the law changed
    assert _core.certified_level(_core.load_controller_file(str(files / "v1.toml"))) == 0


def test_a_hand_edited_gain_is_refused_and_says_why(tmp_path, files):
    proc, sock = _daemon(tmp_path, files, "edited.toml")
    try:
        with rig.RigClient(sock) as c:
            st = c.status()["controller"]
            assert st["certified_level"] == 0
            assert "digest" in st["uncertified_reason"]
            with pytest.raises(rig.RigError) as e:
                c.arm()
            assert e.value.code == "rejected"
            assert "uncertified" in str(e.value) and "allow_uncertified" in str(e.value)
            assert c.status()["state"] == "idle"
            # Loading the certified file makes arm work; loading the v1 file makes it refused.
            loaded = c.load_controller(str(files / "ok.toml"))
            assert loaded["certified_level"] >= 1 and loaded["uncertified_reason"] is None
            c.arm()
            c.wait_for("running", timeout_s=10.0)
            c.disarm()
            c.wait_for("idle", timeout_s=10.0)
            loaded = c.load_controller(str(files / "v1.toml"))
            assert loaded["certified_level"] == 0 and "version 1" in loaded["uncertified_reason"]
            with pytest.raises(rig.RigError):
                c.arm()
            c.shutdown()
    finally:
        proc.stop()
    events = "\n".join(proc.events)
    assert "is uncertified" in events and "arm refused" in events


def test_allow_uncertified_arms_it_and_logs_it(tmp_path, files):
    proc, sock = _daemon(tmp_path, files, "edited.toml", allow=True)
    try:
        with rig.RigClient(sock) as c:
            c.arm()
            c.wait_for("running", timeout_s=10.0)
            c.disarm()
            c.wait_for("idle", timeout_s=10.0)
            c.shutdown()
    finally:
        proc.stop()
    assert any("arming the uncertified controller" in e for e in proc.events)


def test_allow_uncertified_must_be_a_boolean(tmp_path, files):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(
        f'backend = "sim"\ncontroller_file = "{files / "ok.toml"}"\n'
        f'[control]\nsocket = "{tmp_path / "s.sock"}"\nallow_uncertified = "yes"\n'
    )
    with pytest.raises(RuntimeError, match="allow_uncertified"):
        rig.start_daemon(cfg, socket_path=tmp_path / "s.sock")
