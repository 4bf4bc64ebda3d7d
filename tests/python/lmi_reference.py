"""Independent reference of the delay-dependent, constrained, vertex-robust H∞ synthesis.

Test helper, not part of the package. Written from the design notes (math.md §2–3) with numpy and
cvxpy only: it does not call the C++ core, so the C++ augmented system and LMI builder can be
cross-checked against it.

Contents
  * `Spec`, `nominal_spec()`, `full_box_spec()`: design data (defaults of math.md §5).
  * `rho_of`, `rho_bounds`, `augmented`, `vertices`, `scale`: the augmented system (10)–(12) and its
    vertex set (§3.5), with the scaling x = S x̃, w = W w̃.
  * `theorem2_feasible`, `gamma_min`: the synthesis LMIs (32)–(33), K = Y X⁻¹ (34), γ bisection over
    an ε grid.
  * `isolation_target_gain`, `theorem2_target_gain`, `design`: the second pass of the design
    (math.md §3.7 step 2): at γ = (1 + δ)·γ_min, the certified gain nearest an isolating target.
  * `theorem1_check`, `theorem1_gamma_min`: the analysis LMIs (15)–(16) for a fixed K.
  * `hinf_sweep`, `rightmost_root`, `posterior_check`: a-posteriori checks of a gain with the exact
    delay e^{−jωτ} (frequency sweep) and the characteristic roots of the delayed closed loop
    (Chebyshev spectral discretisation of the infinitesimal generator, with a convergence check).

All LMIs are posed on the scaled system (Ã = S⁻¹AS, B̃ = S⁻¹B, Ẽ = S⁻¹EW, C̃ = CS); gains passed in
and returned are unscaled (u = K x, K = K̃ S⁻¹). γ is the L2 gain from the scaled disturbance w̃
to z.

Feasibility is decided as "minimise t subject to Φ̄_i ⪯ t·I (all vertices) and the other LMIs":
feasible iff the eigenvalues of the assembled Φ̄_i at the returned point are ≤ −STRICT_MARGIN/2.
The plain feasibility problem (objective 0, Φ̄_i ⪯ −margin·I) is what the theorems state, but
CLARABEL does not certify its infeasible instances (the dual objective diverges and it stops with a
NumericalError); the margin problem is always strictly feasible and so converges either way.
"""

from __future__ import annotations

import itertools
import math
import warnings
from dataclasses import dataclass, field, replace

import cvxpy as cp
import numpy as np

N_STATE = 4
N_DIST = 2

# Solver settings: tolerances ~1e-9, strictness margin 1e-8 on the scaled variables.
SOLVER_TOL = 1e-9
STRICT_MARGIN = 1e-8
_CLARABEL_OPTS = {
    "tol_gap_abs": SOLVER_TOL,
    "tol_gap_rel": SOLVER_TOL,
    "tol_feas": SOLVER_TOL,
    "tol_infeas_abs": SOLVER_TOL,
    "tol_infeas_rel": SOLVER_TOL,
    "tol_ktratio": 1e-7,
    "max_iter": 200,
}


# ------------------------------------------------------------------------------------------------
# Design data
# ------------------------------------------------------------------------------------------------


def scissor_force_gain(h_m: float, L_m: float = 0.40, i: float = 20.0, k_T: float = 0.38) -> float:
    """Eq. (39): k_u(h) = 2 i k_T / √(L² − h²) [N/V] (motor at the centre pivot, math.md §4–5)."""
    return 2.0 * i * k_T / math.sqrt(L_m * L_m - h_m * h_m)


H0_M = 0.15  # h0, math.md §5 [A]
X_MAX_M = 0.04  # x_max, math.md §5 [A]


@dataclass(frozen=True)
class Spec:
    """Design data. Intervals are (min, max) tuples; min == max makes a parameter nominal."""

    omega_c: float = 2 * math.pi * 8  # ω_c [rad/s], §5 [A]
    k1: float = 1.0  # §5 [A]
    k2: float = 1.0
    k3: float = 1.0
    k4: float = 1.0
    a_rho: float = 0.10  # §5 [A]
    b_rho: float = 0.02  # [m], §5 [A]
    rho_form: str = "gaussian"  # "gaussian" | "rational" (§2.3)
    rho_interval: str = "global"  # "global" = [a_ρ, 1] | "stroke" = [ρ(x_max), 1] (§2.3)
    rho_range: tuple[float, float] | None = None  # explicit override of the ρ interval
    variant: str = "A"  # "A": G1 of eq. (7); "B": ρ only as input weight (§2.2)
    tau_bar: float = 0.010  # τ̄ [s], §5 [A]
    w_max: float = 0.05  # energy bound on the scaled w̃, §5 [A]
    eps_grid: tuple[float, ...] = tuple(np.logspace(-2, 2, 9))  # §3.5
    x_max: float = X_MAX_M  # [m]
    F_max: float = 400.0  # [N], §5 [T]
    k_u_bar: float = scissor_force_gain(H0_M + X_MAX_M)  # envelope k̄_u = k_u(h0 + x_max), §1.4
    m_s: float = 15.0  # [kg], §5 [A]
    m_d: tuple[float, float] = (52.0, 65.0)  # [kg], §5 [T]
    k_s: tuple[float, float] = (4500.0, 5400.0)  # [N/m], §5 [T]
    c_s: tuple[float, float] = (426.0, 554.0)  # [N s/m], §5 [T]
    k_u: tuple[float, float] = (
        scissor_force_gain(H0_M - X_MAX_M),
        scissor_force_gain(H0_M + X_MAX_M),
    )  # [N/V], eq. (39) at h0 ∓ x_max
    r_u: float | None = None  # effort weight: z3 = r_u u(t − τ)
    S: tuple[float, ...] = (0.04, 0.4, 1.0, 1.0)  # state scaling, §3.5
    W: tuple[float, ...] = (1.0, 10.0)  # disturbance scaling, §3.5

    @property
    def u_max(self) -> float:
        """u_max = F_max / k̄_u [V] (§1.4)."""
        return self.F_max / self.k_u_bar

    @property
    def n_z(self) -> int:
        return 2 if self.r_u is None else 3


