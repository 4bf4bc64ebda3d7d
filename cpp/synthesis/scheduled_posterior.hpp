// Level 3 of the certification for a scheduled gain (issue 13, lpv.md §6): the a posteriori
// checks of CheckPosterior with the gain frozen at every point of a σ grid.
#pragma once

#include <vector>

#include "synthesis/posterior_check.hpp"
#include "synthesis/synthesis_result.hpp"

namespace activeseat {

/// The frozen gain K(σ) = σ·K_vertices[0] + (1 − σ)·K_vertices[1] of a two-vertex schedule (or
/// K_vertices[0] for a constant gain) [V/m, V·s/m, V·s²/m, V/m]. Throws ConfigError for an empty
/// list, more than two vertices or σ outside [0, 1].
Eigen::RowVector4d FrozenGain(const GainVertices& K_vertices, double sigma);

/// CheckPosterior of the frozen gain K(σ_k) at every σ_k of `sigma_grid` (each in [0, 1];
/// default 0, 0.125, …, 1) and, if `rho_grid` is not empty, with ρ frozen at every ρ_j of it as
/// well (each in RhoBounds(spec); the box of `spec` with a_ρ = ρ_j, so ρ takes the values ρ_j
/// and 1), merged into one result: the vertices of every point in grid order, the worst status
/// (failed > not converged > passed), every flag the AND and every maximum the maximum over the
/// grid. K is K(1) = K_vertices[0]; the message names the worst point. A constant gain (one
/// vertex) without a ρ grid is CheckPosterior itself. The grid points are checked on up to
/// std::thread::hardware_concurrency() threads and merged in grid order (the result does not
/// depend on the thread count); elapsed_s is the wall time, the per-check times are summed over
/// the points. Throws as CheckPosterior and FrozenGain, and ConfigError ("rho_grid[j]") for a ρ
/// outside the spec's interval.
PosteriorCheckResult CheckPosteriorScheduled(const GainVertices& K_vertices, const DesignSpec& spec,
                                             const PosteriorCheckOptions& options = {},
                                             std::vector<double> sigma_grid = {},
                                             const std::vector<double>& rho_grid = {});

}  // namespace activeseat
