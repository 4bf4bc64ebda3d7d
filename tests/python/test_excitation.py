"""Excitation generators against independent references: the ISO 7096 / ISO 8608 definitions
(typed in below with their source), SciPy filters and Welch estimates, and analytic signals."""

import numpy as np
import pytest
from scipy import integrate, signal

from activeseat import excitation as ex

# standards.md §2.2 (HVLab hvtestspectrum.m / hvtestsignal.m, implementing EN ISO 7096:2000):
# high-pass (corner Hz, poles), low-pass (corner Hz, poles), G_max [(m/s²)²/Hz], target unweighted
# r.m.s. [m/s²] in the 8-pole band (0.89 Hz, upper edge), and the computed G(f) peak (value, Hz).
# EM7: hvtestsignal.m targets 2.36 m/s² but its PSD integrates to 2.26 (= ISO 5007 AG1 with the
# identical PSD); the library documents choosing 2.26.
EM_TABLE = {
    "EM1": ((1.5, 4), (2.5, 4), 2.82, 1.71, 11.22, (2.20, 1.94)),
    "EM2": ((1.5, 4), (3.0, 4), 2.72, 2.05, 11.22, (2.40, 2.12)),
    "EM3": ((1.5, 4), (3.0, 4), 1.93, 1.73, 11.22, (1.71, 2.12)),
    "EM4": ((1.5, 4), (3.0, 4), 0.60, 0.96, 11.22, (0.53, 2.12)),
    "EM5": ((1.5, 4), (3.5, 1), 1.11, 1.94, 17.78, (0.76, 2.09)),
    "EM6": ((6.5, 2), (9.0, 2), 0.79, 1.65, 17.78, (0.34, 7.65)),
    "EM7": ((3.0, 8), (3.5, 8), 9.25, 2.26, 11.22, (5.54, 3.24)),
    "EM8": ((3.0, 4), (3.0, 2), 1.45, 1.05, 17.78, (0.40, 3.33)),
    "EM9": ((3.5, 4), (4.0, 2), 2.10, 1.63, 17.78, (0.78, 4.01)),
}


def reference_psd(cls, f):
    """G_max·|H_HP|²·|H_LP|² from SciPy's analog Butterworth prototypes (exact Q values)."""
    (f_hp, n_hp), (f_lp, n_lp), g_max, *_ = EM_TABLE[cls]
    w = 2 * np.pi * np.asarray(f, dtype=float)
    _, h_hp = signal.freqs(*signal.butter(n_hp, 2 * np.pi * f_hp, "high", analog=True), worN=w)
    _, h_lp = signal.freqs(*signal.butter(n_lp, 2 * np.pi * f_lp, "low", analog=True), worN=w)
    return g_max * np.abs(h_hp * h_lp) ** 2


def sample(exc, fs):
    """(t, x, v, a) on the grid k/fs over the excitation's duration."""
    t = np.arange(round(exc.duration_s * fs) + 1) / fs
    return (t, *exc.evaluate(t))


def smoothed_welch(y, fs, nperseg, bins=3):
    f, p = signal.welch(y, fs=fs, nperseg=nperseg)
    return f, np.convolve(p, np.ones(bins) / bins, mode="same")


# --------------------------------------------------------------------------------------------
# ISO 7096


@pytest.mark.parametrize("cls", list(EM_TABLE))
def test_iso7096_target_psd_matches_definition(cls):
    g_max = EM_TABLE[cls][2]
    peak_value, peak_hz = EM_TABLE[cls][5]
    f = np.linspace(0.01, 30.0, 30000)
    g = ex.iso7096_target_psd(cls, f)
    # HVLab's Q values are Butterworth's rounded to 3 digits: the shapes agree to 0.5 % of G_max.
    assert np.max(np.abs(g - reference_psd(cls, f))) < 5e-3 * g_max
    assert g.max() == pytest.approx(peak_value, abs=0.006)
    assert f[np.argmax(g)] == pytest.approx(peak_hz, abs=0.011)
    assert ex.iso7096_spec(cls).target_rms_m_per_s2 == EM_TABLE[cls][3]
    assert ex.iso7096_target_psd(cls, peak_hz) == pytest.approx(np.interp(peak_hz, f, g), rel=1e-3)


