"""Tests of activeseat.metrics against independent references (scipy.signal, closed forms).

Reference values typed in here cite their source; nothing is compared with the code's own output.
"""

import numpy as np
import pytest
from scipy import signal

from activeseat import metrics

# ---- independent re-statement of the ISO 8041-1 cascade (standards.md §1.1/§1.2) ---------------

_Q12 = 1.0 / np.sqrt(2.0)
# ISO 8041-1 Table 3 via standards.md §1.2: f1 f2 f3 f4 Q4 f5 Q5 f6 Q6 K (None = absent stage).
_TABLE3 = {
    "Wk": (0.4, 100, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0),
    "Wd": (0.4, 100, 2.0, 2.0, 0.63, None, None, None, None, 1.0),
    "Wc": (0.4, 100, 8.0, 8.0, 0.63, None, None, None, None, 1.0),
    "We": (0.4, 100, 1.0, 1.0, 0.63, None, None, None, None, 1.0),
    "Wf": (0.08, 0.63, None, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0),
    "Wj": (0.4, 100, None, None, None, 3.75, 0.91, 5.32, 0.91, 1.0),
    "Wb": (0.4, 100, 16.0, 16.0, 0.55, 2.5, 0.9, 4.0, 0.95, 1.024),
}


def _stages(name):
    """(b, a, prewarp ω) polynomial stages in s, highest power first, of the ISO 8041-1 cascade."""
    f1, f2, f3, f4, q4, f5, q5, f6, q6, k = _TABLE3[name]
    w = {
        i: (2 * np.pi * f if f is not None else None)
        for i, f in enumerate((f1, f2, f3, f4, f5, f6), 1)
    }
    out = [
        ([1.0, 0.0, 0.0], [1.0, w[1] / _Q12, w[1] ** 2], w[1]),  # s²/(s² + ω1 s/Q1 + ω1²)
        ([w[2] ** 2], [1.0, w[2] / _Q12, w[2] ** 2], w[2]),  # ω2²/(s² + ω2 s/Q2 + ω2²)
    ]
    num = [k / w[3], k] if w[3] is not None else [k]  # K (1 + s/ω3)
    den = [1 / w[4] ** 2, 1 / (q4 * w[4]), 1.0] if w[4] is not None else [1.0]
    if w[3] is not None or w[4] is not None:
        out.append((num, den, w[4] if w[4] is not None else w[3]))
    if w[5] is not None:  # (s² + ω5 s/Q5 + ω5²)/(s² + ω6 s/Q6 + ω6²)
        out.append(([1.0, w[5] / q5, w[5] ** 2], [1.0, w[6] / q6, w[6] ** 2], np.sqrt(w[5] * w[6])))
    return out


def _cascade(name):
    b, a = np.array([1.0]), np.array([1.0])
    for bs, as_, _ in _stages(name):
        b, a = np.polymul(b, bs), np.polymul(a, as_)
    return b, a


def _seat_filter(fs, fn=2.0, zeta=0.3):
    """Digital model of a passive seat: (2ζω s + ω²)/(s² + 2ζω s + ω²), bilinear at fs."""
    wn = 2 * np.pi * fn
    return signal.bilinear([2 * zeta * wn, wn**2], [1.0, 2 * zeta * wn, wn**2], fs)


# ---- weightings ----------------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(_TABLE3))
def test_weighting_response_matches_scipy_freqs_of_independent_cascade(name):
    f = np.logspace(-2, 3, 400)
    b, a = _cascade(name)
    _, h_ref = signal.freqs(b, a, worN=2 * np.pi * f)
    h = metrics.weighting_response(name, f)
    assert h.shape == f.shape
    np.testing.assert_allclose(h, h_ref, rtol=1e-9, atol=1e-14)


def test_weighting_response_accepts_enum_scalar_and_list():
    # ISO 2631-1 Table 3 via standards.md §1.3: |Wk(4 Hz)| = 0.967, |Wd(1 Hz)| = 1.011.
    assert abs(metrics.weighting_response(metrics.Weighting.Wk, 4.0)) == pytest.approx(
        0.967, rel=5e-3
    )
    assert np.abs(metrics.weighting_response("wd", [1.0]))[0] == pytest.approx(1.011, rel=5e-3)


