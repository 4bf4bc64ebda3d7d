"""The shipped default gain, designed again end to end by the independent cvxpy reference.

data/controllers/default.toml was made by the C++ design (tools/make_default_controller.py
--spec isolation --mode isolation): pass 1 γ_min over the ε grid, pass 2 the X-weighted
target-gain pass at γ = (1 + δ)·γ_min, ε = 1, then Theorem 1 certification. Here
lmi_reference.py (numpy + cvxpy/CLARABEL, no C++) runs the same two passes from the math,
on a spec and a target written out from their documented meaning (not read from the file or the
library), and its gain and certified γ are compared with the shipped file and with a live C++
design. These replace the golden numbers of an earlier study that was not in the repository.

Tolerance: 1 %, the standard issue 19 sets for agreement with the reference (two solvers, DSDP
and CLARABEL, at relative accuracies ~1e-6 and ~1e-9, and two γ_min bisections to rel 1e-3; the
measured differences are 0.01–0.3 %, see the asserts). For the gain, entries 1–3 are compared
relative to themselves. K_4 multiplies x4, the low-passed relative displacement (ẋ4 = k3 ω_c x −
k4 ω_c x4, so x4 → x below k4 ω_c): it acts on the same signal as K_1 and is compared on the
scale of |K_1| (it is 1e-3 of K_1 in both designs).

Run as a script to print the regression constants of tests/cpp/test_controller_design.cpp:
    PYTHONPATH=tests/python .venv/bin/python tests/python/test_reference_design.py
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import lmi_reference as ref
import numpy as np
import pytest

REL = 0.01  # issue 19's agreement standard for the reference
SHIPPED = Path(__file__).resolve().parents[2] / "data" / "controllers" / "default.toml"

# The isolation design data, from their documentation (design_spec.hpp IsolationDesignSpec and
# DesignOptions defaults; math.md §5): variant B filter with k1 = k2 = 0.02, w_max = 0.01, the
# level-1 box ρ ∈ [a_ρ, 1] = [0.1, 1] and k_u ∈ [k_u(h0 + x_max), k_u(h0 − x_max)] (eq. 39), the
# rest nominal (m_d = 65 kg, k_s = 4500 N/m, c_s = 426 N·s/m); δ = 1, second-pass ε = 1,
# c_sky = 1500 N·s/m, c_cancel = 250 N·s/m; ε grid logspace(−2, 2, 9).
K1, K2, W_MAX, DELTA, EPS2 = 0.02, 0.02, 0.01, 1.0, 1.0
C_SKY, C_CANCEL = 1500.0, 250.0


def isolation_spec(**kw) -> ref.Spec:
    k_u = (
        ref.scissor_force_gain(ref.H0_M - ref.X_MAX_M),
        ref.scissor_force_gain(ref.H0_M + ref.X_MAX_M),
    )
    base = dict(variant="B", k1=K1, k2=K2, w_max=W_MAX, k_u=tuple(sorted(k_u)))
    return ref.nominal_spec(**{**base, **kw})


@pytest.fixture(scope="module")
def shipped():
    with SHIPPED.open("rb") as f:
        return tomllib.load(f)


@pytest.fixture(scope="module")
def spec():
    return isolation_spec()


@pytest.fixture(scope="module")
def reference(spec):
    """The reference's two-pass design (about 15 s: ~90 CLARABEL solves in pass 1)."""
    d = ref.design(spec, ref.isolation_target_gain(spec, C_SKY, C_CANCEL), DELTA, EPS2)
    assert d.pass2.feasible, d.pass2.status
    return d


@pytest.fixture(scope="module")
def live():
    """The C++ design now, as the shipped file's provenance command runs it (level 2 skipped)."""
    import activeseat as asx
    from activeseat import _core

    plant = asx.load_params("paper_nominal")
    options = _core.DesignOptions()
    options.certify_full_box = False
    d = _core.design_controller(plant, _core.isolation_design_spec(plant), options)
    assert d.ok, d.message
    return d


def assert_gain_close(K, K_ref, what):
    K, K_ref = np.ravel(K), np.ravel(K_ref)
    for i in range(3):
        assert K[i] == pytest.approx(K_ref[i], rel=REL), f"{what}: K[{i}] = {K[i]} vs {K_ref[i]}"
    assert abs(K[3] - K_ref[3]) <= REL * abs(K_ref[0]), f"{what}: K[3] = {K[3]} vs {K_ref[3]}"