def full_box_spec(**kw) -> Spec:
    """The full parameter box of §3.5 (32 vertices)."""
    return replace(Spec(), **kw)


def nominal_spec(**kw) -> Spec:
    """Nominal plant (m_d = 65 kg, k_s = 4500, c_s = 426, k_u = k_u(h0)); only ρ is uncertain."""
    ku0 = scissor_force_gain(H0_M)
    base = Spec(m_d=(65.0, 65.0), k_s=(4500.0, 4500.0), c_s=(426.0, 426.0), k_u=(ku0, ku0))
    return replace(base, **kw)


def rho_of(x, spec: Spec):
    """ρ(x) of §2.3: Gaussian a + (1 − a) exp(−(x/b)²) or rational (b² + a x²)/(b² + x²)."""
    x = np.asarray(x, dtype=float)
    a, b = spec.a_rho, spec.b_rho
    if spec.rho_form == "gaussian":
        return a + (1.0 - a) * np.exp(-((x / b) ** 2))
    if spec.rho_form == "rational":
        return (b * b + a * x * x) / (b * b + x * x)
    raise ValueError(f"rho_form = {spec.rho_form!r}")


def rho_bounds(spec: Spec) -> tuple[float, float]:
    """[ρ_min, ρ_max] for the LMI vertices (§2.3)."""
    if spec.rho_range is not None:
        return tuple(map(float, spec.rho_range))
    if spec.rho_interval == "global":
        return (spec.a_rho, 1.0)
    if spec.rho_interval == "stroke":
        return (float(rho_of(spec.x_max, spec)), 1.0)
    raise ValueError(f"rho_interval = {spec.rho_interval!r}")


# ------------------------------------------------------------------------------------------------
# Augmented system (10)–(12)
# ------------------------------------------------------------------------------------------------


@dataclass
class System:
    """One (A, B, E, C, D) with the parameter values it was built for (unscaled or scaled)."""

    params: dict
    A: np.ndarray
    B: np.ndarray  # (n, 1)
    E: np.ndarray  # (n, n_w)
    C: np.ndarray  # (n_z, n)
    D: np.ndarray  # (n_z, 1)
    Cx: np.ndarray = field(default_factory=lambda: np.array([[1.0, 0.0, 0.0, 0.0]]))


def augmented(rho: float, m: float, k_s: float, c_s: float, k_u: float, spec: Spec) -> System:
    """A(ρ), B(ρ), E(ρ), C, D of eqs. (10)–(11), state [x, ẋ, x3, x4], w = [ẍ_b, f_d]."""
    wc, c1 = spec.omega_c, spec.k1 * spec.omega_c
    # Variant A filters the acceleration with G1(s; ρ) (pole −k2 ρ ω_c); variant B keeps the pole
    # fixed at −k2 ω_c and weights the input by ρ.
    pole = spec.k2 * wc * (rho if spec.variant == "A" else 1.0)
    A = np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [-k_s / m, -c_s / m, 0.0, 0.0],
            [-rho * c1 * k_s / m, -rho * c1 * c_s / m, -pole, 0.0],
            [spec.k3 * wc, 0.0, 0.0, -spec.k4 * wc],
        ]
    )
    B = np.array([[0.0], [k_u / m], [rho * c1 * k_u / m], [0.0]])
    E = np.array([[0.0, 0.0], [-1.0, 1.0 / m], [0.0, rho * c1 / m], [0.0, 0.0]])
    C = np.zeros((spec.n_z, N_STATE))
    C[0, 2] = 1.0
    C[1, 3] = 1.0
    D = np.zeros((spec.n_z, 1))
    if spec.r_u is not None:
        D[2, 0] = spec.r_u
    params = dict(rho=rho, m=m, k_s=k_s, c_s=c_s, k_u=k_u)
    return System(params, A, B, E, C, D)


def _unique(iv: tuple[float, float]) -> tuple[float, ...]:
    lo, hi = iv
    return (lo,) if lo == hi else (lo, hi)


def vertices(spec: Spec) -> list[System]:
    """Vertex systems over ρ, m = m_d + m_s, k_s, c_s, k_u (§3.5); degenerate ranges collapse."""
    out = []
    for rho, m_d, k_s, c_s, k_u in itertools.product(
        _unique(rho_bounds(spec)),
        _unique(spec.m_d),
        _unique(spec.k_s),
        _unique(spec.c_s),
        _unique(spec.k_u),
    ):
        out.append(augmented(rho, m_d + spec.m_s, k_s, c_s, k_u, spec))
    return out


def scale(sys: System, spec: Spec) -> System:
    """Ã = S⁻¹AS, B̃ = S⁻¹B, Ẽ = S⁻¹EW, C̃ = CS, C̃_x = C_x S (D unchanged: u and z are unscaled)."""
    S = np.diag(spec.S)
    Si = np.diag(1.0 / np.asarray(spec.S))
    W = np.diag(spec.W)
    return System(
        dict(sys.params), Si @ sys.A @ S, Si @ sys.B, Si @ sys.E @ W, sys.C @ S, sys.D, sys.Cx @ S
    )


