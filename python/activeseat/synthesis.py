"""Delay-robust H∞ synthesis and certification (math.md §2–3), on top of ``cpp/synthesis``.

``synthesize(params, spec)`` runs the two-pass design of the C++ ``DesignController`` (γ_min over
the ε grid, then the isolation-oriented second pass), certifies the gain at levels 1 and 2
(Theorem 1) and runs the level-3 a posteriori checks (``check_posterior``) at every vertex of
the full box. ``certify(K, params, spec)`` does the certification part for any gain. The C++ doc
comments (``controller_design.hpp``, ``theorem1.hpp``, ``posterior_check.hpp``) are the reference;
this module only chooses defaults, shows a progress bar and bundles the results.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

from activeseat import _core
from activeseat.params import PlantParams, load_params

DesignSpec = _core.DesignSpec
DesignOptions = _core.DesignOptions
DesignMode = _core.DesignMode
SynthesisStatus = _core.SynthesisStatus


def _plant(params) -> PlantParams:
    return params if isinstance(params, PlantParams) else load_params(params)


def default_spec(params="paper_nominal") -> DesignSpec:
    """The shipped default design spec for ``params``: ``isolation_design_spec`` (variant-B
    acceleration filter with its pole at 0.16 Hz, w_max = 0.01, the level-1 box)."""
    return _core.isolation_design_spec(_plant(params))


@dataclass
class Certification:
    """Certification of one gain, never more than was proven.

    ``level1`` and ``level2`` are Theorem 1 results (``CertificationResult``) over the ρ-robust
    box and the full box; ``posterior`` is the level-3 ``PosteriorCheckResult`` over every vertex
    of the full box (exact-delay stability on a τ grid, exact-delay H∞ against the certified γ at
    the covered vertices, worst-case |u| and |x|). ``levels`` lists the levels reached.
    """

    K: np.ndarray
    level1: object
    level2: object | None
    posterior: object | None

    @property
    def levels(self) -> list[int]:
        out = []
        if self.level1.certified:
            out.append(1)
            if self.level2 is not None and self.level2.certified:
                out.append(2)
        if self.posterior is not None and self.posterior.passed():
            out.append(3)
        return out

    @property
    def gamma(self) -> float:
        """The certified γ of the highest Theorem-1 level reached (NaN if none)."""
        if self.level2 is not None and self.level2.certified and self.level1.certified:
            return self.level2.gamma
        return self.level1.gamma if self.level1.certified else float("nan")

    def summary(self) -> str:
        lines = [f"K = {np.array2string(np.asarray(self.K), precision=5)}"]
        lines.append(
            "level 1 (rho-robust box): "
            + (f"certified, gamma = {self.level1.gamma:.4g}" if self.level1.certified else "no")
        )
        if self.level2 is not None:
            lines.append(
                "level 2 (full box): "
                + (
                    f"certified, gamma = {self.level2.gamma:.4g}"
                    if self.level2.certified
                    else "not reached"
                )
            )
        if self.posterior is not None:
            lines.append(
                "level 3 (frozen vertices): "
                + ("passed" if self.posterior.passed() else "FAILED")
                + f" — {self.posterior.message}"
            )
        return "\n".join(lines)


@dataclass
class Design:
    """Result of ``synthesize``: the C++ ``ControllerDesign`` and the full certification."""

    design: object
    certification: Certification

    @property
    def ok(self) -> bool:
        return bool(self.design.ok)

    @property
    def K(self) -> np.ndarray:
        return np.asarray(self.design.K).ravel()

    @property
    def spec(self) -> DesignSpec:
        return self.design.spec

    def summary(self) -> str:
        d = self.design
        return f"{d.message}\n{self.certification.summary()}\ndesign time {d.total_time_s:.2f} s"


def _gain_vertices(K) -> np.ndarray:
    """``K`` as an (n, 4) array of vertex gains: one row for a constant gain, two rows
    (K at σ = 1, K_stroke at σ = 0) for the scheduled law."""
    K = np.asarray(K, dtype=float)
    K = K.reshape(1, -1) if K.ndim == 1 else K
    if K.ndim != 2 or K.shape[1] != 4 or K.shape[0] not in (1, 2):
        raise ValueError(f"K has shape {K.shape} (must be 4 gains, or 2 x 4 for a scheduled gain)")
    return K


def law_gains(controller) -> np.ndarray:
    """The vertex gains of a runtime law (``AdaptiveWeightedConfig``) as an (n, 4) array: [K]
    for the constant-K law, [K, K_stroke] (σ = 1 and σ = 0) for a scheduled one."""
    gains = [list(controller.K)]
    if controller.gain_schedule != _core.GainSchedule.constant:
        gains.append(list(controller.K_stroke))
    return np.asarray(gains, dtype=float)


def level3_check(K, plant: PlantParams, spec: DesignSpec, level1, level2, tau_grid_points=11):
    """The level-3 a posteriori checks (``check_posterior``) of gain ``K`` at every vertex of the
    full box of ``spec``, against the γ of the highest Theorem-1 level reached (``level1``,
    ``level2``: CertificationResult or None) at the vertices that level covers. A scheduled gain
    (``K`` of shape (2, 4)) is checked frozen on a grid of 9 σ values in [0, 1]
    (``check_posterior_scheduled``)."""
    Kv = _gain_vertices(K)
    opts = _core.PosteriorCheckOptions(tau_grid_points=tau_grid_points)
    if level2 is not None and level2.certified:
        opts.gamma = level2.gamma  # every vertex of the full box is covered
    elif level1.certified:
        opts.gamma = level1.gamma
        opts.certified_spec = _core.rho_robust_box(spec, plant)
    box = _core.full_box(spec, plant)
    if Kv.shape[0] == 1:
        return _core.check_posterior(Kv[0], box, opts)
    return _core.check_posterior_scheduled(list(Kv), box, opts)


def certify(
    K, params="paper_nominal", spec: DesignSpec | None = None, *, full_box=True, posterior=True
) -> Certification:
    """Certify a state-feedback gain: the levels it reaches, never more than was proven.

    Parameters
    ----------
    K : array_like
        The gain in physical units [V/m, V·s/m, V·s²/m, V/m], shape (4,); or (2, 4) for the
        scheduled law's [K, K_stroke].
    params : PlantParams, str or Path, optional
        The plant (a shipped name or a params TOML path).
    spec : DesignSpec, optional
        The weights and boxes (default ``default_spec(params)``).
    full_box : bool, optional
        Also try level 2 (Theorem 1 over the full parameter box).
    posterior : bool, optional
        Also run the level-3 a posteriori checks (exact delay, every vertex).

    Returns
    -------
    Certification
        ``level1``, ``level2``, ``posterior`` and ``levels`` (the levels reached). A failed
        level is a status, not an exception; bad input raises ValueError naming the field.
    """
    plant = _plant(params)
    spec = spec if spec is not None else default_spec(plant)
    Kv = _gain_vertices(K)
    K = Kv[0] if Kv.shape[0] == 1 else Kv
    levels = _core.certify_levels(plant, spec, list(Kv), full_box)
    level2 = levels.level2 if full_box else None
    post = level3_check(K, plant, spec, levels.level1, level2) if posterior else None
    return Certification(K, levels.level1, level2, post)


def synthesize(
    params="paper_nominal",
    spec: DesignSpec | None = None,
    options: DesignOptions | None = None,
    *,
    posterior: bool = True,
    progress: bool = True,
) -> Design:
    """Design the controller for a plant: γ_min, the second pass, certification levels 1–2
    (the C++ ``design_controller``) and the level-3 checks.

    Parameters
    ----------
    params : PlantParams, str or Path, optional
        The plant (a shipped name or a params TOML path).
    spec : DesignSpec, optional
        Weights, boxes and limits (default ``default_spec(params)``).
    options : DesignOptions, optional
        Default ``DesignOptions()``: isolation mode, δ = 1, second-pass ε = 1.
    posterior : bool, optional
        Run the level-3 a posteriori checks.
    progress : bool, optional
        Show a progress bar (``tqdm.auto``).

    Returns
    -------
    Design
        ``ok``, ``K``, the C++ ``design`` and the ``certification``. An infeasible design is
        a status (``Design.ok`` is False), never an exception; invalid input raises
        ``ValueError`` naming the field.
    """
    plant = _plant(params)
    spec = spec if spec is not None else default_spec(plant)
    options = options if options is not None else DesignOptions()
    bar = None
    if progress:
        from tqdm.auto import tqdm

        total = 2 + (options.mode != DesignMode.gamma_optimal) + options.certify_full_box
        bar = tqdm(total=total + int(posterior), desc="synthesis", unit="stage", leave=False)

    def tick(stage: str, done: int, total: int) -> None:
        if bar is not None:
            bar.set_postfix_str(stage)
            bar.update(1)

    try:
        d = _core.design_controller(plant, spec, options, tick if bar is not None else None)
        level2 = d.certification.level2 if options.certify_full_box else None
        post = None
        if posterior and d.ok:
            post = level3_check(
                np.asarray(d.gain_vertices()).reshape(-1, 4),
                plant,
                spec,
                d.certification.level1,
                level2,
            )
            tick("posterior", 0, 0)
    finally:
        if bar is not None:
            bar.close()
    K = np.asarray(d.gain_vertices()).reshape(-1, 4) if d.scheduled else np.asarray(d.K).ravel()
    return Design(d, Certification(K, d.certification.level1, level2, post))


def closed_loop_transmissibility(K, system, f_hz, tau_s: float = 0.0) -> np.ndarray:
    """|T(f)| = |absolute acceleration / base acceleration| of the linear closed loop
    ẋ = A x + B K x(t − τ) + E w of one ``AugmentedSystem`` (e.g. a ``Vertex.system``), with the
    exact constant delay e^{−jωτ} and no actuator lag: the design model's view of isolation."""
    A, B, E = np.asarray(system.A), np.asarray(system.B).reshape(4, 1), np.asarray(system.E)
    K = np.asarray(K, dtype=float).reshape(1, 4)
    out = []
    for f in np.atleast_1d(np.asarray(f_hz, dtype=float)):
        w = 2 * np.pi * f
        d = np.exp(-1j * w * tau_s)
        Acl = A + d * (B @ K)
        x = np.linalg.solve(1j * w * np.eye(4) - Acl, E[:, 0])
        xddot_rel = Acl[1] @ x + E[1, 0]
        out.append(abs(xddot_rel + 1.0))
    return np.asarray(out)


