"""The seat plant: nonlinear model, scissor mechanism and the 1-DOF design model (eq. 2)."""

from __future__ import annotations

from activeseat import _core
from activeseat.params import PlantParams

SeatPlant = _core.SeatPlant
Scissor = _core.Scissor
LinearDesignModel = _core.LinearDesignModel
bouc_wen_bound = _core.bouc_wen_bound

#: Named signals of the design model (python-control vocabulary).
DESIGN_STATES = ("deformation", "deformation_rate")
DESIGN_INPUTS = ("command", "platform_acceleration", "lumped_disturbance")
DESIGN_OUTPUTS = ("deformation", "seat_acceleration")


def linear_design_model(params: PlantParams) -> LinearDesignModel:
    """The 1-DOF design model of eq. (2) with k_u = k_u(h0) (C++ doc: LinearDesignModel)."""
    return _core.make_linear_design_model(params)


def to_statespace(model: LinearDesignModel | PlantParams):
    """The design model as a ``control.StateSpace`` with named states, inputs and outputs.

    Inputs are [u, ẍ_b, f_d]; outputs [x, ẍ_s]. Requires python-control
    (``pip install activeseat[control]``).
    """
    try:
        import control
    except ImportError as exc:  # pragma: no cover - exercised only without the extra
        raise ImportError("to_statespace needs python-control: pip install control") from exc
    import numpy as np

    if isinstance(model, PlantParams):
        model = linear_design_model(model)
    B = np.hstack([model.B.reshape(2, 1), model.E])
    D = np.hstack([model.D_u.reshape(2, 1), model.D_w])
    return control.ss(
        model.A,
        B,
        model.C,
        D,
        states=list(DESIGN_STATES),
        inputs=list(DESIGN_INPUTS),
        outputs=list(DESIGN_OUTPUTS),
        name="seat_design_model",
    )