def test_the_shipped_file_was_designed_on_the_documented_spec_and_target(shipped, spec):
    """The comparison is only meaningful if the file's design data are the documented ones."""
    ds, opt = shipped["design_spec"], shipped["design"]["options"]
    assert (ds["filter_variant"], ds["k1"], ds["k2"], ds["w_max"]) == ("B", K1, K2, W_MAX)
    assert ds["tau_bar_s"] == spec.tau_bar and ds["x_max_m"] == spec.x_max
    assert ds["state_scaling"] == list(spec.S) and ds["disturbance_scaling"] == list(spec.W)
    np.testing.assert_allclose(ds["epsilon_grid"], spec.eps_grid, rtol=1e-12)
    for key, iv in (("m_d_kg", spec.m_d), ("k_s_N_per_m", spec.k_s), ("c_s_N_s_per_m", spec.c_s)):
        assert (ds[key]["min"], ds[key]["max"]) == iv, key
    np.testing.assert_allclose([ds["k_u_N_per_V"]["min"], ds["k_u_N_per_V"]["max"]], spec.k_u)
    assert (opt["mode"], opt["delta"], opt["second_pass_epsilon"]) == ("isolation", DELTA, EPS2)
    assert (opt["skyhook_N_s_per_m"], opt["damping_cancellation_N_s_per_m"]) == (C_SKY, C_CANCEL)
    # The target from its physics (lmi_reference.isolation_target_gain): K_t = [0, 250/k̄,
    # −1500/(k̄·0.02·ω_c), 0] with k̄ = k_u(0.15 m) = 40.99 N/V, i.e. [0, 6.099, −36.40, 0].
    Kt = ref.isolation_target_gain(spec, C_SKY, C_CANCEL)
    np.testing.assert_allclose(Kt, [0.0, 6.0988, -36.400, 0.0], atol=5e-4)
    np.testing.assert_allclose(shipped["design"]["target_gain"], Kt, rtol=1e-9)


def test_reference_gamma_min_matches_the_shipped_and_live_designs(reference, shipped, live):
    # Measured: reference 1.00087 (ε = 0.0316; ε ∈ [0.03, 3] tie within the bisection width),
    # C++ 1.00064 (ε = 0.316): 0.02 %.
    g = reference.pass1.gamma_min
    assert g == pytest.approx(shipped["design"]["gamma_min"], rel=REL)
    assert g == pytest.approx(live.gamma_min.gamma, rel=REL)
    assert g > 1.0  # the DC bound: the acceleration channel passes ẍ_b with gain 1
    assert reference.gamma == pytest.approx(shipped["design"]["second_pass_gamma"], rel=REL)


def test_reference_second_pass_reproduces_the_shipped_gain(reference, shipped, live):
    # Measured: reference K = [0.63662, 5.25934, −35.4493, −0.00022], shipped K = [0.63491,
    # 5.26298, −35.4530, −0.00085]: 0.27 %, 0.07 %, 0.01 %, and |ΔK_4| = 1e-3·|K_1|.
    K_ref = reference.pass2.K
    assert_gain_close(shipped["controller"]["K"], K_ref, "shipped vs reference")
    assert_gain_close(list(live.K), K_ref, "live C++ vs reference")
    # The shipped file is what the C++ design still produces (DSDP is deterministic; 1e-6 allows
    # for a different BLAS).
    np.testing.assert_allclose(list(live.K), shipped["controller"]["K"], rtol=1e-6, atol=1e-9)
    # Not the target and not the γ-optimal gain: the pass moves K towards K_t, but the LMIs keep
    # it off (μ > 0); the isolating entries have the target's signs.
    Kt = reference.K_target
    assert reference.pass2.mu > 1e-3
    assert np.sign(K_ref[0, 1]) == np.sign(Kt[1]) and np.sign(K_ref[0, 2]) == np.sign(Kt[2])


def test_reference_theorem1_certifies_the_shipped_gamma(shipped, spec, live):
    """Level 1 (Theorem 1 over the ρ / k_u box, 4 vertices) by the reference, for the shipped K."""
    K = shipped["controller"]["K"]
    g_ref = ref.theorem1_gamma_min(K, spec=spec)
    # Measured: reference 1.28809, shipped 1.2873, 0.06 %.
    assert g_ref == pytest.approx(shipped["certificate"]["level1"]["gamma"], rel=REL)
    assert g_ref == pytest.approx(live.certification.level1.gamma, rel=REL)
    assert ref.theorem1_check(K, g_ref, spec=spec).feasible
    assert not ref.theorem1_check(K, 0.98 * g_ref, spec=spec).feasible


def test_reference_finds_no_level2_certificate_for_the_shipped_gain(shipped):
    """Level 2 (the 32-vertex box) is "not reached" in the shipped file. The reference agrees on
    the strongest form: (15) alone, without the limits (16), has no solution even at γ = 1e4, and
    the margin t* = min λ_max(Φ_i) is the same at 1e3 and 1e4 (about 0.011, measured), far above
    CLARABEL's 1e-9 residuals, so the obstruction does not depend on γ."""
    full = ref.full_box_spec(variant="B", k1=K1, k2=K2, w_max=W_MAX)
    K = shipped["controller"]["K"]
    margins = []
    for gamma in (1e3, 1e4):
        a = ref.theorem1_check(K, gamma, spec=full, constraints=False)
        assert not a.feasible, a
        margins.append(a.margin)
    assert min(margins) > 1e-3
    assert shipped["certificate"]["highest_level"] == 1
    assert shipped["certificate"]["level2"]["status"] != "feasible"


if __name__ == "__main__":
    # The regression constants of tests/cpp/test_controller_design.cpp (ε grid {0.3, 1, 3}).
    s = isolation_spec()
    d = ref.design(s, ref.isolation_target_gain(s, C_SKY, C_CANCEL), DELTA, EPS2, (0.3, 1.0, 3.0))
    K = d.pass2.K.ravel()
    g1 = ref.theorem1_gamma_min(K, spec=s)
    print(f"gamma_min = {d.pass1.gamma_min:.6g} (eps = {d.pass1.eps:g}), K = {K.tolist()}")
    print(f"level 1 gamma = {g1:.6g}; feasible {d.pass2.feasible}, mu = {d.pass2.mu:.6g}")
    assert math.isfinite(g1)
