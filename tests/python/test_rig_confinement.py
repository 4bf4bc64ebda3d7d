"""No client can make activeseatd touch a path its config does not allow (issue 18, items 8-9, and
the FIFO / /dev/zero config cases): start_log takes a file name in [log].dir only, load_controller
reads only from [control].controller_dir and says only "not allowed" outside it. The daemon is a
real process (sim backend)."""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
from pathlib import Path

import pytest
from rig_test_config import STALL_TOLERANT_SUPERVISOR

from activeseat import rig

ROOT = Path(__file__).resolve().parents[2]
CONTROLLER = ROOT / "data" / "controllers" / "default.toml"


def _tree(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


@pytest.fixture
def daemon(tmp_path):
    logs, ctrl, secret = tmp_path / "logs", tmp_path / "controllers", tmp_path / "rootonly"
    for d in (logs, ctrl, secret):
        d.mkdir()
    shutil.copy(CONTROLLER, ctrl / "ok.toml")
    (secret / "secret.toml").write_text("[controller]\nfilter_variant = 'hunter2-SECRET'\n")
    sock = tmp_path / "d.sock"
    cfg = tmp_path / "sim.toml"
    cfg.write_text(
        f'backend = "sim"\ncontroller_file = "{ctrl / "ok.toml"}"\n'
        "[sim]\nsine_amplitude_m = 0.0\n[rt]\npriority = 0\n"
        + STALL_TOLERANT_SUPERVISOR
        + f'[log]\ndir = "{logs}"\n[control]\nsocket = "{sock}"\ncontroller_dir = "{ctrl}"\n'
    )
    proc = rig.start_daemon(cfg, socket_path=sock)
    try:
        with rig.RigClient(sock) as client:
            yield client, tmp_path
    finally:
        proc.stop()


@pytest.mark.parametrize(
    "name",
    [
        "../rootonly/pwned.csv",
        "rootonly/pwned.csv",
        "/tmp/x.h5",
        "nul.csv\0.h5",
        ".hidden.h5",
        "..",
        "x.txt",
        "a\nb.h5",
    ],
)
def test_start_log_takes_a_file_name_in_the_log_dir_only(daemon, name):
    client, root = daemon
    before = _tree(root)
    outside_existed = Path("/tmp/x.h5").exists()
    with pytest.raises(rig.RigRequestError) as err:
        client.start_log(name)
    assert err.value.code == "invalid_argument"
    assert err.value.message.startswith("path = ") or err.value.message.startswith("name = ")
    assert _tree(root) == before  # nothing created anywhere
    assert Path("/tmp/x.h5").exists() == outside_existed


def test_a_log_is_created_in_the_log_dir_with_mode_0640(daemon):
    client, root = daemon
    path = Path(client.start_log("ok.h5")["path"])
    client.stop_log()
    assert path == root / "logs" / "ok.h5"
    assert stat.S_IMODE(path.stat().st_mode) == 0o640


@pytest.mark.parametrize(
    "request_path",
    ["{root}/rootonly/secret.toml", "{root}/rootonly/missing.toml", "../rootonly/secret.toml",
     "{root}/controllers/../rootonly/secret.toml", "/dev/zero", "/etc/shadow"],
)  # fmt: skip
def test_load_controller_outside_the_controller_dir_says_only_not_allowed(daemon, request_path):
    client, root = daemon
    path = request_path.format(root=root)
    with pytest.raises(rig.RigRequestError) as err:
        client.request("load_controller", path=path)
    msg = err.value.message
    assert err.value.code == "invalid_argument" and msg.endswith("(not allowed)"), msg
    # Nothing about the file: the same words for a secret, a missing file and a device.
    assert msg == f"path = {_json_str(path)} (not allowed)"
    assert "hunter2" not in msg and "filter_variant" not in msg


def test_a_symlink_out_of_the_controller_dir_is_not_allowed(daemon):
    client, root = daemon
    link = root / "controllers" / "link.toml"
    link.symlink_to(root / "rootonly" / "secret.toml")
    with pytest.raises(rig.RigRequestError) as err:
        client.request("load_controller", path=str(link))
    assert err.value.message.endswith("(not allowed)") and "hunter2" not in err.value.message


def test_a_fifo_in_the_controller_dir_is_refused_without_blocking(daemon):
    client, root = daemon
    fifo = root / "controllers" / "fifo.toml"
    os.mkfifo(fifo)
    with pytest.raises(rig.RigRequestError) as err:
        client.request("load_controller", path=str(fifo))
    assert "not a regular file" in err.value.message
    assert client.request("load_controller", path="ok.toml")["path"] == "ok.toml"


@pytest.mark.parametrize("kind", ["fifo", "/dev/zero"])
def test_a_fifo_or_dev_zero_as_controller_file_is_a_config_error(tmp_path, kind):
    target = tmp_path / "fifo.toml"
    if kind == "fifo":
        os.mkfifo(target)
    else:
        target = Path("/dev/zero")
    cfg = tmp_path / "sim.toml"
    cfg.write_text(f'backend = "sim"\ncontroller_file = "{target}"\n[rt]\npriority = 0\n')
    r = subprocess.run(
        [str(rig.find_executable("activeseatd")), "--config", str(cfg)],
        capture_output=True,
        text=True,
        timeout=30,
        check=False,
    )
    assert r.returncode == 2, r.stderr
    assert "controller_file" in r.stderr and "not a regular file" in r.stderr, r.stderr


def _json_str(s: str) -> str:
    import json

    return json.dumps(s, ensure_ascii=False)