# ------------------------------------------------------------------------------------------------
# Theorem 2 (synthesis), eqs. (32)–(34)
# ------------------------------------------------------------------------------------------------


@dataclass
class SynthesisResult:
    feasible: bool
    status: str
    gamma: float
    eps: float
    tau_bar: float
    K: np.ndarray | None = None  # unscaled gain, u = K x
    K_scaled: np.ndarray | None = None
    X: np.ndarray | None = None
    Zb: np.ndarray | None = None
    max_eig_phi: float = math.nan  # max over vertices of λ_max(Φ̄_i) at the returned point
    margin: float = math.nan  # t* of min t s.t. Φ̄_i ⪯ t I (the solver's value)
    solve_time_s: float = 0.0
    mu: float = math.nan  # second pass: (K̃ − K̃_t) X (K̃ − K̃_t)ᵀ at the returned point


def _sym(M):
    return (M + M.T) / 2


def _solve(problem: cp.Problem) -> bool:
    """Solves with CLARABEL; True if a primal point is available (optimal or almost solved).

    "Almost solved" (cvxpy's optimal_inaccurate, residuals ~1e-8) is accepted because every
    feasibility verdict is re-checked a posteriori with the eigenvalues of the assembled LMIs."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # "Solution may be inaccurate"
        try:
            problem.solve(solver=cp.CLARABEL, **_CLARABEL_OPTS)
        except cp.SolverError:
            return False
    return problem.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)


class _Theorem2Problem:
    """(32)–(33) for a fixed vertex set, compiled once; γ, τ̄, ε are cvxpy parameters. The
    objective is the margin t of Φ̄_i ⪯ t·I (see the module docstring); X, Z̄ ⪰ STRICT_MARGIN·I."""

    def __init__(self, systems: list[System], spec: Spec):
        n, nw = N_STATE, N_DIST
        nz = systems[0].C.shape[0]
        self.systems = systems
        self.spec = spec
        self.X = cp.Variable((n, n), symmetric=True)
        self.Zb = cp.Variable((n, n), symmetric=True)
        self.Y = cp.Variable((1, n))
        self.N1 = cp.Variable((n, n))
        self.N2 = cp.Variable((n, n))
        self.g2 = cp.Parameter(nonneg=True)  # γ²
        self.tau = cp.Parameter(nonneg=True)  # τ̄
        self.te2 = cp.Parameter(nonneg=True)  # τ̄ ε²
        self.t2e = cp.Parameter(nonneg=True)  # 2 τ̄ ε
        self.sqb = cp.Parameter(nonneg=True)  # √β, β = γ² w_max
        self.t = cp.Variable()  # margin: Φ̄_i ⪯ t I, minimised; feasible iff t* ≤ −STRICT_MARGIN
        X, Zb, Y, N1, N2 = self.X, self.Zb, self.Y, self.N1, self.N2
        cons = [X >> STRICT_MARGIN * np.eye(n), Zb >> STRICT_MARGIN * np.eye(n)]
        I_w, I_z = np.eye(nw), np.eye(nz)
        Onw, Onz = np.zeros((n, nw)), np.zeros((n, nz))
        for s in systems:
            A, B, E, C, D = s.A, s.B, s.E, s.C, s.D
            r11 = A @ X + X @ A.T + N1 + N1.T
            r12 = B @ Y - N1 + N2.T
            r15 = self.tau * (X @ A.T)
            r25 = self.tau * (Y.T @ B.T)
            r35 = self.tau * E.T
            phi = cp.bmat(
                [
                    [r11, r12, E, self.tau * N1, r15, X @ C.T],
                    [r12.T, -N2 - N2.T, Onw, self.tau * N2, r25, Y.T @ D.T],
                    [E.T, Onw.T, -self.g2 * I_w, np.zeros((nw, n)), r35, np.zeros((nw, nz))],
                    [
                        self.tau * N1.T,
                        self.tau * N2.T,
                        np.zeros((n, nw)),
                        self.te2 * Zb - self.t2e * X,
                        np.zeros((n, n)),
                        Onz,
                    ],
                    [r15.T, r25.T, r35.T, np.zeros((n, n)), -self.tau * Zb, Onz],
                    [C @ X, D @ Y, np.zeros((nz, nw)), Onz.T, Onz.T, -I_z],
                ]
            )
            size = 4 * n + nw + nz
            cons.append(_sym(phi) << self.t * np.eye(size))
        # (33): input and stroke constraints with β = γ² w_max.
        Cx = systems[0].Cx
        cons.append(
            cp.bmat([[-X, self.sqb * Y.T], [self.sqb * Y, -np.array([[spec.u_max**2]])]]) << 0
        )
        xc = X @ Cx.T
        cons.append(
            cp.bmat([[-X, self.sqb * xc], [self.sqb * xc.T, -np.array([[spec.x_max**2]])]]) << 0
        )
        self.problem = cp.Problem(cp.Minimize(self.t), cons)

    @staticmethod
    def phi_numeric(s: System, X, Zb, Y, N1, N2, gamma, tau, eps, bmat=np.block) -> np.ndarray:
        """Φ̄_i of (32) at numeric γ, τ̄, ε: with numbers for the a-posteriori check, or with
        cvxpy variables and `bmat` = cp.bmat for a problem with γ, τ̄, ε fixed."""
        A, B, E, C, D = s.A, s.B, s.E, s.C, s.D
        n, nw, nz = N_STATE, N_DIST, C.shape[0]
        r11 = A @ X + X @ A.T + N1 + N1.T
        r12 = B @ Y - N1 + N2.T
        r15, r25, r35 = tau * X @ A.T, tau * Y.T @ B.T, tau * E.T
        Z = np.zeros
        return bmat(
            [
                [r11, r12, E, tau * N1, r15, X @ C.T],
                [r12.T, -N2 - N2.T, Z((n, nw)), tau * N2, r25, Y.T @ D.T],
                [E.T, Z((nw, n)), -(gamma**2) * np.eye(nw), Z((nw, n)), r35, Z((nw, nz))],
                [tau * N1.T, tau * N2.T, Z((n, nw)), tau * (eps**2 * Zb - 2 * eps * X), Z((n, n)),
                 Z((n, nz))],
                [r15.T, r25.T, r35.T, Z((n, n)), -tau * Zb, Z((n, nz))],
                [C @ X, D @ Y, Z((nz, nw)), Z((nz, n)), Z((nz, n)), -np.eye(nz)],
            ]
        )  # fmt: skip

    def solve(self, gamma: float, tau_bar: float, eps: float) -> SynthesisResult:
        self.g2.value = gamma**2
        self.tau.value = tau_bar
        self.te2.value = tau_bar * eps**2
        self.t2e.value = 2 * tau_bar * eps
        self.sqb.value = math.sqrt(gamma**2 * self.spec.w_max)
        res = SynthesisResult(False, "", gamma, eps, tau_bar)
        if not _solve(self.problem):
            res.status = self.problem.status or "solver_error"
            return res
        res.status = self.problem.status
        res.margin = float(self.t.value)
        res.solve_time_s = self.problem.solver_stats.solve_time or 0.0
        X, Zb, Y, N1, N2 = (v.value for v in (self.X, self.Zb, self.Y, self.N1, self.N2))
        X, Zb = _sym(X), _sym(Zb)
        # A-posteriori: the returned point must satisfy the strict LMIs in floating point.
        worst = max(
            np.linalg.eigvalsh(_sym(self.phi_numeric(s, X, Zb, Y, N1, N2, gamma, tau_bar, eps)))[-1]
            for s in self.systems
        )
        res.max_eig_phi = float(worst)
        ok = (
            worst < -0.5 * STRICT_MARGIN
            and min(np.linalg.eigvalsh(X)[0], np.linalg.eigvalsh(Zb)[0]) > 0
        )
        beta = gamma**2 * self.spec.w_max
        Ks = Y @ np.linalg.inv(X)
        u_ok = beta * (Ks @ X @ Ks.T).item() <= self.spec.u_max**2 * (1 + 1e-6)
        Cx = self.systems[0].Cx
        x_ok = beta * (Cx @ X @ Cx.T).item() <= self.spec.x_max**2 * (1 + 1e-6)
        res.feasible = bool(ok and u_ok and x_ok)
        if not res.feasible:
            res.status += " (a-posteriori check failed)"
        res.X, res.Zb, res.K_scaled = X, Zb, Ks
        res.K = Ks @ np.diag(1.0 / np.asarray(self.spec.S))
        return res


_PROBLEM_CACHE: dict = {}


def _problem(spec: Spec) -> _Theorem2Problem:
    key = replace(spec, tau_bar=0.0, eps_grid=())  # τ̄ and ε are parameters, not structure
    if key not in _PROBLEM_CACHE:
        systems = [scale(s, spec) for s in vertices(spec)]
        _PROBLEM_CACHE[key] = _Theorem2Problem(systems, spec)
    return _PROBLEM_CACHE[key]


def theorem2_feasible(
    gamma: float, tau_bar: float | None = None, eps: float = 1.0, spec: Spec | None = None
) -> SynthesisResult:
    """Feasibility of (32)–(33) at (γ, τ̄, ε) over the vertices of `spec`; K = Y X⁻¹ (34)."""
    spec = spec or nominal_spec()
    tau_bar = spec.tau_bar if tau_bar is None else tau_bar
    if not tau_bar > 0:
        raise ValueError("tau_bar must be > 0 (the LMI blocks scale with τ̄)")
    return _problem(spec).solve(gamma, tau_bar, eps)


@dataclass
class GammaMinResult:
    gamma_min: float  # smallest feasible γ found (upper end of the final bracket)
    eps: float  # the ε that attains it
    result: SynthesisResult  # the feasible solve at gamma_min
    per_eps: dict  # ε -> γ_min(ε) (inf if infeasible on the whole search range)
    n_solves: int


def _bisect_gamma(test, lo: float, hi: float, rel_tol: float):
    """Smallest feasible γ in (lo, hi], given test(hi) feasible and test(lo) infeasible."""
    best = test(hi)
    n = 1
    while hi - lo > rel_tol * hi:
        mid = math.sqrt(lo * hi) if lo > 0 else hi / 2
        r = test(mid)
        n += 1
        if r.feasible:
            hi, best = mid, r
        else:
            lo = mid
    return hi, best, n


def gamma_min(
    spec: Spec | None = None,
    tau_bar: float | None = None,
    eps_grid=None,
    rel_tol: float = 1e-3,
    gamma_grid=(1.0, 1.25, 1.6, 2.0, 3.0, 5.0, 10.0, 30.0, 100.0),
    exhaustive: bool = False,
) -> GammaMinResult:
    """γ_min of Theorem 2: for each ε, the first feasible γ on `gamma_grid` brackets the minimum,
    which is then bisected to `rel_tol` (relative). Feasibility is not monotone in γ in general
    (β = γ² w_max tightens (33)), hence the coarse grid before the bisection. Unless `exhaustive`,
    an ε whose bracket cannot beat the incumbent is not bisected (per_eps then holds the first
    feasible grid value, an upper bound)."""
    spec = spec or nominal_spec()
    tau_bar = spec.tau_bar if tau_bar is None else tau_bar
    eps_grid = spec.eps_grid if eps_grid is None else eps_grid
    per_eps, best, n_total = {}, None, 0
    for eps in eps_grid:

        def test(g, eps=eps):
            return theorem2_feasible(g, tau_bar, eps, spec)

        lo, found = 0.0, None
        for g in gamma_grid:
            r = test(g)
            n_total += 1
            if r.feasible:
                found = g
                break
            lo = g
        if found is None:
            per_eps[eps] = math.inf
            continue
        if not exhaustive and best is not None and lo >= best.gamma_min:  # cannot win
            per_eps[eps] = found
            continue
        g_eps, r_eps, n = _bisect_gamma(test, max(lo, 1e-3), found, rel_tol)
        n_total += n
        per_eps[eps] = g_eps
        if best is None or g_eps < best.gamma_min:
            best = GammaMinResult(g_eps, eps, r_eps, per_eps, 0)
    if best is None:
        return GammaMinResult(math.inf, math.nan, None, per_eps, n_total)
    best.per_eps, best.n_solves = per_eps, n_total
    return best


# ------------------------------------------------------------------------------------------------
# The second pass of the design (math.md §3.7 step 2): the certified gain nearest a target
# ------------------------------------------------------------------------------------------------
#
# Pass 1 gives γ_min. At the relaxed level γ = (1 + δ)·γ_min the LMIs (32)–(33) have many
# solutions, and each gives a certified gain K̃ = Y X⁻¹. The second pass picks, among them, the one
# nearest a target gain K_t in the metric of the Lyapunov matrix: with K̃_t = K_t S (u = K x =
# K S x̃) the distance is (K̃ − K̃_t) X (K̃ − K̃_t)ᵀ = (Y − K̃_t X) X⁻¹ (Y − K̃_t X)ᵀ, which is ≤ μ iff
#     [ μ            Y − K̃_t X ]
#     [ (Y − K̃_t X)ᵀ     X     ]  ⪰ 0        (Schur complement on X ≻ 0),
# linear in (μ, X, Y). So: minimise μ over (X, Z̄, Y, N̄1, N̄2, μ) subject to that block and to
# (32)–(33) imposed strictly (⪯ −STRICT_MARGIN·I, X, Z̄ ⪰ STRICT_MARGIN·I). γ, τ̄ and ε are
# numbers here, so every block is affine in the variables and the problem is one convex SDP.


def isolation_target_gain(
    spec: Spec, c_sky: float = 1500.0, c_cancel: float = 250.0, k_u_ref: float | None = None
) -> np.ndarray:
    """The isolating target [V/m, V·s/m, V·s²/m, V/m] of the isolation mode, from its physics.

    The actuator force is k̄·u with k̄ = k_u(h0) (eq. 39 at mid-stroke, unless `k_u_ref`).
    * Cancelling c_cancel of the passive relative damping c_s·ẋ takes a force +c_cancel·ẋ:
      K_2 = c_cancel / k̄.
    * Skyhook damping −c_sky·v_abs: the filter state obeys ẋ3 = −k2 ω_c x3 + ρ k1 ω_c a with
      a = ẍ + ẍ_b the absolute acceleration (variant B; variant A has the pole ρ-scaled), so
      above k2 ω_c, x3 ≈ ρ k1 ω_c v_abs and, at ρ = 1, −c_sky·v_abs = −c_sky·x3 / (k1 ω_c):
      K_3 = −c_sky / (k̄ k1 ω_c).
    K_1 = K_4 = 0."""
    k_bar = scissor_force_gain(H0_M) if k_u_ref is None else k_u_ref
    return np.array([0.0, c_cancel / k_bar, -c_sky / (k_bar * spec.k1 * spec.omega_c), 0.0])


def theorem2_target_gain(
    gamma: float, eps: float, K_target, spec: Spec, tau_bar: float | None = None
) -> SynthesisResult:
    """The second pass at (γ, τ̄, ε): min μ s.t. (K̃ − K̃_t) X (K̃ − K̃_t)ᵀ ≤ μ and (32)–(33) strictly
    (see the section comment). `K_target` is physical (unscaled); the result's K too, and its
    `mu` is μ* (scaled units). feasible iff every LMI holds at the returned point by eigenvalues."""
    tau = spec.tau_bar if tau_bar is None else tau_bar
    if not tau > 0:
        raise ValueError("tau_bar must be > 0")
    # The optimum lies on the boundary of the strict LMIs, where CLARABEL's ~1e-9 residuals can
    # cross it: they are imposed with 10× the margin that the a-posteriori check requires.
    n, m = N_STATE, 10 * STRICT_MARGIN
    systems = [scale(s, spec) for s in vertices(spec)]
    Kt = np.asarray(K_target, dtype=float).reshape(1, n) @ np.diag(spec.S)  # K̃_t = K_t S
    X = cp.Variable((n, n), symmetric=True)
    Zb = cp.Variable((n, n), symmetric=True)
    Y, N1, N2 = cp.Variable((1, n)), cp.Variable((n, n)), cp.Variable((n, n))
    mu = cp.Variable((1, 1))
    phi = _Theorem2Problem.phi_numeric
    cons = [X >> m * np.eye(n), Zb >> m * np.eye(n)]
    for s in systems:
        P = _sym(phi(s, X, Zb, Y, N1, N2, gamma, tau, eps, bmat=cp.bmat))
        cons.append(P << -m * np.eye(P.shape[0]))
    # (33) with β = γ² w_max: β K̃ X K̃ᵀ ≤ u_max² and β C̃_x X C̃_xᵀ ≤ x_max², as Schur blocks.
    rb = math.sqrt(gamma**2 * spec.w_max)
    xc = X @ systems[0].Cx.T
    for row, lim in ((Y, spec.u_max), (xc.T, spec.x_max)):
        blk = cp.bmat([[-X, rb * row.T], [rb * row, -np.array([[lim**2]])]])
        cons.append(_sym(blk) << -m * np.eye(n + 1))
    R = Y - Kt @ X
    cons.append(_sym(cp.bmat([[mu, R], [R.T, X]])) >> 0)
    prob = cp.Problem(cp.Minimize(mu[0, 0]), cons)
    res = SynthesisResult(False, "", gamma, eps, tau)
    if not _solve(prob):
        res.status = prob.status or "solver_error"
        return res
    res.status = prob.status
    res.solve_time_s = prob.solver_stats.solve_time or 0.0
    Xv, Zv = _sym(X.value), _sym(Zb.value)
    Yv, N1v, N2v = Y.value, N1.value, N2.value
    res.max_eig_phi = float(
        max(
            np.linalg.eigvalsh(_sym(phi(s, Xv, Zv, Yv, N1v, N2v, gamma, tau, eps)))[-1]
            for s in systems
        )
    )
    Ks = Yv @ np.linalg.inv(Xv)
    beta = gamma**2 * spec.w_max
    Cx = systems[0].Cx
    ok = (
        res.max_eig_phi < -0.5 * STRICT_MARGIN
        and min(np.linalg.eigvalsh(Xv)[0], np.linalg.eigvalsh(Zv)[0]) > 0
        and beta * (Ks @ Xv @ Ks.T).item() <= spec.u_max**2 * (1 + 1e-6)
        and beta * (Cx @ Xv @ Cx.T).item() <= spec.x_max**2 * (1 + 1e-6)
    )
    res.feasible = bool(ok)
    if not ok:
        res.status += " (a-posteriori check failed)"
    res.X, res.Zb, res.K_scaled = Xv, Zv, Ks
    res.K = Ks @ np.diag(1.0 / np.asarray(spec.S))
    res.mu = float(((Ks - Kt) @ Xv @ (Ks - Kt).T).item())
    return res


@dataclass
class DesignResult:
    pass1: GammaMinResult  # γ_min over the ε grid
    gamma: float  # γ of the second pass, (1 + δ)·γ_min
    pass2: SynthesisResult  # the target-gain pass at (γ, ε₂)
    K_target: np.ndarray


def design(
    spec: Spec,
    K_target,
    delta: float = 1.0,
    eps2: float = 1.0,
    eps_grid=None,
    rel_tol: float = 1e-3,
) -> DesignResult:
    """The two-pass design of math.md §3.7: γ_min (gamma_min over `eps_grid`), then
    theorem2_target_gain at γ = (1 + δ)·γ_min and ε = `eps2`."""
    g = gamma_min(spec, eps_grid=eps_grid, rel_tol=rel_tol)
    if not math.isfinite(g.gamma_min):
        raise RuntimeError("pass 1: no feasible γ")
    gamma = (1.0 + delta) * g.gamma_min
    r = theorem2_target_gain(gamma, eps2, K_target, spec)
    return DesignResult(g, gamma, r, np.asarray(K_target, dtype=float).ravel())


# ------------------------------------------------------------------------------------------------
# Theorem 1 (analysis with K fixed), eqs. (15)–(16)
# ------------------------------------------------------------------------------------------------


@dataclass
class AnalysisResult:
    feasible: bool
    status: str
    gamma: float  # the γ tested
    margin: float = math.nan  # t* of min t s.t. Φ_i ⪯ t I
    max_eig_phi: float = math.nan  # max over vertices of λ_max(Φ_i) at the returned point


def _phi1(P, Z, N1, N2, g, Kt, s: System, tau_bar: float, bmat):
    """Φ_i of (15) for the scaled vertex s; `bmat` is cp.bmat (variables) or np.block (numbers)."""
    n, nw = N_STATE, N_DIST
    A, B, E, C, D = s.A, s.B, s.E, s.C, s.D
    nz = C.shape[0]
    Ad = B @ Kt
    Zr = np.zeros
    r12 = P @ Ad - N1 + N2.T
    return bmat(
        [
            [P @ A + A.T @ P + N1 + N1.T, r12, P @ E, tau_bar * N1, tau_bar * A.T @ Z, C.T],
            [r12.T, -N2 - N2.T, Zr((n, nw)), tau_bar * N2, tau_bar * Ad.T @ Z, Kt.T @ D.T],
            [(P @ E).T, Zr((nw, n)), -g * np.eye(nw), Zr((nw, n)), tau_bar * E.T @ Z, Zr((nw, nz))],
            [tau_bar * N1.T, tau_bar * N2.T, Zr((n, nw)), -tau_bar * Z, Zr((n, n)), Zr((n, nz))],
            [tau_bar * Z @ A, tau_bar * Z @ Ad, tau_bar * Z @ E, Zr((n, n)), -tau_bar * Z,
             Zr((n, nz))],
            [C, D @ Kt, Zr((nz, nw)), Zr((nz, n)), Zr((nz, n)), -np.eye(nz)],
        ]
    )  # fmt: skip


def _theorem1(K, spec: Spec, tau_bar: float, gamma: float | None, constraints: bool = True):
    """(15)–(16) with P, Z, N1, N2 free. With γ given: min t s.t. Φ_i ⪯ t I (feasible iff
    t* < 0, re-checked by eigenvalues). With γ None: min g = γ² s.t. Φ_i ⪯ −margin·I."""
    n = N_STATE
    systems = [scale(s, spec) for s in vertices(spec)]
    Kt = np.asarray(K, dtype=float).reshape(1, n) @ np.diag(spec.S)  # K̃ = K S
    P = cp.Variable((n, n), symmetric=True)
    Z = cp.Variable((n, n), symmetric=True)
    N1 = cp.Variable((n, n))
    N2 = cp.Variable((n, n))
    t = cp.Variable()
    g = cp.Variable(nonneg=True) if gamma is None else gamma**2
    cons = [P >> STRICT_MARGIN * np.eye(n), Z >> STRICT_MARGIN * np.eye(n)]
    for s in systems:
        phi = _sym(_phi1(P, Z, N1, N2, g, Kt, s, tau_bar, cp.bmat))
        bound = -STRICT_MARGIN if gamma is None else t
        cons.append(phi << bound * np.eye(phi.shape[0]))
    # (16) ⇔ P ⪰ (β/u_max²) KᵀK and P ⪰ (β/x_max²) C_xᵀC_x (Schur complement, β > 0): linear
    # in (P, β), hence in g = γ² for β = γ² w_max.
    # Without `constraints`, (15) alone: the H∞ certificate whatever the input and stroke limits.
    Cx = systems[0].Cx
    if constraints:
        cons.append(P - (g * spec.w_max / spec.u_max**2) * (Kt.T @ Kt) >> 0)
        cons.append(P - (g * spec.w_max / spec.x_max**2) * (Cx.T @ Cx) >> 0)
    prob = cp.Problem(cp.Minimize(g if gamma is None else t), cons)
    ok = _solve(prob)
    if not ok:
        return prob, None, systems
    vals = [_sym(P.value), _sym(Z.value), N1.value, N2.value]
    gv = float(g.value) if gamma is None else gamma**2
    worst = max(
        np.linalg.eigvalsh(_sym(_phi1(*vals, gv, Kt, s, tau_bar, np.block)))[-1] for s in systems
    )
    beta = gv * spec.w_max
    Pi = np.linalg.inv(vals[0])
    cons_ok = not constraints or (
        beta * (Kt @ Pi @ Kt.T).item() <= spec.u_max**2 * (1 + 1e-6)
        and beta * (Cx @ Pi @ Cx.T).item() <= spec.x_max**2 * (1 + 1e-6)
    )
    pos = np.linalg.eigvalsh(vals[0])[0] > 0 and np.linalg.eigvalsh(vals[1])[0] > 0
    return (
        prob,
        (float(worst), bool(cons_ok and pos), gv, None if gamma is None else t.value),
        systems,
    )


def theorem1_check(
    K,
    gamma: float,
    tau_bar: float | None = None,
    spec: Spec | None = None,
    constraints: bool = True,
) -> AnalysisResult:
    """Theorem 1 at a given γ: feasibility of (15)–(16) for the fixed (unscaled) gain K, over all
    vertices of `spec`, for every time-varying delay τ(t) ∈ [0, τ̄]; (15) alone if not
    `constraints`. The result's margin t* > 0 proves that no certificate exists at this γ."""
    spec = spec or nominal_spec()
    tau_bar = spec.tau_bar if tau_bar is None else tau_bar
    prob, out, _ = _theorem1(K, spec, tau_bar, gamma, constraints)
    if out is None:
        return AnalysisResult(False, prob.status or "solver_error", gamma)
    worst, ok, _, t = out
    return AnalysisResult(bool(ok and worst < 0), prob.status, gamma, float(t), worst)


