"""activeseat: active seat suspension design, simulation and vibration metrics.

The C++ core (``activeseat._core``) holds the models and algorithms; the modules here are thin:
``params`` (TOML parameter sets), ``plant`` (models), ``excitation`` (platform motions),
``sim`` (the sampled-data simulator; the runtime controllers are exported here), ``metrics``
(ISO 2631 weighting, VDV, SEAT, transmissibility), ``io`` (rig logs, CSV/HDF5) and ``identify``
(friction, hysteresis and plant identification from rig logs).
"""

from activeseat import _core, identify, io, synthesis
from activeseat.identify import fit_component, fit_plant
from activeseat.io import load_log, save_log
from activeseat.params import PlantParams, load_params, save_params
from activeseat.plant import SeatPlant, linear_design_model, to_statespace
from activeseat.sim import (
    Controller,
    ControlOutput,
    DeformationFeedbackController,
    DeformationFeedbackParams,
    PassiveController,
    SensorSignals,
    SimulationOptions,
    SimulationResult,
    simulate,
)
from activeseat.synthesis import (
    Certification,
    Design,
    DesignOptions,
    DesignSpec,
    certify,
    synthesize,
)

# Runtime controllers of cpp/runtime (the same classes the rig daemon runs).
AdaptiveWeightedController = _core.AdaptiveWeightedController
AdaptiveWeightedConfig = _core.AdaptiveWeightedConfig
AdaptiveWeightedSignals = _core.AdaptiveWeightedSignals
AccelerationSource = _core.AccelerationSource
ControlStatus = _core.ControlStatus
FilterVariant = _core.FilterVariant
GainSchedule = _core.GainSchedule
RhoForm = _core.RhoForm

__version__ = _core.__version__

__all__ = [
    "AccelerationSource",
    "AdaptiveWeightedConfig",
    "AdaptiveWeightedController",
    "AdaptiveWeightedSignals",
    "ControlOutput",
    "ControlStatus",
    "Controller",
    "DeformationFeedbackController",
    "DeformationFeedbackParams",
    "FilterVariant",
    "GainSchedule",
    "PassiveController",
    "PlantParams",
    "RhoForm",
    "SeatPlant",
    "SensorSignals",
    "SimulationOptions",
    "SimulationResult",
    "fit_component",
    "fit_plant",
    "identify",
    "io",
    "linear_design_model",
    "load_log",
    "load_params",
    "save_log",
    "save_params",
    "simulate",
    "synthesis",
    "synthesize",
    "certify",
    "Certification",
    "Design",
    "DesignOptions",
    "DesignSpec",
    "to_statespace",
]