@pytest.mark.parametrize("name", ["Wk", "Wd", "Wb"])
@pytest.mark.parametrize("discretization", ["prewarped_bilinear", "bilinear"])
def test_weighting_filter_matches_scipy_per_section_bilinear(name, discretization):
    # Per-section bilinear transform written independently with scipy.signal.bilinear, with the
    # prewarped constant c = ω_p/tan(ω_p/(2 fs)) (standards.md §1.4), and scipy's sosfilt.
    fs = 500.0
    sos_ref = []
    for b, a, wp in _stages(name):
        fs_eff = wp / (2 * np.tan(wp / (2 * fs))) if discretization != "bilinear" else fs
        bz, az = signal.bilinear(b, a, fs_eff)
        sos_ref.append(np.concatenate([bz / az[0], az / az[0]]))
    sos_ref = np.array(sos_ref)
    filt = metrics.weighting_filter(name, fs, discretization)
    f = np.linspace(0.1, 240, 300)
    _, h_ref = signal.sosfreqz(sos_ref, worN=f, fs=fs)
    np.testing.assert_allclose(filt.frequency_response(f), h_ref, rtol=1e-9, atol=1e-12)
    x = np.random.default_rng(3).standard_normal(5000)
    np.testing.assert_allclose(filt.filter(x), signal.sosfilt(sos_ref, x), rtol=1e-9, atol=1e-12)


def test_weighting_filter_step_and_reset():
    filt = metrics.weighting_filter("Wk", 200.0)
    x = np.sin(np.arange(100) * 0.3)
    y = filt.filter(x)
    assert [filt.step(v) for v in x[:5]] == pytest.approx(y[:5], abs=0)
    filt.reset()
    assert filt.step(x[0]) == y[0]


# ---- metrics -------------------------------------------------------------------------------------


def test_sine_oracles_and_list_input():
    # standards.md §1.6: sine → a_w = |W| A/√2; 1 m/s² r.m.s. at 100 rad/s gives Wk 0.7718.
    fs = 1000.0
    t = np.arange(int(200 * fs)) / fs
    a = np.sqrt(2.0) * np.sin(100.0 * t)
    assert metrics.weighted_rms(a, fs, "Wk") == pytest.approx(0.7718, rel=2e-3)
    assert metrics.weighted_rms(list(a), fs, metrics.Weighting.Wk) == metrics.weighted_rms(a, fs)
    assert metrics.weighted_rms(a, timepts=t) == pytest.approx(
        metrics.weighted_rms(a, fs), rel=1e-9
    )
    s = 2.0 * np.sin(2 * np.pi * 5.0 * t[:10000])  # 50 whole periods
    assert metrics.crest_factor(s, weighting=None) == pytest.approx(np.sqrt(2.0), rel=1e-9)
    # VDV/(a_w T^¼) = √2 (3/8)^¼ = 1.1067 (standards.md §1.6)
    assert metrics.vdv_ratio(s, fs, weighting=None) == pytest.approx(1.1067, abs=5e-5)
    assert metrics.vdv(s, fs, None) == pytest.approx(2.0 * (3 * 10.0 / 8) ** 0.25, rel=1e-9)
    assert metrics.rms(s) == pytest.approx(np.sqrt(2.0), rel=1e-9)
    assert metrics.peak(s) == pytest.approx(2.0, rel=1e-9)


def test_running_rms_pulse_closed_forms():
    # Pulse of level 2 for 0.5 s, τ = 1 s: linear MTVV √2, exponential 2√(1 − e^−0.5) (Eq. 2/3).
    fs = 1000.0
    x = np.zeros(3000)
    x[:500] = 2.0
    assert metrics.mtvv(x, fs, None) == pytest.approx(np.sqrt(2.0), rel=1e-12)
    exp = metrics.mtvv(x, fs, None, integration="exponential")
    assert exp == pytest.approx(2.0 * np.sqrt(1 - np.exp(-0.5)), rel=1e-12)
    assert metrics.mtvv_ratio(x, fs, None) == pytest.approx(np.sqrt(2.0) / np.sqrt(4 * 500 / 3000))
    assert metrics.running_rms(x, fs, None).shape == x.shape


def test_daily_exposure_and_reduction_ratio():
    # A(8) = a √(T/8 h) (Directive 2002/44/EC); R = (T_p − T_a)/T_p × 100 (math.md Eq. 47).
    assert metrics.daily_exposure_a8(1.0, 2 * 3600) == pytest.approx(0.5)
    assert metrics.reduction_ratio(1.2, 0.3) == pytest.approx(75.0)
    np.testing.assert_allclose(metrics.reduction_ratio([1.0, 2.0], [0.2, 2.0]), [80.0, 0.0])
    np.testing.assert_allclose(metrics.reduction_ratio(np.array([2j]), np.array([1.0])), [50.0])


