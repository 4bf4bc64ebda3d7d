// Smoothing differentiator for logged signals (deformation → deformation rate).
#pragma once

#include <vector>

namespace activeseat {

/// Derivative of the samples x(t_k) by a local least-squares line over the window
/// k − m … k + m (m = `half_window`, shrunk symmetrically near the ends, one-sided two-point
/// difference at the first and last sample):
///   ẋ_k = Σ_j (t_j − t̄)(x_j − x̄) / Σ_j (t_j − t̄)².
/// On uniform samples this is the first-derivative Savitzky–Golay filter of order 1 and 2: exact
/// for quadratics, noise gain σ_ẋ = σ_x·√(3/(m(m+1)(2m+1)))/T_s, phase-free, and its bias on a sine
/// of angular frequency ω is ẋ·(1 − ≈ (ω T_s)²·m(m+1)/6). Throws ConfigError if the lengths differ,
/// time is not strictly increasing, a value is not finite, fewer than 2 samples, or m < 1.
std::vector<double> SmoothedDerivative(const std::vector<double>& time_s,
                                       const std::vector<double>& x, int half_window);

}  // namespace activeseat