#: State, disturbance and output names of the augmented system (eqs. 10–11, math.md §2.5).
AUGMENTED_STATES = ("deformation", "deformation_rate", "virtual_x3", "virtual_x4")
AUGMENTED_DISTURBANCES = ("platform_acceleration", "lumped_disturbance")


def _control():
    try:
        import control
    except ImportError as exc:  # pragma: no cover - exercised only without the extra
        raise ImportError("this needs python-control: pip install activeseat[control]") from exc
    return control


def augmented_statespace(system):
    """The augmented design plant as a ``control.StateSpace`` with named signals.

    Parameters
    ----------
    system : AugmentedSystem
        ``make_augmented_system(spec, point)`` or a ``Vertex.system``.

    Returns
    -------
    control.StateSpace
        States ``AUGMENTED_STATES``; inputs ``command`` [V] then ``AUGMENTED_DISTURBANCES``
        (ẍ_b [m/s²], f_d [N]); outputs the performance outputs ``z1``, ``z2`` (and ``z_u`` when
        the spec weighs the effort) and the stroke ``deformation`` (C_x). No delay: the
        delay-exact numerics are ``delay_hinf_norm`` and ``closed_loop_transmissibility``.
    """
    control = _control()
    A = np.asarray(system.A)
    B = np.hstack([np.asarray(system.B).reshape(4, 1), np.asarray(system.E)])
    C = np.vstack([np.asarray(system.C), np.asarray(system.C_x).reshape(1, 4)])
    nz = C.shape[0] - 1
    D = np.zeros((nz + 1, 3))
    D[:nz, 0] = np.asarray(system.D).ravel()
    D[:nz, 1:] = np.asarray(system.F).reshape(nz, 2)
    outputs = ["z1", "z2", "z_u"][:nz] + ["deformation"]
    return control.ss(
        A,
        B,
        C,
        D,
        states=list(AUGMENTED_STATES),
        inputs=["command", *AUGMENTED_DISTURBANCES],
        outputs=outputs,
        name="seat_augmented",
    )