def theorem1_gamma_min(
    K, tau_bar: float | None = None, spec: Spec | None = None, rel_tol: float = 1e-4
) -> float:
    """Smallest γ certified by Theorem 1 for the fixed gain K; inf if none up to γ = 1e3.

    One SDP minimises g = γ² (the constraints are linear in g, see _theorem1); its optimum sits on
    the boundary of Φ_i ⪯ −margin·I, so the candidate γ(1 + rel_tol) is re-certified by
    theorem1_check. If the solver fails, γ is bisected with theorem1_check instead."""
    spec = spec or nominal_spec()
    tau_bar = spec.tau_bar if tau_bar is None else tau_bar
    _, out, _ = _theorem1(K, spec, tau_bar, None)
    if out is not None and out[2] > 0:
        cand = math.sqrt(out[2]) * (1 + rel_tol)
        if theorem1_check(K, cand, tau_bar, spec).feasible:
            return cand
    hi = next(
        (
            g
            for g in (1.0, 2.0, 5.0, 20.0, 1e2, 1e3)
            if theorem1_check(K, g, tau_bar, spec).feasible
        ),
        None,
    )
    if hi is None:
        return math.inf
    lo = hi / 2 if hi > 1 else 1e-3
    while hi - lo > 1e-3 * hi:
        mid = math.sqrt(lo * hi)
        if theorem1_check(K, mid, tau_bar, spec).feasible:
            hi = mid
        else:
            lo = mid
    return hi


