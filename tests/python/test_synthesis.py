"""activeseat.synthesize / certify and the C++ Theorem 1–2 bindings, cross-checked against the
independent cvxpy/CLARABEL formulation in lmi_reference.py (a second solver and a second
implementation of the same LMIs), as issue 3 asks: γ_min within 1 %, and each side's gain passes
the other side's Theorem 1."""

from __future__ import annotations

import math

import lmi_reference as ref
import numpy as np
import pytest

import activeseat as asx
from activeseat import _core


@pytest.fixture(scope="module")
def plant():
    return asx.load_params("paper_nominal")


@pytest.fixture(scope="module")
def nominal(plant):
    spec = _core.nominal_design_spec(plant)
    spec.epsilon_grid = [1.0]
    return spec


@pytest.fixture(scope="module")
def cxx_gamma_min(plant, nominal):
    return _core.minimize_gamma(plant, nominal, 1e-3)


@pytest.fixture(scope="module")
def ref_gamma_min():
    return ref.gamma_min(ref.nominal_spec(), eps_grid=[1.0])


def test_gamma_min_agrees_with_cvxpy_within_one_percent(cxx_gamma_min, ref_gamma_min):
    assert cxx_gamma_min.feasible, cxx_gamma_min.message
    assert cxx_gamma_min.status == asx.synthesis.SynthesisStatus.feasible
    assert cxx_gamma_min.gamma == pytest.approx(ref_gamma_min.gamma_min, rel=0.01)


def test_each_sides_gain_passes_the_other_sides_theorem1(plant, nominal, cxx_gamma_min):
    gamma = 1.2 * cxx_gamma_min.gamma
    cxx = _core.solve_theorem2(plant, nominal, gamma, 1.0)
    assert cxx.feasible, cxx.message
    cvx = ref.theorem2_feasible(gamma, eps=1.0, spec=ref.nominal_spec())
    assert cvx.feasible, cvx.status
    # C++ gain through the cvxpy Theorem 1, cvxpy gain through the C++ Theorem 1.
    assert ref.theorem1_check(np.asarray(cxx.K).ravel(), gamma, spec=ref.nominal_spec()).feasible
    c1 = _core.check_theorem1(nominal, np.asarray(cvx.K).ravel(), gamma)
    assert c1.certified, c1.message


def test_certify_rejects_a_destabilising_gain(plant):
    cert = asx.certify([0.0, 60.0, 0.0, 0.0], plant, full_box=False)
    assert not cert.level1.certified
    assert cert.level1.status == asx.synthesis.SynthesisStatus.infeasible
    assert cert.posterior is not None and not cert.posterior.passed()
    assert cert.levels == []
    assert math.isnan(cert.gamma)


@pytest.fixture(scope="module")
def default_design(plant):
    return asx.synthesize(plant, progress=False)


def test_default_design_is_certified_at_levels_1_and_3(default_design):
    d = default_design
    assert d.ok, d.design.message
    levels = d.certification.levels
    assert 1 in levels and 3 in levels, d.summary()
    # Level 2 must not be claimed: the cvxpy reference's Theorem 1 finds no certificate over the
    # full box (rho in [0.1, 1]) for the shipped gain, even without the constraints, at any gamma
    # (live: test_reference_design.py::test_reference_finds_no_level2_certificate_...).
    assert 2 not in levels, d.summary()
    post = d.certification.posterior
    assert post.all_stable and post.hinf_within_gamma and post.within_limits
    assert d.certification.gamma == pytest.approx(d.certification.level1.gamma)


def test_cvxpy_certifies_the_default_gain_on_the_level1_box(default_design):
    d = default_design
    s = d.spec
    rspec = ref.nominal_spec(
        variant="B",
        k1=s.k1,
        k2=s.k2,
        w_max=s.w_max,
        k_u=(s.k_u_N_per_V.min, s.k_u_N_per_V.max),
    )
    gamma = d.certification.level1.gamma * 1.01
    assert ref.theorem1_check(d.K, gamma, spec=rspec).feasible


@pytest.mark.parametrize(
    ("field", "value"),
    [("a_rho", 0.0), ("tau_bar_s", -0.01), ("w_max", math.nan), ("omega_c_rad_per_s", -1.0)],
)
def test_malformed_spec_raises_value_error_naming_the_field(plant, field, value):
    spec = asx.synthesis.default_spec(plant)
    setattr(spec, field, value)
    with pytest.raises(ValueError, match=field):
        asx.synthesize(plant, spec, progress=False)


def test_empty_box_raises_value_error_naming_the_interval(plant):
    spec = asx.synthesis.default_spec(plant)
    spec.m_d_kg = _core.Interval(min=70.0, max=60.0)
    with pytest.raises(ValueError, match="m_d_kg"):
        asx.synthesize(plant, spec, progress=False)
    with pytest.raises(ValueError, match="m_d_kg"):
        _core.certify_gain(spec, [0.0, 0.0, 0.0, 0.0])