def closed_loop_statespace(K, system):
    """The delay-free closed loop u = K x of the augmented plant, with named signals.

    Parameters
    ----------
    K : array_like
        The state-feedback gain, shape (4,) [V/m, V·s/m, V·s²/m, V/m].
    system : AugmentedSystem
        As for :func:`augmented_statespace`.

    Returns
    -------
    control.StateSpace
        Inputs ``AUGMENTED_DISTURBANCES``; outputs the performance outputs, ``deformation``,
        ``command`` [V] and ``seat_acceleration`` (ẍ_s = ẍ_b + ẍ, the absolute acceleration
        [m/s²] whose ratio to ẍ_b is the transmissibility).
    """
    control = _control()
    plant = augmented_statespace(system)
    K = np.asarray(K, dtype=float).reshape(1, 4)
    A = plant.A + plant.B[:, :1] @ K
    Bw = plant.B[:, 1:]
    C = np.vstack([plant.C + plant.D[:, :1] @ K, K, A[1:2, :]])
    D = np.vstack([plant.D[:, 1:], np.zeros((1, 2)), Bw[1:2, :] + np.array([[1.0, 0.0]])])
    return control.ss(
        A,
        Bw,
        C,
        D,
        states=list(AUGMENTED_STATES),
        inputs=list(AUGMENTED_DISTURBANCES),
        outputs=[*plant.output_labels, "command", "seat_acceleration"],
        name="seat_closed_loop",
    )


