"""The shipped passive baselines behave as the paper describes them (issue spec, math.md §5–7)."""

from __future__ import annotations

import numpy as np

import activeseat as aseat
from activeseat.experiments import stepped_sine_transmissibility


def test_conventional_passive_seat_resonates_near_2hz_with_peak_1p1_to_1p2():
    freqs = np.arange(1.0, 3.51, 0.25)
    curve = stepped_sine_transmissibility(aseat.load_params("passive_seat"), freqs)
    peak, f_peak = curve.peak()
    assert 1.5 <= f_peak <= 2.5, f_peak
    assert 1.1 <= peak <= 1.2, peak
