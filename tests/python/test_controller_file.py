"""Controller files through Python: round trip of a file made from a real design, errors naming
the key, and an independent parse of the written TOML with the standard library's tomllib that
must agree with the design's K and spec (the C++ side is tests/cpp/test_controller_file.cpp)."""

from __future__ import annotations

import errno
import math
import tomllib

import pytest

from activeseat import _core

SPEC_SCALARS = [
    "omega_c_rad_per_s",
    "k1",
    "k2",
    "k3",
    "k4",
    "a_rho",
    "b_rho_m",
    "tau_bar_s",
    "w_max",
    "x_max_m",
    "F_max_N",
    "k_u_envelope_N_per_V",
    "m_s_kg",
]
SPEC_INTERVALS = ["m_d_kg", "k_s_N_per_m", "c_s_N_s_per_m", "k_u_N_per_V"]


@pytest.fixture(scope="module")
def design():
    plant = _core.PlantParams()
    spec = _core.nominal_design_spec(plant)
    spec.epsilon_grid = [1.0]
    options = _core.DesignOptions(mode=_core.DesignMode.gamma_optimal, certify_full_box=False)
    d = _core.design_controller(plant, spec, options)
    assert d.ok, d.message
    return d


@pytest.fixture(scope="module")
def posterior(design):
    options = _core.PosteriorCheckOptions(
        gamma=design.certification.level1.gamma, tau_grid_points=3
    )
    return _core.check_posterior(design.K, design.spec, options)


@pytest.fixture()
def made(design, posterior):
    f = _core.make_controller_file(design, 0.002, posterior)
    f.provenance.params_file = "data/params/paper_nominal.toml"
    f.provenance.note = 'python "round trip"'
    return f


@pytest.fixture()
def text(made):
    return _core.controller_file_to_toml(made)


def _same(a: float, b: float) -> bool:
    return (math.isnan(a) and math.isnan(b)) or a == b


def test_round_trip_through_python(made, text, tmp_path):
    back = _core.parse_controller_file(text, "mem.toml")
    assert _core.controller_file_to_toml(back) == text
    assert list(back.controller.K) == list(made.controller.K)
    assert back.design_spec.epsilon_grid == [1.0]
    assert back.provenance.note == 'python "round trip"'
    assert back.certificate.level3 is not None
    assert _same(back.certificate.level3.max_hinf, made.certificate.level3.max_hinf)
    path = tmp_path / "ctrl.toml"
    _core.save_controller_file(made, path)  # os.PathLike accepted
    loaded = _core.load_controller_file(path)
    assert _core.controller_file_to_toml(loaded) == text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ctrl.toml"]


def test_file_values_come_from_the_design(design, posterior, made):
    assert list(made.controller.K) == list(design.K)
    assert made.design.options.mode == _core.DesignMode.gamma_optimal
    assert made.design.gamma_min == design.gamma_min.gamma
    assert made.certificate.highest_level == design.certification.highest()
    assert made.certificate.level1.gamma == design.certification.level1.gamma
    assert made.certificate.level3.vertex_count == len(posterior.vertices)
    assert made.controller.u_max_V == _core.u_max(design.spec)


def test_tomllib_agrees_on_K_and_the_spec(design, text):
    data = tomllib.loads(text)
    assert data["format_version"] == _core.CONTROLLER_FILE_FORMAT_VERSION
    assert data["controller"]["K"] == list(design.K)  # exact: shortest round-trip text
    spec = design.spec
    ds = data["design_spec"]
    for name in SPEC_SCALARS:
        assert ds[name] == getattr(spec, name), name
    for name in SPEC_INTERVALS:
        iv = getattr(spec, name)
        assert ds[name] == {"min": iv.min, "max": iv.max}, name
    assert ds["epsilon_grid"] == list(spec.epsilon_grid)
    assert ds["state_scaling"] == list(spec.state_scaling)
    assert ds["disturbance_scaling"] == list(spec.disturbance_scaling)
    assert ds["filter_variant"] == spec.filter_variant.name
    assert ds["rho_form"] == spec.rho_form.name
    assert "r_u" not in ds  # unset
    assert data["controller"]["slew_rate_V_per_s"] == math.inf
    assert data["design"]["options"]["mode"] == "gamma_optimal"
    assert data["certificate"]["level1"]["gamma"] == design.certification.level1.gamma