# ---- transmissibility ----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def seat_record():
    """Platform: seeded white noise low-passed at 15 Hz; seat: the passive seat filter + noise."""
    fs = 200.0
    rng = np.random.default_rng(2024)
    n = int(1800 * fs)
    b_lp, a_lp = signal.butter(4, 15.0, fs=fs)
    platform = signal.lfilter(b_lp, a_lp, rng.standard_normal(n))
    b, a = _seat_filter(fs)
    seat_clean = signal.lfilter(b, a, platform)
    seat = seat_clean + 0.02 * rng.standard_normal(n)
    return fs, platform, seat, seat_clean, (b, a)


@pytest.mark.parametrize(
    "kwargs",
    [
        {},
        {"nperseg": 1024},
        {"nperseg": 500, "noverlap": 100, "window": "hamming", "detrend": "linear"},
        {"nperseg": 333, "noverlap": 0, "window": "boxcar", "detrend": False},
    ],
)
def test_h1_matches_scipy_csd_welch_coherence(seat_record, kwargs):
    fs, x, y, _, _ = seat_record
    x, y = x[:40000], y[:40000]
    est = metrics.h1_transmissibility(x, y, fs, **kwargs)
    sp = {
        "nperseg": kwargs.get("nperseg", 256),
        "noverlap": kwargs.get("noverlap"),
        "window": kwargs.get("window", "hann"),
        "detrend": kwargs.get("detrend", "constant"),
    }
    f, gxx = signal.welch(x, fs, **sp)
    _, gyy = signal.welch(y, fs, **sp)
    _, gxy = signal.csd(x, y, fs, **sp)
    _, coh = signal.coherence(x, y, fs, **sp)
    np.testing.assert_allclose(est.frequency, f, rtol=1e-12)
    scale = gxx.max()
    np.testing.assert_allclose(est.g_xx, gxx, rtol=1e-9, atol=1e-12 * scale)
    np.testing.assert_allclose(est.g_yy, gyy, rtol=1e-9, atol=1e-12 * gyy.max())
    np.testing.assert_allclose(est.g_xy, gxy, rtol=1e-9, atol=1e-12 * np.abs(gxy).max())
    band = (f > 0.5) & (f < 40)
    np.testing.assert_allclose(est.coherence[band], coh[band], rtol=1e-8)
    np.testing.assert_allclose(est.h1[band], gxy[band] / gxx[band], rtol=1e-8)


def test_h1_magnitude_matches_analytic_response_where_coherent(seat_record):
    fs, x, y, _, (b, a) = seat_record
    est = metrics.h1_transmissibility(x, y, fs, nperseg=2048)
    _, h_true = signal.freqz(b, a, worN=est.frequency, fs=fs)
    good = (est.coherence > 0.9) & (est.frequency > 0.3)
    assert good.sum() > 100  # the 0.3–15 Hz band
    rel = np.abs(est.magnitude[good] / np.abs(h_true[good]) - 1)
    assert np.median(rel) < 0.005
    assert rel.max() < 0.04
    phase_err = np.angle(est.h1[good] / h_true[good])
    assert np.abs(phase_err).max() < 0.04


def test_seat_time_domain_agrees_with_spectral_form(seat_record):
    # standards.md §2.1/§3: SEAT = a_wS/a_wP equals [∫|T|²G_pp W² df / ∫G_pp W² df]^½.
    fs, x, _, y_clean, (b, a) = seat_record
    seat_time = metrics.seat(x, y_clean, fs, "Wk")
    est = metrics.h1_transmissibility(x, y_clean, fs, nperseg=2048)
    seat_h1 = metrics.seat_from_transmissibility(est.frequency, est.h1, est.g_xx, "Wk")
    _, h_true = signal.freqz(b, a, worN=est.frequency, fs=fs)
    seat_true = metrics.seat_from_transmissibility(est.frequency, np.abs(h_true), est.g_xx)
    assert 0.3 < seat_time < 3.0
    assert seat_h1 == pytest.approx(seat_time, rel=0.01)
    assert seat_true == pytest.approx(seat_time, rel=0.01)