@pytest.mark.parametrize("cls", ["EM1", "EM3", "EM5", "EM6", "EM7", "EM9"])
def test_iso7096_band_rms_matches_class_target(cls):
    fs = 200.0
    exc = ex.iso7096(cls, duration_s=600.0, sample_rate_hz=fs, seed=11)
    _, _, _, a = sample(exc, fs)
    band_high = EM_TABLE[cls][4]
    # The HVLab band: 8-pole Butterworth high-pass at 0.89 Hz and low-pass at the upper edge,
    # applied causally (as hvtestsignal.m's bandrms), r.m.s. over the record after 5 s of settling.
    sos_hp = signal.butter(8, 0.89, "high", fs=fs, output="sos")
    sos_lp = signal.butter(8, band_high, "low", fs=fs, output="sos")
    banded = signal.sosfilt(sos_lp, signal.sosfilt(sos_hp, a))
    rms = np.sqrt(np.mean(banded[int(5 * fs) :] ** 2))
    assert rms == pytest.approx(EM_TABLE[cls][3], rel=0.015)


@pytest.mark.parametrize("cls", ["EM1", "EM3", "EM6", "EM7", "EM9"])
def test_iso7096_welch_psd_matches_class_shape(cls):
    fs = 100.0
    exc = ex.iso7096(cls, duration_s=3600.0, sample_rate_hz=fs, seed=2024)
    _, _, _, a = sample(exc, fs)
    f, p = smoothed_welch(a, fs, nperseg=2048)
    band = (f >= 0.5) & (f <= 20.0)
    g_max = EM_TABLE[cls][2]
    g_ref = reference_psd(cls, f[band])
    # HVLab's tolerance band: target ± 10 % of the PSD maximum, at every frequency in the band.
    assert np.max(np.abs(p[band] - g_ref)) < 0.1 * g_max
    # Peak level and position: the estimated peak is within tolerance of the tabulated peak, and it
    # sits where the target itself is within tolerance of its maximum.
    peak_value, _ = EM_TABLE[cls][5]
    assert abs(p[band].max() - peak_value) < 0.1 * g_max
    f_hat = f[band][np.argmax(p[band])]
    assert reference_psd(cls, [f_hat])[0] > peak_value - 0.1 * g_max


def test_iso7096_starts_at_rest_without_drift():
    exc = ex.iso7096("EM1", duration_s=300.0, seed=5)
    t, x, v, a = sample(exc, 200.0)
    assert (x[0], v[0]) == (0.0, pytest.approx(0.0, abs=1e-6))
    assert abs(x[-1]) < 1e-9 and abs(v[-1]) < 1e-6
    # Bounded displacement (an acceleration-tapered signal would drift by metres over 300 s).
    assert np.max(np.abs(x)) < 0.1
    # x, v, a are consistent: integrating a twice (trapezoid, fine grid) reproduces v and x.
    v_int = integrate.cumulative_trapezoid(a, t, initial=0.0)
    x_int = integrate.cumulative_trapezoid(v, t, initial=0.0)
    assert np.max(np.abs(v_int - v)) < 1e-3 * np.max(np.abs(v))
    assert np.max(np.abs(x_int - x)) < 1e-3 * np.max(np.abs(x))


# --------------------------------------------------------------------------------------------
# ISO 8608


def test_iso8608_displacement_psd_level_and_slope():
    # standards.md §2.3: G_d(n) = G_d(n0)(n/n0)^-2, n0 = 0.1 cycle/m; class C geometric mean
    # G_d(n0) = 256e-6 m³. At speed V the temporal PSD is G_z(f) = G_d(f/V)/V.
    speed = 10.0
    fs = 100.0
    exc = ex.iso8608_road("C", speed, duration_s=2400.0, sample_rate_hz=fs, seed=3)
    assert ex.iso8608_reference_psd(ex.Iso8608Class.C) == pytest.approx(256e-6)
    _, x, _, a = sample(exc, fs)
    f, p = signal.welch(x, fs=fs, nperseg=4096)
    # 1-10 Hz: ≥ 10× the 0.1 Hz low-frequency cut (n_c = 0.01 cycle/m), where it changes G by ≤ 1 %.
    band = (f >= 1.0) & (f <= 10.0)
    n = f[band] / speed
    g_d = p[band] * speed
    g_formula = 256e-6 * (n / 0.1) ** -2
    assert np.median(g_d / g_formula) == pytest.approx(1.0, abs=0.05)
    slope = np.polyfit(np.log(n), np.log(g_d), 1)[0]
    assert slope == pytest.approx(-2.0, abs=0.05)
    # The acceleration is the displacement's second derivative: its PSD is (2πf)⁴ G_z, up to the
    # spline's (1 + (2πf/fs)²/12)² at these frequencies (≤ 3 % at 5 Hz).
    _, p_a = signal.welch(a, fs=fs, nperseg=4096)
    low = (f >= 1.0) & (f <= 5.0)
    ratio = p_a[low] / ((2 * np.pi * f[low]) ** 4 * p[low])
    assert np.all(np.abs(ratio - 1.0) < 0.05)


