"""The axis vocabulary of a campaign: what each axis means and what its values build.

``NUMERIC_AXES`` and ``CATEGORICAL_AXES`` name the axes a study may use (SI units in the numeric
names); :func:`make_excitation`, :func:`make_controller` and the cached plant and controller-file
loaders turn an axis value (``"EM5"``, ``"skyhook"``, ``"paper_nominal"``, a file path) into the
excitation, controller factory or parameter set a run is simulated with. The study validation
(study.py) and the run set-up (runs.py) both build on this module.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path

from activeseat import _core, excitation
from activeseat.params import PlantParams, load_params

#: Numeric axes and what they set (SI units in the names).
NUMERIC_AXES = {
    "m_d_kg": "driver mass m_d",
    "k_s_N_per_m": "suspension stiffness k_s (through the scissor spring)",
    "c_s_N_s_per_m": "suspension damping c_s (through the Bouc–Wen c_h)",
    "f_c_N": "Coulomb friction f_c",
    "bw_alpha_N_per_m": "Bouc–Wen α",
    "bw_beta_per_m": "Bouc–Wen β",
    "bw_gamma_per_m": "Bouc–Wen γ",
    "delay_s": "constant actuation delay τ",
    "displacement_noise_m": "σ of the laser displacement sensors seen by the controller",
    "acceleration_noise_m_per_s2": "σ of the accelerometers seen by the controller",
    "seed": "random seed of the excitation record",
}
#: Categorical axes.
CATEGORICAL_AXES = {
    "excitation": excitation.SPEC_GRAMMAR,
    "controller": '"passive", "default" (data/controllers/default.toml), "skyhook", or a '
    "controller file path",
    "plant": 'a shipped parameter set ("paper_nominal", "paper_perturbed", "passive_seat": the '
    "conventional seat with its damper and no actuator) or a params TOML path; replaces "
    "study.plant, and the numeric plant axes scale it",
}


@lru_cache(maxsize=64)
def make_excitation(name: str, duration_s: float, seed: int):
    """The platform motion named ``name`` (see CATEGORICAL_AXES["excitation"]). Cached per
    (name, duration, seed): the excitations are immutable, so the runs of a batch that share one
    (every controller and plant of a paired study) share its record instead of regenerating it
    (or re-reading a replayed log)."""
    return excitation.from_spec(name, duration_s=duration_s, seed=seed)


@lru_cache(maxsize=32)
def _controller_file(name: str):
    if name in ("default", "skyhook"):
        from activeseat.params import data_dir

        path = data_dir() / "controllers" / "default.toml"
    else:
        path = Path(name)
        if not path.is_file():
            raise ValueError(
                f"controller '{name}' is not passive, default, skyhook or an existing file"
            )
    return _core.load_controller_file(str(path))


def make_controller(name: str, plant: PlantParams | None = None) -> Callable[[], object] | None:
    """A factory of fresh controllers for ``name`` (None for passive)."""
    from activeseat.reproduce.controllers import skyhook_params

    if name == "passive":
        return None
    f = _controller_file(name)
    if name == "skyhook":
        p = skyhook_params(f, plant if plant is not None else load_params("paper_nominal"))
        return lambda: _core.DeformationFeedbackController(p)
    cfg = f.controller
    return lambda: _core.AdaptiveWeightedController(cfg)


@lru_cache(maxsize=16)
def _base_params(name: str) -> PlantParams:
    return load_params(name)


def _u_max(controller: str) -> float:
    return math.inf if controller == "passive" else _controller_file(controller).controller.u_max_V
