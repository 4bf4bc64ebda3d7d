// Natural cubic spline through scattered knots: used to resample and to represent displacements.
#pragma once

#include <cstddef>
#include <vector>

namespace activeseat {

/// Second derivatives M_i of the natural cubic spline through (t_i, y_i), i = 0 … n−1 (n ≥ 2 knots,
/// t strictly increasing; the caller validates): M_0 = M_{n−1} = 0 and, for 0 < i < n−1, with
/// h_i = t_{i+1} − t_i,
///   h_{i−1} M_{i−1} + 2(h_{i−1} + h_i) M_i + h_i M_{i+1} = 6[(y_{i+1} − y_i)/h_i − (y_i −
///   y_{i−1})/h_{i−1}],
/// solved by the Thomas algorithm (the system is diagonally dominant). Not RT-safe (allocates).
std::vector<double> NaturalSplineSecondDerivatives(const std::vector<double>& t,
                                                   const std::vector<double>& y);

/// Value at `t_eval` of the cubic spline with knot values `y` and second derivatives `m` on the
/// interval [t_i, t_{i+1}] (i + 1 < n): with h = t_{i+1} − t_i, A = (t_{i+1} − t_eval)/h, B = 1 −
/// A, A y_i + B y_{i+1} + ((A³ − A) m_i + (B³ − B) m_{i+1}) h²/6.
double CubicSplineValue(const std::vector<double>& t, const std::vector<double>& y,
                        const std::vector<double>& m, std::size_t i, double t_eval);

}  // namespace activeseat
