"""Python surface of params, plant and simulator, checked against independent references:
python-control (exact matrix-exponential LTI response), closed-form transmissibility, and a
second implementation of a control law."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

import activeseat as aseat
from activeseat import _core
from activeseat.params import copy_params


def sine(f_hz: float, amp_m: float, duration_s: float, fade_in_s: float = 0.0):
    return _core.SineExcitation(
        _core.SineParams(
            frequency_hz=f_hz,
            displacement_amplitude_m=amp_m,
            duration_s=duration_s,
            fade_in_s=fade_in_s,
        )
    )


def linear_rigid(c: float = 600.0) -> aseat.PlantParams:
    p = aseat.load_params("paper_nominal")
    p.driver_seat.rigid_driver = True
    p.suspension.elastic_model = aseat.params.ElasticModel.linear
    p.suspension.c_s_N_s_per_m = c
    p.suspension.c_viscous_N_s_per_m = c
    p.bouc_wen.enabled = False
    p.friction.model = aseat.params.FrictionModel.off
    p.actuator.enabled = False
    return p


def test_statespace_frequency_response_matches_closed_form():
    p = linear_rigid()
    sys = aseat.to_statespace(p)
    assert sys.input_labels == ["command", "platform_acceleration", "lumped_disturbance"]
    f = np.geomspace(0.5, 10, 30)
    w = 2 * np.pi * f
    resp = sys[1, 1](1j * w)  # platform acceleration -> seat acceleration
    m, k, c = 80.0, p.suspension.k_s_N_per_m, p.suspension.c_s_N_s_per_m
    ref = (c * 1j * w + k) / (m * (1j * w) ** 2 + c * 1j * w + k)
    np.testing.assert_allclose(resp, ref, rtol=1e-12)


def test_simulation_matches_python_control_forced_response():
    """The simulator (RK4, 500 Hz) against python-control's exact LTI solution of eq. (2)."""
    p = linear_rigid()
    f, amp, T = 1.7, 0.004, 6.0
    res = aseat.simulate(p, sine(f, amp, T, fade_in_s=2 / f))
    assert res.ok, res.message
    sys = aseat.to_statespace(p)
    # Drive the LTI model with the same platform acceleration on a fine grid (linear
    # interpolation is exact enough at 0.1 ms), then compare at the simulator's samples.
    t_fine = np.arange(0.0, T + 1e-9, 1e-4)
    exc = sine(f, amp, T, fade_in_s=2 / f)
    _, _, a_b = exc.evaluate(t_fine)
    u = np.vstack([np.zeros_like(t_fine), a_b, np.zeros_like(t_fine)])
    out = control.forced_response(sys[0, :], timepts=t_fine, inputs=u)
    x_ref = np.interp(res.time, t_fine, np.squeeze(out.outputs))
    err = np.max(np.abs(res.deformation - x_ref)) / np.max(np.abs(x_ref))
    assert err < 1e-4


class PyProportional(aseat.Controller):
    """u = k·x from the displacement sensors (a Python twin of DeformationFeedbackController)."""

    def __init__(self, k):
        super().__init__()
        self.k = k
        self.calls = 0

    def reset(self):
        self.calls = 0

    def step(self, s):
        self.calls += 1
        return self.k * (s.seat_displacement_m - s.platform_displacement_m)

    def name(self):
        return "py-proportional"


def test_python_controller_subclass_equals_cpp_controller():
    p = aseat.load_params("paper_nominal")
    exc = sine(2.0, 0.005, 3.0, fade_in_s=1.0)
    py = PyProportional(-30.0)
    r_py = aseat.simulate(p, exc, py)
    cpp = aseat.DeformationFeedbackController(aseat.DeformationFeedbackParams(k_x_V_per_m=-30.0))
    r_cpp = aseat.simulate(p, exc, cpp)
    assert r_py.controller == "py-proportional"
    assert py.calls == len(r_py.time) - 1
    np.testing.assert_array_equal(r_py.command, r_cpp.command)
    np.testing.assert_array_equal(r_py.deformation, r_cpp.deformation)
    assert np.max(np.abs(r_py.actuator_force)) > 1.0  # the controller did act