# ------------------------------------------------------------------------------------------------
# A-posteriori checks with the exact delay
# ------------------------------------------------------------------------------------------------


def _cheb(N: int):
    """Chebyshev points x_j = cos(πj/N) and differentiation matrix (Trefethen, Spectral Methods)."""
    x = np.cos(np.pi * np.arange(N + 1) / N)
    c = np.hstack([2.0, np.ones(N - 1), 2.0]) * (-1.0) ** np.arange(N + 1)
    dX = x[:, None] - x[None, :]
    Dm = np.outer(c, 1.0 / c) / (dX + np.eye(N + 1))
    Dm -= np.diag(Dm.sum(axis=1))
    return x, Dm


def delay_spectrum(A0: np.ndarray, A1: np.ndarray, tau: float, N: int = 24) -> np.ndarray:
    """Approximate characteristic roots of ẋ = A0 x(t) + A1 x(t − τ): eigenvalues of the Chebyshev
    collocation of the infinitesimal generator on [−τ, 0] (Breda, Maset, Vermiglio 2005)."""
    n = A0.shape[0]
    if tau == 0:
        return np.linalg.eigvals(A0 + A1)
    _, Dm = _cheb(N)
    Dm = Dm * (2.0 / tau)  # θ = τ (x − 1)/2 maps x ∈ [−1, 1] to θ ∈ [−τ, 0]; node 0 is θ = 0
    M = np.kron(Dm, np.eye(n))
    M[:n, :] = 0.0
    M[:n, :n] = A0
    M[:n, N * n :] = A1  # last node θ_N = −τ
    return np.linalg.eigvals(M)


