"""Plant parameter sets: the shipped TOML files and user files (parsed by the C++ loader)."""

from __future__ import annotations

import copy
import errno
from pathlib import Path

from activeseat import _core

PlantParams = _core.PlantParams
DriverSeatParams = _core.DriverSeatParams
SuspensionParams = _core.SuspensionParams
ScissorParams = _core.ScissorParams
FrictionParams = _core.FrictionParams
BoucWenParams = _core.BoucWenParams
EndStopParams = _core.EndStopParams
ActuatorParams = _core.ActuatorParams
ElasticModel = _core.ElasticModel
FrictionModel = _core.FrictionModel
ActuatorGainModel = _core.ActuatorGainModel
validate_plant_params = _core.validate_plant_params
parse_plant_params = _core.parse_plant_params
passive_damper_baseline = _core.passive_damper_baseline

#: Parameter sets shipped in data/params (math.md §5 and the conventional passive seat).
SHIPPED = ("paper_nominal", "paper_perturbed", "passive_seat")


def data_dir() -> Path:
    """The folder holding the shipped data (``params/``): installed copy first, then the repo."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "data", here.parent.parent / "data"):
        if (candidate / "params").is_dir():
            return candidate
    raise FileNotFoundError("activeseat data folder not found next to the package or in the repo")


def load_params(name_or_path: str | Path) -> PlantParams:
    """Load plant parameters.

    Parameters
    ----------
    name_or_path : str or Path
        A shipped set (``SHIPPED``: "paper_nominal", "paper_perturbed", "passive_seat") or a
        params TOML file.

    Returns
    -------
    PlantParams
        Raises FileNotFoundError for a name that is neither a shipped set nor an existing
        file, IsADirectoryError for a folder, ValueError naming the file and field on a bad
        file or value.
    """
    text = str(name_or_path)
    if text in SHIPPED:
        return _core.load_plant_params(str(data_dir() / "params" / f"{text}.toml"))
    path = Path(text)
    if not path.exists():
        raise FileNotFoundError(
            errno.ENOENT,
            f"params: '{text}' is neither a shipped set ({', '.join(SHIPPED)}) "
            "nor an existing file",
            text,
        )
    return _core.load_plant_params(str(path))


def save_params(params: PlantParams, path: str | Path) -> Path:
    """Write ``params`` as TOML that :func:`load_params` reads back to the same values."""
    path = Path(path)
    path.write_text(params.to_toml())
    return path


def copy_params(params: PlantParams) -> PlantParams:
    """An independent copy (the bound structs are mutable)."""
    return copy.deepcopy(params)


def scaled_plant(
    params: PlantParams,
    *,
    m_d_kg: float | None = None,
    k_s_N_per_m: float | None = None,
    c_s_N_s_per_m: float | None = None,
    name: str | None = None,
) -> PlantParams:
    """A copy of ``params`` with another driver mass, suspension stiffness or damping, applied
    to the nonlinear plant as ``paper_perturbed.toml`` does: k_s through the scissor's horizontal
    spring (k_h scaled by k_s/k_s,0, since k_s = k_h·tan²θ0), c_s through the Bouc–Wen viscous
    term c_h (eq. 46) and the suspension's c_s. Validated (ValueError names the field)."""
    p = copy_params(params)
    if m_d_kg is not None:
        p.driver_seat.m_d_kg = float(m_d_kg)
    if k_s_N_per_m is not None:
        p.scissor.k_h_N_per_m = (
            params.scissor.k_h_N_per_m * k_s_N_per_m / params.suspension.k_s_N_per_m
        )
        p.suspension.k_s_N_per_m = float(k_s_N_per_m)
    if c_s_N_s_per_m is not None:
        p.suspension.c_s_N_s_per_m = float(c_s_N_s_per_m)
        p.bouc_wen.c_h_N_s_per_m = float(c_s_N_s_per_m)
    if name is not None:
        p.name = name
    validate_plant_params(p)
    return p
