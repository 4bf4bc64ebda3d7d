"""python-control views of the design (issue 15): the augmented plant and the closed loop as
named ``control.StateSpace`` systems, checked against the design model of the plant module and
against the hand-solved closed-loop transmissibility."""

from __future__ import annotations

import control
import numpy as np
import pytest

import activeseat as aseat
from activeseat import _core, synthesis
from activeseat.params import data_dir


@pytest.fixture(scope="module")
def setup():
    params = aseat.load_params("paper_nominal")
    spec = synthesis.default_spec(params)
    model = aseat.linear_design_model(params)
    m = params.driver_seat.m_d_kg + params.driver_seat.m_s_kg
    point = _core.ParameterPoint(
        rho=1.0,
        m_kg=m,
        k_s_N_per_m=params.suspension.k_s_N_per_m,
        c_s_N_s_per_m=params.suspension.c_s_N_s_per_m,
        k_u_N_per_V=float(np.asarray(model.B).ravel()[1]) * m,
    )
    return params, model, _core.make_augmented_system(spec, point)


def test_augmented_plant_contains_the_design_model(setup):
    params, model, system = setup
    g = synthesis.augmented_statespace(system)
    assert g.state_labels == list(synthesis.AUGMENTED_STATES)
    assert g.input_labels == ["command", "platform_acceleration", "lumped_disturbance"]
    assert g.output_labels[-1] == "deformation"
    # The (x, ẋ) block is the plant module's design model, eq. (2): same A, B and E.
    design = aseat.to_statespace(params)
    np.testing.assert_allclose(g.A[:2, :2], design.A, rtol=1e-12)
    np.testing.assert_allclose(g.B[:2, :], design.B, rtol=1e-12)
    assert np.all(g.A[:2, 2:] == 0.0)  # the virtual states do not act on the plant


def test_closed_loop_matches_the_hand_solved_transmissibility(setup):
    _params, _model, system = setup
    shipped = data_dir() / "controllers" / "default.toml"  # the shipped constant-K design
    K = np.asarray(_core.load_controller_file(shipped).controller.K, dtype=float).ravel()
    cl = synthesis.closed_loop_statespace(K, system)
    assert cl.input_labels == ["platform_acceleration", "lumped_disturbance"]
    assert cl.output_labels[-2:] == ["command", "seat_acceleration"]
    assert np.all(np.linalg.eigvals(cl.A).real < 0)
    f = np.array([0.5, 1.0, 2.5, 3.0, 8.0])
    sub = cl[cl.output_labels.index("seat_acceleration"), 0]
    via_control = np.abs(sub(2j * np.pi * f)).ravel()
    by_hand = synthesis.closed_loop_transmissibility(K, system, f, tau_s=0.0)
    np.testing.assert_allclose(via_control, by_hand, rtol=1e-10)
    # At DC the seat moves with the platform: absolute acceleration ratio 1.
    assert abs(abs(sub(1e-6j)) - 1.0) < 1e-6
    # The command output is u = K x: its response equals K times the state response.
    t = np.linspace(0.0, 2.0, 401)
    w = np.vstack([np.sin(2 * np.pi * 2.5 * t), np.zeros_like(t)])
    r = control.forced_response(cl, t, w, return_x=True)
    u = r.outputs[cl.output_labels.index("command")]
    np.testing.assert_allclose(u, K @ r.states, rtol=1e-9, atol=1e-12)