def test_iso8608_class_and_seed():
    a = ex.iso8608_road("B", 5.0, duration_s=30.0, seed=1)
    b = ex.iso8608_road(ex.Iso8608Class.B, 5.0, duration_s=30.0, seed=1)
    c = ex.iso8608_road("B", 5.0, duration_s=30.0, seed=2)
    t = np.linspace(0.0, 30.0, 5001)
    assert np.array_equal(a.evaluate(t)[0], b.evaluate(t)[0])
    assert not np.allclose(a.evaluate(t)[0], c.evaluate(t)[0])


# --------------------------------------------------------------------------------------------
# Band-limited random


def test_band_limited_random_flat_psd_and_rms():
    fs = 200.0
    exc = ex.band_limited_random(1.0, 1.0, 8.0, duration_s=600.0, sample_rate_hz=fs, seed=9)
    t, _, _, a = sample(exc, fs)
    interior = (t > 1.0) & (t < t[-1] - 1.0)
    assert np.sqrt(np.mean(a[interior] ** 2)) == pytest.approx(1.0, rel=0.01)
    f, p = smoothed_welch(a, fs, nperseg=2048, bins=5)
    level = 1.0 / (8.0 - 1.0)  # a_rms² / bandwidth
    inside = (f >= 1.3) & (f <= 7.7)
    assert np.mean(p[inside]) == pytest.approx(level, rel=0.05)
    assert np.all(np.abs(p[inside] / level - 1.0) < 0.15)
    outside = (f <= 0.6) | (f >= 8.5)
    assert np.max(p[outside]) < 0.02 * level
    assert exc.target_psd(4.0) == pytest.approx(level)


def test_band_limited_random_seed_reproducibility():
    t = np.linspace(0.0, 20.0, 4001)
    a = ex.band_limited_random(duration_s=20.0, seed=123).evaluate(t)
    b = ex.band_limited_random(duration_s=20.0, seed=123).evaluate(t)
    c = ex.band_limited_random(duration_s=20.0, seed=124).evaluate(t)
    for u, w in zip(a, b, strict=True):
        assert np.array_equal(u, w)
    assert np.max(np.abs(a[2] - c[2])) > 0.1


# --------------------------------------------------------------------------------------------
# Replay


def _record(fs=200.0, duration=30.0):
    """Displacement of three sines (not at rest at the ends) and its exact acceleration."""
    t = np.arange(int(duration * fs) + 1) / fs
    parts = [(0.010, 0.7, 0.3), (0.004, 1.9, 1.0), (0.002, 4.3, 2.0)]
    x = sum(amp * np.sin(2 * np.pi * f * t + ph) for amp, f, ph in parts)
    a = sum(-amp * (2 * np.pi * f) ** 2 * np.sin(2 * np.pi * f * t + ph) for amp, f, ph in parts)
    return t, x, a


def _without_cubic(t, x):
    """x minus its least-squares cubic (the drift removal documented for acceleration replay)."""
    return x - np.polyval(np.polyfit(t, x, 3), t)


def test_replay_acceleration_round_trip_removes_offset():
    t, x, a = _record()
    # Sensor offset and a linear offset drift: integrated, 0.05·t²/2 + 0.002·t³/6 ≈ 31 m after 30 s.
    exc = ex.replay(t, a + 0.05 + 0.002 * t, taper_s=0.0)
    x_rep, _, a_rep = exc.evaluate(t)
    # Piecewise-linear ẍ integrates with relative error (2πf/fs)²/12 ≤ 1.5e-3 (4.3 Hz component).
    assert np.max(np.abs(x_rep - _without_cubic(t, x))) < 2e-5
    np.testing.assert_allclose(
        a_rep[1:-1],
        a[1:-1] - np.polyval(np.polyder(np.polyfit(t, x, 3), 2), t[1:-1]),
        atol=1e-3 * np.max(np.abs(a)),
    )