def _replace(text: str, section: str, key: str, line: str) -> str:
    out, current, done = [], "", False
    for row in text.splitlines():
        if row.startswith("["):
            current = row[1 : row.index("]")]
        if not done and current == section and row.startswith(key + " = "):
            done = True
            if line:
                out.append(line)
            continue
        out.append(row)
    assert done, (section, key)
    return "\n".join(out) + "\n"


@pytest.mark.parametrize(
    ("section", "key", "line", "pattern"),
    [
        ("controller", "K", "K = [1.0, 2.0, nan, 4.0]", r"controller\.K\[2\] = nan"),
        ("controller", "K", 'K = [1.0, "x", 3.0, 4.0]', r"controller\.K\[1\].*a number"),
        ("design_spec", "a_rho", "", r"design_spec\.a_rho: missing required key"),
        ("design_spec", "tau_bar_s", "tau_bar_s = -1.0", r"design_spec\.tau_bar_s = -1"),
        ("design_spec", "m_d_kg", "m_d_kg = { min = 70.0, max = 65.0 }", r"design_spec\.m_d_kg"),
        ("controller", "rho_form", 'rho_form = "cubic"', r"controller\.rho_form = 'cubic'"),
        ("", "format_version", "format_version = 9", r"format_version = 9 \(unsupported"),
        ("certificate", "highest_level", "highest_level = 2", r"certificate\.highest_level"),
    ],
)
def test_bad_files_raise_value_error_naming_the_key(text, section, key, line, pattern):
    with pytest.raises(ValueError, match=pattern) as info:
        _core.parse_controller_file(_replace(text, section, key, line), "bad.toml")
    assert str(info.value).startswith("bad.toml: ")


def test_unknown_key_and_missing_file(text, tmp_path):
    bad = text.replace("[controller]\n", "[controller]\ngain = 1.0\n")
    with pytest.raises(ValueError, match=r"bad\.toml: controller\.gain: unknown key"):
        _core.parse_controller_file(bad, "bad.toml")
    missing = tmp_path / "missing.toml"
    with pytest.raises(FileNotFoundError, match="cannot open") as info:
        _core.load_controller_file(missing)
    assert info.value.errno == errno.ENOENT and info.value.filename == str(missing)
    with pytest.raises(IsADirectoryError, match="a directory"):
        _core.load_controller_file(tmp_path)
    unwritable = tmp_path / "no_such_folder" / "c.toml"
    with pytest.raises(FileNotFoundError, match="cannot create temporary file"):
        _core.save_controller_file(_core.parse_controller_file(text, "ok.toml"), unwritable)
    assert not unwritable.parent.exists()


def test_save_refuses_an_invalid_file_and_keeps_the_old_one(made, tmp_path):
    path = tmp_path / "ctrl.toml"
    _core.save_controller_file(made, path)
    before = path.read_text()
    made.controller.K = [0.0, 0.0, math.nan, 0.0]
    with pytest.raises(ValueError, match=r"controller\.K\[2\]"):
        _core.save_controller_file(made, path)
    assert path.read_text() == before


def test_loaded_config_drives_the_same_controller(made, text):
    loaded = _core.parse_controller_file(text, "mem.toml")
    a = _core.AdaptiveWeightedController(made.controller)
    b = _core.AdaptiveWeightedController(loaded.controller)
    for k in range(500):
        s = _core.SensorSignals()
        s.time_s = 0.002 * k
        s.sample_time_s = 0.002
        s.seat_displacement_m = 0.03 * math.sin(2 * math.pi * 2.0 * s.time_s)
        s.driver_acceleration_m_per_s2 = 3.0 * math.cos(2 * math.pi * 2.0 * s.time_s)
        assert a.step(s).command_V == b.step(s).command_V


def test_make_default_controller_script_writes_a_loadable_file(tmp_path):
    import importlib.util
    from pathlib import Path

    script = Path(__file__).resolve().parents[2] / "tools" / "make_default_controller.py"
    spec = importlib.util.spec_from_file_location("make_default_controller", script)
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    out = tmp_path / "c.toml"
    args = ["--spec", "nominal", "--mode", "gamma_optimal", "--epsilon-grid", "1"]
    args += ["--no-certify-full-box", "--no-posterior", "--note", "test", "--out", str(out)]
    assert tool.main(args) == 0
    f = _core.load_controller_file(out)
    assert f.design.options.mode == _core.DesignMode.gamma_optimal
    assert f.design_spec.epsilon_grid == [1.0]
    assert f.design.options.certify_full_box is False
    assert f.certificate.level3 is None
    assert f.provenance.params_file == "paper_nominal"
    assert f.provenance.note.startswith("test; made by: tools/make_default_controller.py --spec")
