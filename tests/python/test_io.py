"""Rig-log I/O (activeseat.io): CSV/HDF5 round trips, schema errors, the shipped synthetic logs
and their generator."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from activeseat import io

ROOT = Path(__file__).resolve().parents[2]
LOGS = ROOT / "data" / "rig_logs"


def _component_columns(n=50):
    t = np.arange(n) * 1e-3
    return {
        "time": t,
        "deformation": 0.01 * np.sin(2 * np.pi * t),
        "force": 30.0 * np.cos(2 * np.pi * t),
    }


@pytest.mark.parametrize("suffix", [".csv", ".h5"])
def test_round_trip_keeps_columns_units_and_metadata(tmp_path, suffix):
    meta = {"schema": "component", "provenance": {"who": "test"}, "true_values": {"f_c_N": 3.0}}
    path = io.save_log(tmp_path / f"log{suffix}", _component_columns(), meta)
    data, loaded = io.load_log(path)
    assert list(data.columns) == ["time", "deformation", "force"]
    assert data.attrs["units"] == {"time": "s", "deformation": "m", "force": "N"}
    assert loaded["provenance"] == {"who": "test"}
    assert loaded["true_values"] == {"f_c_N": 3.0}
    assert loaded["format_version"] == 1
    cols = _component_columns()
    for name, values in cols.items():
        np.testing.assert_allclose(data[name].to_numpy(), values, rtol=1e-8, atol=1e-12)


def test_float32_hdf5_rounds_signals_but_not_time(tmp_path):
    cols = _component_columns(2000)
    path = io.save_log(tmp_path / "a.h5", cols, {"schema": "component"}, signal_dtype="float32")
    log = io.load_log(path)
    np.testing.assert_array_equal(log.column("time"), cols["time"])
    np.testing.assert_allclose(log.column("force"), cols["force"], rtol=1e-7, atol=1e-12)
    assert not np.array_equal(log.column("force"), cols["force"])  # rounded, within 6e-8


def test_schema_errors_name_the_problem(tmp_path):
    cols = _component_columns()
    with pytest.raises(ValueError, match="schema"):
        io.make_log(cols, {"schema": "bogus"})
    with pytest.raises(ValueError, match="missing column.*force"):
        io.make_log({k: v for k, v in cols.items() if k != "force"}, {"schema": "component"})
    with pytest.raises(ValueError, match="unknown column.*speed"):
        io.make_log({**cols, "speed": cols["time"]}, {"schema": "component"})
    with pytest.raises(ValueError, match="at least one of platform_acceleration, command"):
        io.make_log({"time": cols["time"], "deformation": cols["deformation"]}, {"schema": "plant"})
    with pytest.raises(ValueError, match="format_version"):
        io.make_log(cols, {"schema": "component", "format_version": 7})
    with pytest.raises(ValueError, match="unknown log format"):
        io.save_log(tmp_path / "x.txt", cols, {"schema": "component"})
    with pytest.raises(ValueError, match="not found"):
        io.load_log(tmp_path / "missing.csv")
    # A CSV header that declares another unit, and one with a non-JSON metadata value.
    path = io.save_log(tmp_path / "u.csv", cols, {"schema": "component"})
    text = path.read_text().replace('"force": "N"', '"force": "kN"')
    path.write_text(text)
    with pytest.raises(ValueError, match="'force' has unit 'kN'"):
        io.load_log(path)
    bad = tmp_path / "bad.csv"
    bad.write_text("# schema = component?\ntime,deformation,force\n0,0,0\n")
    with pytest.raises(ValueError, match="bad.csv:1: metadata value is not JSON"):
        io.load_log(bad)


def test_shipped_logs_load_with_provenance_and_true_values():
    paths = sorted(LOGS.glob("*"))
    names = {p.name for p in paths}
    assert {"component_sweep_1khz.h5", "component_sine_500hz.csv"} <= names
    assert {"plant_sweep_small_1khz.h5", "plant_sweep_large_1khz.h5"} <= names
    assert sum(p.stat().st_size for p in paths) < 500_000  # small enough for the repository
    rates = set()
    for path in paths:
        log = io.load_log(path)
        meta = log.metadata
        assert meta["provenance"]["generator"] == "tools/make_rig_logs.py"
        assert meta["true_values"], path
        rate = io.sample_rate_hz(log)
        assert rate == pytest.approx(meta["sample_rate_hz"], rel=1e-9)
        rates.add(round(rate))
        t = log.column("time")
        assert np.all(np.diff(t) > 0)
    assert rates == {500, 1000}


def test_generator_reproduces_the_shipped_logs(tmp_path):
    spec = importlib.util.spec_from_file_location(
        "make_rig_logs", ROOT / "tools" / "make_rig_logs.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    for path in module.make_all(tmp_path):
        fresh, shipped = io.load_log(path), io.load_log(LOGS / path.name)
        assert list(fresh.data.columns) == list(shipped.data.columns)
        np.testing.assert_array_equal(fresh.data.to_numpy(), shipped.data.to_numpy())
        drop = ("provenance",)  # holds the package version
        a = {k: v for k, v in fresh.metadata.items() if k not in drop}
        b = {k: v for k, v in shipped.metadata.items() if k not in drop}
        assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)