def test_python_controller_exception_propagates():
    class Broken(aseat.Controller):
        def step(self, s):
            raise ZeroDivisionError("boom")

    with pytest.raises(ZeroDivisionError, match="boom"):
        aseat.simulate(aseat.load_params("paper_nominal"), sine(2.0, 0.005, 0.2), Broken())


def test_controller_sample_time_must_match_the_simulation():
    # Issue 4: a controller discretised for another period is a clear error, not a silent run
    # with every command zeroed by the controller's own rate check.
    cfg = aseat.AdaptiveWeightedConfig(K=[52.07, -23.94, -0.8065, 0.0047], sample_time_s=0.001)
    ctrl = aseat.AdaptiveWeightedController(cfg)
    assert ctrl.sample_time_s() == 0.001
    p = aseat.load_params("paper_nominal")
    exc = sine(2.0, 0.005, 0.5)
    with pytest.raises(ValueError, match=r"controller\.sample_time_s = 0\.001 s.*= 0\.002 s"):
        aseat.simulate(p, exc, ctrl, sample_time_s=0.002)
    res = aseat.simulate(p, exc, ctrl, sample_time_s=0.001)
    assert res.ok
    assert np.allclose(np.diff(res.time), 0.001)
    moving = res.deformation[1:-1] != 0.0
    assert moving.all()
    assert np.all(res.command[1:-1][moving] != 0.0)  # no sample was rejected (command 0)


def test_python_controller_may_declare_its_sample_time():
    class At5ms(PyProportional):
        def sample_time_s(self):
            return 0.005

    p = aseat.load_params("paper_nominal")
    with pytest.raises(ValueError, match=r"controller\.sample_time_s = 0\.005 s"):
        aseat.simulate(p, sine(2.0, 0.005, 0.5), At5ms(-30.0))
    assert aseat.simulate(p, sine(2.0, 0.005, 0.5), At5ms(-30.0), sample_time_s=0.005).ok
    # Without an override a Python controller works at any rate (NaN).
    assert math.isnan(PyProportional(-30.0).sample_time_s())
    assert aseat.simulate(p, sine(2.0, 0.005, 0.5), PyProportional(-30.0), sample_time_s=0.001).ok


def test_rk4_and_cvode_agree_from_python():
    p = aseat.load_params("paper_nominal")
    exc = sine(2.3, 0.01, 3.0, fade_in_s=1.0)
    a = aseat.simulate(p, exc, integrator="rk4")
    b = aseat.simulate(p, exc, integrator="cvode")
    assert a.integrator == "rk4" and b.integrator == "cvode"
    assert b.stats["num_reinits"] > 0
    err = np.max(np.abs(a.deformation - b.deformation)) / np.max(np.abs(b.deformation))
    assert err < 1e-4


def test_result_signals_and_pandas_export():
    res = aseat.simulate(aseat.load_params("paper_nominal"), sine(2.0, 0.005, 1.0))
    df = res.to_pandas()
    assert list(df.columns) == list(aseat.sim.SIGNAL_NAMES)
    assert df.index.name == "time"
    assert df.attrs["units"]["actuator_force"] == "N"
    assert len(df) == len(res.time) == 501
    np.testing.assert_allclose(np.diff(res.time), 0.002)
    # seat = platform + deformation (absolute coordinates from relative ones)
    np.testing.assert_allclose(
        res.seat_displacement, res.platform_displacement + res.deformation, atol=1e-15
    )
    with pytest.raises(AttributeError, match="no attribute or signal 'nope'"):
        _ = res.nope


def test_params_round_trip_and_copy(tmp_path):
    p = aseat.load_params("paper_perturbed")
    q = copy_params(p)
    q.driver_seat.m_d_kg = 70.0
    assert p.driver_seat.m_d_kg == 52.0
    path = aseat.save_params(q, tmp_path / "q.toml")
    r = aseat.load_params(path)
    assert r.driver_seat.m_d_kg == 70.0
    assert r.to_toml() == q.to_toml()


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"substeps": 0}, "substeps"),
        ({"sample_time_s": -0.002}, "sample_time_s"),
        ({"t_end_s": 0.0}, "t_end_s"),
        ({"integrator": "euler"}, "integrator"),
        ({"delay_s": -1.0}, "delay_s"),
        ({"delay_s": math.nan}, "delay_s"),
    ],
)
def test_bad_simulation_options_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        aseat.simulate(aseat.load_params("paper_nominal"), sine(2.0, 0.005, 1.0), **kwargs)


