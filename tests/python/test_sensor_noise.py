"""Measurement noise seen by the controller (SimulationOptions.sensor_noise): statistics of what
the controller receives against the true recorded signals, seeding, and validation."""

from __future__ import annotations

import numpy as np
import pytest

import activeseat as aseat
from activeseat import _core, excitation


class Recorder(aseat.Controller):
    """Passive (0 V) controller that records every sensor sample it is given."""

    def __init__(self):
        super().__init__()
        self.rows = []

    def reset(self):
        self.rows = []

    def step(self, s):
        self.rows.append(
            (
                s.time_s,
                s.platform_displacement_m,
                s.seat_displacement_m,
                s.seat_acceleration_m_per_s2,
                s.driver_acceleration_m_per_s2,
            )
        )
        return 0.0


def _run(sigma_x, sigma_a, seed=1, duration=20.0):
    opts = aseat.SimulationOptions()
    opts.sensor_noise = _core.SensorNoise(
        displacement_std_m=sigma_x, acceleration_std_m_per_s2=sigma_a, seed=seed
    )
    rec = Recorder()
    exc = excitation.band_limited_random(1.0, 0.5, 10.0, duration_s=duration, seed=3)
    res = aseat.simulate(aseat.load_params("paper_nominal"), exc, rec, options=opts)
    assert res.ok, res.message
    seen = np.array(rec.rows)
    n = len(seen)
    true = np.column_stack(
        [
            res.platform_displacement[:n],
            res.seat_displacement[:n],
            res.seat_acceleration[:n],
            res.driver_acceleration[:n],
        ]
    )
    np.testing.assert_allclose(seen[:, 0], res.time[:n], atol=1e-12)
    return seen[:, 1:] - true


def test_noise_free_controller_sees_the_true_signals():
    err = _run(0.0, 0.0, duration=5.0)
    assert np.max(np.abs(err)) < 1e-12


def test_noise_statistics_match_the_requested_sigma():
    sx, sa = 1e-4, 0.05
    err = _run(sx, sa)
    n = len(err)  # 10 000 samples: the σ estimate is within ±2 % (about 3 standard errors)
    assert n >= 9999
    for col, sigma in zip(range(4), (sx, sx, sa, sa), strict=True):
        e = err[:, col]
        assert np.std(e) == pytest.approx(sigma, rel=0.03)
        assert abs(np.mean(e)) < 4 * sigma / np.sqrt(n)
    # Independent channels and white in time (lag-1 autocorrelation near 0).
    c = np.corrcoef(err.T)
    assert np.max(np.abs(c - np.eye(4))) < 0.05
    for col in range(4):
        e = err[:, col]
        assert abs(np.corrcoef(e[:-1], e[1:])[0, 1]) < 0.05


def test_noise_is_seeded():
    a = _run(1e-4, 0.05, seed=7, duration=4.0)
    b = _run(1e-4, 0.05, seed=7, duration=4.0)
    c = _run(1e-4, 0.05, seed=8, duration=4.0)
    np.testing.assert_array_equal(a, b)
    assert np.max(np.abs(a - c)) > 1e-5


@pytest.mark.parametrize(
    ("field", "value"),
    [("displacement_std_m", -1e-3), ("acceleration_std_m_per_s2", float("nan"))],
)
def test_invalid_noise_names_the_field(field, value):
    opts = aseat.SimulationOptions()
    noise = _core.SensorNoise()
    setattr(noise, field, value)
    opts.sensor_noise = noise
    with pytest.raises(ValueError, match=f"sensor_noise.{field}"):
        aseat.simulate(
            aseat.load_params("paper_nominal"),
            excitation.sine(2.0, 1.0, duration_s=1.0),
            options=opts,
        )