def rightmost_root(
    A0: np.ndarray, A1: np.ndarray, tau: float, N: int = 24, tol: float = 1e-6
) -> float:
    """Real part of the rightmost characteristic root, checked for convergence (N vs 2N)."""
    r1 = np.max(delay_spectrum(A0, A1, tau, N).real)
    r2 = np.max(delay_spectrum(A0, A1, tau, 2 * N).real)
    if abs(r1 - r2) > tol * max(1.0, abs(r2)):
        r3 = np.max(delay_spectrum(A0, A1, tau, 4 * N).real)
        if abs(r2 - r3) > tol * max(1.0, abs(r3)):
            raise RuntimeError(f"spectral method not converged: {r1}, {r2}, {r3}")
        return float(r3)
    return float(r2)


def closed_loop_response(K, sys: System, tau: float, omega: np.ndarray, W=None) -> np.ndarray:
    """G(jω) = (C + D K e^{−jωτ}) (jωI − A − B K e^{−jωτ})⁻¹ E W, shape (len(ω), n_z, n_w)."""
    K = np.asarray(K, dtype=float).reshape(1, N_STATE)
    EW = sys.E if W is None else sys.E @ np.diag(W)
    lag = np.exp(-1j * omega * tau)[:, None, None]
    Ad = (sys.B @ K)[None]
    M = 1j * omega[:, None, None] * np.eye(N_STATE)[None] - sys.A[None] - lag * Ad
    X = np.linalg.solve(M, np.broadcast_to(EW, (len(omega),) + EW.shape))
    return (sys.C[None] + lag * (sys.D @ K)[None]) @ X