def test_stepped_sine_ratio_matches_filter_response():
    # Sine dwell through the seat filter: lock-in |T| and ∠T vs scipy.signal.freqz.
    fs, f = 500.0, 2.5
    b, a = _seat_filter(fs)
    t = np.arange(int(30 * fs)) / fs
    x = 0.8 * np.sin(2 * np.pi * f * t)
    y = signal.lfilter(b, a, x)
    res = metrics.stepped_sine_ratio(x, y, fs, f, t0=15.0)
    _, h = signal.freqz(b, a, worN=[f], fs=fs)
    assert res.magnitude == pytest.approx(abs(h[0]), rel=1e-6)
    assert res.phase_rad == pytest.approx(np.angle(h[0]), abs=1e-6)
    assert res.periods == 37  # floor(15 s × 2.5 Hz) = 37 whole periods fit before the end
    assert metrics.lock_in_amplitude(x, fs, f) == pytest.approx(-0.8j, abs=1e-12)


# ---- bad input -----------------------------------------------------------------------------------

_X = np.sin(np.arange(1000) * 0.1)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: metrics.weighted_rms([], 100.0), "a"),
        (lambda: metrics.weighted_rms([1.0, np.nan, 2.0], 100.0), "a"),
        (lambda: metrics.weighted_rms(np.ones((3, 3)), 100.0), "a"),
        (lambda: metrics.weighted_rms(_X, 0.0), "fs"),
        (lambda: metrics.weighted_rms(_X, -5.0), "fs"),
        (lambda: metrics.weighted_rms(_X), "fs"),
        (lambda: metrics.weighted_rms(_X, 20.0, "Wk"), "fs"),  # below 2·f4 = 25 Hz
        (lambda: metrics.weighted_rms(_X, 100.0, "Wz"), "weighting"),
        (lambda: metrics.weighted_rms(_X, 100.0, discretization="euler"), "discretization"),
        (
            lambda: metrics.weighted_rms(_X, timepts=np.r_[0.0, np.cumsum(np.ones(999))] ** 1.1),
            "timepts",
        ),
        (lambda: metrics.weighted_rms(_X, timepts=np.arange(10.0)), "timepts"),
        (lambda: metrics.running_rms(_X, 100.0, tau=-1.0), "tau"),
        (lambda: metrics.mtvv(_X, 100.0, integration="cubic"), "integration"),
        (lambda: metrics.crest_factor(np.zeros(10), weighting=None), "a"),
        (lambda: metrics.vdv([np.inf], 100.0, None), "a"),
        (lambda: metrics.daily_exposure_a8(1.0, -1.0), "duration"),
        (lambda: metrics.seat(_X, _X[:-1], 100.0), "a_seat"),
        (lambda: metrics.seat(np.zeros(1000), _X, 100.0), "a_platform"),
        (lambda: metrics.seat_from_transmissibility([1, 2], [1], [1, 1]), "transmissibility"),
        (lambda: metrics.seat_from_transmissibility([2, 1], [1, 1], [1, 1]), "f"),
        (lambda: metrics.seat_from_transmissibility([1, 2], [1, 1], [1, -1]), "floor_psd"),
        (lambda: metrics.h1_transmissibility(_X, _X[:-1], 100.0), "y"),
        (lambda: metrics.h1_transmissibility(_X, _X, 100.0, nperseg=2000), "nperseg"),
        (lambda: metrics.h1_transmissibility(_X, _X, 100.0, nperseg=64, noverlap=64), "noverlap"),
        (lambda: metrics.h1_transmissibility(_X, _X, 100.0, window="kaiser"), "window"),
        (lambda: metrics.h1_transmissibility(_X, _X, 100.0, detrend="cubic"), "detrend"),
        (lambda: metrics.stepped_sine_ratio(_X, _X, 100.0, 50.0), "f"),
        (lambda: metrics.stepped_sine_ratio(_X, _X, 100.0, 1.0, t0=9.5), "t1"),
        (lambda: metrics.stepped_sine_ratio(_X, _X, 100.0, 1.0, t1=20.0), "t1"),
        (lambda: metrics.stepped_sine_ratio(np.zeros(1000), _X, 100.0, 1.0), "x"),
        (lambda: metrics.lock_in_amplitude(_X, 100.0, 1.0, t0=-1.0), "t0"),
        (lambda: metrics.reduction_ratio(0.0, 1.0), "t_passive"),
        (lambda: metrics.reduction_ratio([1.0, 1.0], [1.0]), "t_active"),
        (lambda: metrics.weighting_response("Wk", [np.nan]), "f"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, name):
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        call()