def test_replay_highpass_removes_slow_drift():
    t, x, a = _record(duration=60.0)
    drift = 0.02 * np.sin(2 * np.pi * 0.02 * t + 0.5)  # slow sensor drift, not a polynomial
    exc = ex.replay(t, a + drift, highpass_hz=0.2, taper_s=0.0)
    x_rep = exc.evaluate(t)[0]
    interior = (t > 10.0) & (t < 50.0)
    err = x_rep - _without_cubic(t, x)
    # Without the high-pass, the drift alone would move the platform by 0.02/(2π·0.02)² ≈ 1.3 m.
    # 4th-order 0.2 Hz high-pass: the drift is attenuated 10⁴-fold, the sines (≥ 0.7 Hz) pass.
    assert np.max(np.abs(err[interior])) < 0.05 * 0.01
    assert np.max(np.abs(err)) < 0.05  # edge transients stay local (≈ 1/f_hp = 5 s)


def test_replay_displacement_round_trip_and_csv(tmp_path):
    t, x, a = _record()
    exc = ex.replay(t, x, quantity="displacement", taper_s=0.0)
    x_rep, _, a_rep = exc.evaluate(t)
    assert np.max(np.abs(x_rep - x)) < 1e-12
    # Spline second derivative vs the exact one: relative error ≈ (2πf/fs)²/12 per component.
    assert np.max(np.abs(a_rep[10:-10] - a[10:-10])) < 2e-3 * np.max(np.abs(a))
    path = tmp_path / "platform.csv"
    np.savetxt(path, np.column_stack([t, x]), delimiter=",", header="time_s,z_m", comments="")
    from_csv = ex.replay(path, quantity="displacement", value_column="z_m", taper_s=0.0)
    assert np.array_equal(from_csv.evaluate(t)[0], x_rep)
    assert from_csv.duration_s == pytest.approx(30.0)


def test_replay_resamples_irregular_time():
    rng = np.random.default_rng(0)
    t = np.cumsum(rng.uniform(0.004, 0.006, 4000))
    x = 0.01 * np.sin(2 * np.pi * 1.1 * t)
    exc = ex.replay(t, x, quantity="displacement", sample_rate_hz=100.0, taper_s=0.0)
    assert exc.sample_period_s == pytest.approx(0.01)
    tt = np.linspace(1.0, t[-1] - t[0] - 1.0, 500)
    # Time restarts at the first sample; a natural cubic spline resamples a 1.1 Hz sine closely.
    assert np.max(np.abs(exc.evaluate(tt)[0] - 0.01 * np.sin(2 * np.pi * 1.1 * (tt + t[0])))) < 1e-6


# --------------------------------------------------------------------------------------------
# Shock, sine, stepped sine, sweep


def test_half_sine_peak_and_net_zero_velocity():
    exc = ex.half_sine_shock(15.0, pulse_duration_s=0.08, compensation_ratio=5.0, duration_s=2.0)
    t = np.linspace(0.0, 2.0, 400001)
    x, v, a = exc.evaluate(t)
    assert a.max() == pytest.approx(15.0, rel=1e-6)
    assert t[np.argmax(a)] == pytest.approx(exc.peak_time_s, abs=1e-5)
    assert (x[-1], v[-1], a[-1]) == (0.0, 0.0, 0.0)
    # Integrating the acceleration independently: zero net velocity and displacement.
    v_int = integrate.cumulative_trapezoid(a, t, initial=0.0)
    x_int = integrate.cumulative_trapezoid(v_int, t, initial=0.0)
    assert abs(v_int[-1]) < 1e-8 and abs(x_int[-1]) < 1e-8
    assert np.max(np.abs(v_int - v)) < 1e-8
    # Closed-form extreme displacement −A·D²(k/(2π) + 1/π²) = −0.03068 m.
    assert x.min() == pytest.approx(-15.0 * 0.08**2 * (5.0 / (2 * np.pi) + 1 / np.pi**2), rel=1e-6)
    bump = ex.half_sine_shock(peak_displacement_m=0.04, duration_s=3.0)
    assert bump.evaluate(np.linspace(0.0, 3.0, 300001))[0].max() == pytest.approx(0.04, rel=1e-6)


def test_sine_and_array_evaluation():
    exc = ex.sine(2.0, 1.5, duration_s=5.0)
    w = 4 * np.pi
    t = np.array([[0.1, 0.2], [0.3, 0.45]])
    x, v, a = exc.evaluate(t)
    assert x.shape == (2, 2)
    np.testing.assert_allclose(x, 1.5 / w**2 * np.sin(w * t), atol=1e-15)
    np.testing.assert_allclose(v, 1.5 / w * np.cos(w * t), atol=1e-14)
    np.testing.assert_allclose(a, -1.5 * np.sin(w * t), atol=1e-13)
    assert exc.evaluate(0.125) == pytest.approx((1.5 / w**2, 0.0, -1.5), abs=1e-14)
    assert "sine 2 Hz" in exc.name
    assert ex.sine(0.5, displacement_amplitude_m=0.01).acceleration_amplitude_m_per_s2 == (
        pytest.approx(0.01 * np.pi**2)
    )