def test_max_step_larger_than_sample_period_is_rejected():
    opt = aseat.SimulationOptions(integrator=_core.IntegratorKind.cvode, max_step_s=0.004)
    with pytest.raises(ValueError, match="max_step_s"):
        aseat.simulate(aseat.load_params("paper_nominal"), sine(2.0, 0.005, 1.0), options=opt)


@pytest.mark.parametrize(
    ("section", "key", "value", "field"),
    [
        ("driver_seat", "m_d_kg", -65.0, "driver_seat.m_d_kg"),
        ("driver_seat", "m_s_kg", math.nan, "driver_seat.m_s_kg"),
        ("end_stop", "x_max_m", 0.0, "end_stop.x_max_m"),
        ("scissor", "arm_length_m", 0.18, "scissor.arm_length_m"),
        ("friction", "v_eps_m_per_s", 0.0, "friction.v_eps_m_per_s"),
    ],
)
def test_bad_params_name_the_field(section, key, value, field):
    p = aseat.load_params("paper_nominal")
    setattr(getattr(p, section), key, value)
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        aseat.SeatPlant(p)


def test_bad_params_file_names_file_and_key(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[driver_seat]\nm_d_kg = { value = -3.0, source = 'T' }\n")
    with pytest.raises(ValueError, match=r"driver_seat\.m_d_kg = -3"):
        aseat.load_params(bad)
    typo = tmp_path / "typo.toml"
    typo.write_text("[driver_seat]\nmass_kg = 3.0\n")
    with pytest.raises(ValueError, match=r"typo\.toml: driver_seat\.mass_kg"):
        aseat.load_params(typo)
    with pytest.raises(FileNotFoundError, match="neither a shipped set"):
        aseat.load_params(tmp_path / "missing.toml")
    # What is not a file of keys is an error naming it, never the paper_nominal defaults.
    (tmp_path / "empty.toml").write_text("")
    (tmp_path / "comments.toml").write_text("# nothing here\n\n")
    # Refused content is a ValueError, a path that cannot be read as a file an OSError subclass.
    for path, needle, error in (
        (tmp_path / "empty.toml", "has no parameters", ValueError),
        (tmp_path / "comments.toml", "has no parameters", ValueError),
        (tmp_path, "a directory", IsADirectoryError),
        ("/dev/null", "not a regular file", ValueError),
    ):
        with pytest.raises(error, match=needle) as e:
            aseat.load_params(path)
        assert str(path) in str(e.value)


def test_unknown_keyword_is_a_type_error():
    with pytest.raises(TypeError, match="m_driver"):
        aseat.params.DriverSeatParams(m_driver=3.0)


def test_divergence_is_a_status():
    p = aseat.load_params("paper_nominal")
    p.end_stop.k_stop_N_per_m = 0.0
    p.end_stop.c_stop_N_s_per_m = 0.0
    res = aseat.simulate(p, sine(1.0, 0.6, 5.0))
    assert res.status == aseat.sim.SimulationStatus.diverged
    assert "deformation" in res.message
    assert len(res.time) == len(res.deformation) < 2501


# ---- simulate's excitation argument (issue 15): strings, arrays, DataFrames, clear errors ----


def test_simulate_takes_a_spec_string_an_array_and_a_dataframe():
    import pandas as pd

    from activeseat import excitation as ex

    params = aseat.load_params("paper_nominal")
    # A string is the excitation of excitation.from_spec, t_end_s long, with the given seed.
    by_name = aseat.simulate(params, "EM3", t_end_s=4.0, seed=3)
    direct = aseat.simulate(params, ex.iso7096("EM3", duration_s=4.0, seed=3), t_end_s=4.0)
    assert np.array_equal(by_name.deformation, direct.deformation)
    assert not np.array_equal(
        by_name.deformation, aseat.simulate(params, "EM3", t_end_s=4.0, seed=4).deformation
    )
    # Sampled platform accelerations of a 2 Hz sine (as control.forced_response takes U): away
    # from the replay's 0.5 s tapers and the start transient, the seat moves as under the
    # analytic sine.
    fs, f, amp = 200.0, 2.0, 1.0
    t = np.arange(int(12.0 * fs)) / fs
    sine = ex.sine(f, amp, duration_s=12.0)
    a = sine.evaluate(t)[2]  # its platform acceleration, sampled
    assert np.isclose(np.max(np.abs(a)), amp, rtol=1e-6)
    ref = aseat.simulate(params, sine, t_end_s=11.0)
    from_array = aseat.simulate(params, a, fs=fs, t_end_s=11.0)
    sel = (ref.time > 6.0) & (ref.time < 10.0)
    err = np.max(np.abs(from_array.deformation[sel] - ref.deformation[sel]))
    assert err < 0.005 * np.max(np.abs(ref.deformation[sel])), err  # measured 0.10 %
    # timepts and a DataFrame (time column or index) give the same run as fs.
    same = aseat.simulate(params, a, timepts=t, t_end_s=11.0)
    assert np.array_equal(same.deformation, from_array.deformation)
    frame = pd.DataFrame({"time": t, "platform_acceleration": a})
    assert np.array_equal(
        aseat.simulate(params, frame, t_end_s=11.0).deformation, from_array.deformation
    )
    indexed = frame.set_index("time")
    assert np.array_equal(
        aseat.simulate(params, indexed, t_end_s=11.0).deformation, from_array.deformation
    )


def test_simulate_says_what_it_expects():
    params = aseat.load_params("paper_nominal")
    with pytest.raises(TypeError, match="expected an Excitation.*got object"):
        aseat.simulate(params, object())
    with pytest.raises(ValueError, match="fs: required"):
        aseat.simulate(params, np.zeros(100))
    with pytest.raises(ValueError, match=r"fs = -5"):
        aseat.simulate(params, np.zeros(100), fs=-5.0)
    with pytest.raises(ValueError, match="1-D array"):
        aseat.simulate(params, np.zeros((10, 2)), fs=100.0)
    with pytest.raises(ValueError, match="timepts"):
        aseat.simulate(params, np.zeros(100), timepts=np.arange(50) * 0.01)
    with pytest.raises(ValueError, match="EM12X.*must be one of EM1"):
        aseat.simulate(params, "EM12x")
    with pytest.raises(ValueError, match="'wobble:3' is not one of"):
        aseat.simulate(params, "wobble:3")
    with pytest.raises(ValueError, match="only for an array"):
        aseat.simulate(params, "EM3", fs=100.0)
    with pytest.raises(TypeError, match="controller: expected a Controller.*got str"):
        aseat.simulate(params, "EM3", "default")
    with pytest.raises(TypeError, match="plant: expected PlantParams"):
        aseat.simulate("paper_nominal", "EM3")
    import pandas as pd

    with pytest.raises(ValueError, match="platform_acceleration"):
        aseat.simulate(params, pd.DataFrame({"time": [0.0, 0.1], "a": [0.0, 1.0]}))


def test_sample_rate_is_the_configured_rate():
    params = aseat.load_params("paper_nominal")
    r = aseat.simulate(params, "EM3", t_end_s=2.0)
    assert r.sample_rate_hz == 500.0  # not 1/median(diff(time)) = 499.99999999999955
    assert np.isclose(1.0 / np.median(np.diff(r.time)), 500.0, rtol=1e-12)
    opt = aseat.SimulationOptions()
    opt.record_every = 4
    slow = aseat.simulate(params, "EM3", options=opt, sample_time_s=0.001, t_end_s=2.0)
    assert slow.sample_rate_hz == 250.0
    assert np.isclose(1.0 / np.median(np.diff(slow.time)), 250.0, rtol=1e-12)