def friction_compensation_V(params, f_c_N: float | None = None) -> float:
    """Amplitude f̂_c/k_u(h0) [V] of the runtime's Coulomb-friction feed-forward for ``params``
    (``f_c_N`` defaults to the plant's ``friction.f_c_N``; 0 disables it). The feed-forward is
    outside the LMI certificate (see ``AdaptiveWeightedConfig.friction_compensation_V``)."""
    plant = _plant(params)
    f_c = plant.friction.f_c_N if f_c_N is None else float(f_c_N)
    if not np.isfinite(f_c) or f_c < 0:
        raise ValueError(f"f_c_N = {f_c} (must be finite and >= 0)")
    return f_c / nominal_force_gain(plant)


def nominal_force_gain(params) -> float:
    """k_u(h0), the scissor's force gain at the equilibrium height [N/V] (eq. 39): the gain that
    turns a force [N] into the command [V] of the runtime's feed-forward and baselines."""
    plant = _plant(params)
    return _core.Scissor(plant.scissor).force_gain(plant.scissor.h0_m)


def controller_file(
    design: Design,
    params="paper_nominal",
    *,
    sample_time_s: float = 0.002,
    friction_compensation_N: float | None = None,
    note: str = "",
):
    """The ``ControllerFile`` of a ``synthesize`` result: gain, weights, limits, design spec and
    certificate (level 3 from the design's posterior check), with the friction feed-forward set
    from ``friction_compensation_N`` (default: the plant's f_c) and ``params`` recorded as the
    plant. Raises ValueError if no gain was synthesised."""
    post = design.certification.posterior
    f = _core.make_controller_file(design.design, sample_time_s, post)
    f.controller.friction_compensation_V = friction_compensation_V(params, friction_compensation_N)
    f.provenance.params_file = params if isinstance(params, str) else getattr(params, "name", "")
    f.provenance.note = note
    return f


def fixed_weight_spec(spec: DesignSpec) -> DesignSpec:
    """``spec`` with ρ ≡ 1 (a_ρ = 1): the fixed-weight design of the same synthesis, the baseline
    that shows what the deformation-dependent weight buys."""
    fixed = copy.deepcopy(spec)
    fixed.a_rho = 1.0
    return fixed