def test_tau_bar_max_brackets_the_cvxpy_feasibility_boundary(plant, nominal):
    r = _core.maximize_tau_bar(plant, nominal, 2.0, 1e-2)
    assert r.feasible, r.message
    tau = r.tau_bar
    assert 1e-3 < tau < 1.0
    # The independent formulation: feasible just below tau_max, infeasible clearly above it.
    assert ref.theorem2_feasible(2.0, tau_bar=0.98 * tau, eps=1.0, spec=ref.nominal_spec()).feasible
    assert not ref.theorem2_feasible(
        2.0, tau_bar=1.05 * tau, eps=1.0, spec=ref.nominal_spec()
    ).feasible


def test_shipped_default_controller_matches_a_fresh_synthesis(plant, default_design):
    """data/controllers/default.toml is what synthesis gives today (same gain, spec, limits and
    friction feed-forward), and the independent cvxpy Theorem 1 confirms its level-1 γ on the
    file's own spec and gain."""
    from activeseat.params import data_dir

    shipped = _core.load_controller_file(str(data_dir() / "controllers" / "default.toml"))
    fresh = asx.synthesis.controller_file(default_design, plant)
    np.testing.assert_allclose(list(shipped.controller.K), list(fresh.controller.K), rtol=1e-6)
    for name in ("u_max_V", "friction_compensation_V", "a_rho", "b_rho_m", "k1", "k2"):
        assert getattr(shipped.controller, name) == pytest.approx(
            getattr(fresh.controller, name), rel=1e-12
        ), name

    def spec_text(f):
        return _core.controller_file_to_toml(f).split("[design_spec]")[1].split("[design]")[0]

    assert spec_text(shipped) == spec_text(fresh)
    assert shipped.certificate.highest_level == 1
    assert shipped.certificate.level3.status == "passed"
    lv1 = shipped.certificate.level1
    assert fresh.certificate.level1.gamma == pytest.approx(lv1.gamma, rel=1e-2)
    s = shipped.design_spec
    rspec = ref.nominal_spec(
        variant="B", k1=s.k1, k2=s.k2, w_max=s.w_max, k_u=(s.k_u_N_per_V.min, s.k_u_N_per_V.max)
    )
    assert ref.theorem1_check(
        np.asarray(shipped.controller.K), lv1.gamma * 1.01, spec=rspec
    ).feasible


# ---- The Eigen interior-point backend (SdpOptions.backend = ipm), issue 17 --------------------


def _phi_margin(r):
    return min(m.margin for m in r.margins if m.name.startswith("phi"))


def test_ipm_backend_agrees_with_dsdp_and_cvxpy_on_the_nominal_problem(
    plant, nominal, ref_gamma_min
):
    dsdp = _core.SdpOptions(backend=_core.SdpBackend.dsdp)
    ipm = _core.SdpOptions(backend=_core.SdpBackend.ipm)
    assert _core.SdpOptions().backend == _core.SdpBackend.dsdp  # DSDP stays the default
    # The γ bound (one SDP optimum): both backends to 1e-4, and it bounds cvxpy's γ_min from below.
    bd = _core.theorem2_gamma_bound(plant, nominal, 1.0, dsdp)
    bi = _core.theorem2_gamma_bound(plant, nominal, 1.0, ipm)
    assert bd.feasible, bd.message
    assert bi.feasible, bi.message
    assert bi.gamma == pytest.approx(bd.gamma, rel=1e-4)
    assert bi.gamma == pytest.approx(ref_gamma_min.gamma_min, rel=0.01)
    # The margin problem at γ = 1.2·γ_min: same verified margin; the IPM's gain passes cvxpy's
    # Theorem 1.
    gamma = 1.2 * ref_gamma_min.gamma_min
    md = _core.solve_theorem2(plant, nominal, gamma, 1.0, dsdp)
    mi = _core.solve_theorem2(plant, nominal, gamma, 1.0, ipm)
    assert md.feasible, md.message
    assert mi.feasible, mi.message
    assert _phi_margin(mi) == pytest.approx(_phi_margin(md), rel=1e-4)
    assert ref.theorem1_check(np.asarray(mi.K).ravel(), gamma, spec=ref.nominal_spec()).feasible
    # A raw SDP through the bound IpmSolver: max t s.t. A − t·I ⪰ 0 is λ_min(A).
    a = np.array([[2.0, 1.0], [1.0, 3.0]])
    p = _core.SdpProblem(1)
    b = p.add_block(2, "shift")
    p.add_constant(b, a)
    p.add_coefficient(b, 0, -np.eye(2))
    p.set_objective(np.array([-1.0]))
    s = _core.IpmSolver().solve(p)
    assert s.status == _core.SdpStatus.solved, s.message
    assert s.y[0] == pytest.approx(np.linalg.eigvalsh(a)[0], abs=1e-7)