def test_stepped_sine_dwells():
    exc = ex.stepped_sine(ex.log_spaced_frequencies(0.5, 10.0, 6))
    dwells = exc.dwells()
    assert [d.frequency_hz for d in dwells] == pytest.approx(np.geomspace(0.5, 10.0, 6))
    for d in dwells:
        # 1.5 m/s² capped at 10 mm (math.md §5): A = min(1.5, 0.01·ω²).
        assert d.acceleration_amplitude_m_per_s2 == pytest.approx(
            min(1.5, 0.01 * (2 * np.pi * d.frequency_hz) ** 2)
        )
        periods = (d.end_s - d.start_s - d.settle_s) * d.frequency_hz
        assert periods == pytest.approx(round(periods)) and round(periods) >= 10
        t = np.linspace(d.start_s + d.settle_s, d.end_s, 2001)
        a = exc.evaluate(t)[2]
        assert np.max(np.abs(a)) == pytest.approx(d.acceleration_amplitude_m_per_s2, rel=1e-4)
    assert ex.sine(1.0, 1.0).dwells() == []


def test_log_sweep_frequency():
    exc = ex.log_sweep(0.5, 8.0, duration_s=40.0)
    assert exc.frequency_at(20.0) == pytest.approx(2.0)
    np.testing.assert_allclose(exc.frequency_at(np.array([0.0, 40.0])), [0.5, 8.0])


# --------------------------------------------------------------------------------------------
# Bad input


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: ex.sine(-1.0, 1.0), "frequency_hz"),
        (lambda: ex.sine(1.0), "acceleration_amplitude_m_per_s2"),
        (
            lambda: ex.sine(1.0, 1.0, displacement_amplitude_m=0.01),
            "acceleration_amplitude_m_per_s2",
        ),
        (lambda: ex.log_sweep(2.0, 2.0), "end_frequency_hz"),
        (lambda: ex.stepped_sine([]), "frequencies_hz"),
        (lambda: ex.band_limited_random(high_frequency_hz=120.0), "high_frequency_hz"),
        (lambda: ex.iso7096("EM10"), "em_class"),
        (lambda: ex.iso7096("EM3", sample_rate_hz=50.0), "sample_rate_hz"),
        (lambda: ex.iso8608_road("C", -3.0), "speed_m_per_s"),
        (lambda: ex.half_sine_shock(), "peak_acceleration_m_per_s2"),
        (lambda: ex.replay([0, 1, 2, 3], [0, 1, 2]), "values"),
        (lambda: ex.replay([0, 1, 2], [0, 1, 2]), "time_s"),
        (lambda: ex.replay([0, 1, 3, 2, 4], [0, 1, 2, 3, 4]), r"time_s\[3\]"),
        (lambda: ex.replay([0, 1, 1, 2, 4], [0, 1, 2, 3, 4]), r"time_s\[2\]"),
        (lambda: ex.replay([0, 1, 2, 3, 4], [0, 1, np.nan, 3, 4]), "values"),
        (lambda: ex.replay([0, 1, 2, 3, 4], [0, 1, 2, 3, 4], quantity="jerk"), "quantity"),
    ],
)
def test_bad_input_raises_value_error_naming_the_field(make, field):
    with pytest.raises(ValueError, match=field):
        make()


def test_bad_csv_names_the_column(tmp_path):
    path = tmp_path / "rec.csv"
    path.write_text("time_s,acc\n0,0\n0.1,1\n0.2,0\n0.3,-1\n0.4,0\n")
    with pytest.raises(ValueError, match="value_column.*'accel'.*time_s, acc"):
        ex.replay(path, value_column="accel")
    with pytest.raises(FileNotFoundError, match="missing.csv") as info:
        ex.replay(tmp_path / "missing.csv", value_column="acc")
    assert info.value.filename == str(tmp_path / "missing.csv")
    path.write_text("time_s,acc\n0,0\n0.1,x\n")
    with pytest.raises(ValueError, match="line 3"):
        ex.replay(path, value_column="acc")


def test_params_reject_unknown_keywords():
    with pytest.raises(TypeError, match="frequency"):
        ex.SineParams(frequency=2.0)
    p = ex.Iso7096Params(em_class=ex.Iso7096Class.EM5, seed=7)
    assert "EM5" in repr(p) and p.duration_s == 60.0