def hinf_sweep(K, sys: System, tau: float, W=None, n: int = 1500) -> tuple[float, float]:
    """Peak σ_max of the closed-loop response with the exact delay and the frequency [rad/s] where
    it occurs: log sweep 1e-2..1e4 rad/s, then a local refinement around the peak."""
    om = np.logspace(-2, 4, n)
    sv = np.linalg.svd(closed_loop_response(K, sys, tau, om, W), compute_uv=False)[:, 0]
    i = int(np.argmax(sv))
    lo, hi = om[max(i - 2, 0)], om[min(i + 2, n - 1)]
    fine = np.linspace(lo, hi, 400)
    svf = np.linalg.svd(closed_loop_response(K, sys, tau, fine, W), compute_uv=False)[:, 0]
    j = int(np.argmax(svf))
    return (float(svf[j]), float(fine[j])) if svf[j] > sv[i] else (float(sv[i]), float(om[i]))


@dataclass
class PosteriorResult:
    stable: bool
    max_real_root: float  # over vertices and delays
    hinf: float  # max over vertices and delays (inf if unstable)
    worst: dict  # parameters and τ of the worst H∞ case


def posterior_check(K, spec: Spec, taus=None, systems=None) -> PosteriorResult:
    """Stability and H∞ (w̃ → z) of the delayed closed loop at every vertex of `spec` (or at
    `systems`) for the constant delays `taus` (default 0, τ̄/4, …, τ̄). Constant delays are a
    special case of Theorem 1's time-varying τ(t) ∈ [0, τ̄], so these are necessary conditions
    for its certificate."""
    taus = np.linspace(0.0, spec.tau_bar, 5) if taus is None else taus
    systems = vertices(spec) if systems is None else systems
    K = np.asarray(K, dtype=float).reshape(1, N_STATE)
    worst_re, worst_h, worst = -math.inf, 0.0, {}
    for s in systems:
        for tau in taus:
            re = rightmost_root(s.A, s.B @ K, float(tau))
            worst_re = max(worst_re, re)
            if re >= 0:
                continue
            h, w = hinf_sweep(K, s, float(tau), spec.W)
            if h > worst_h:
                worst_h, worst = h, dict(s.params, tau=float(tau), omega=w)
    stable = worst_re < 0
    return PosteriorResult(stable, worst_re, worst_h if stable else math.inf, worst)
