"""What the evaluation runs and what it calls it: scenario constants, case labels and sizes.

The reduction band, the baseline damper and skyhook strengths, the shock, the rest after every
random record and the "settles" ratio; the labels the results and the report key their cases by
(``ACTIVE``, ``SEAT``, ...); a :class:`Case` (a plant and a factory of fresh controllers) and the
:class:`ReproduceSettings` that size a run (``quick()`` for the tests). Every other module of the
package builds on this one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from activeseat.params import PlantParams
from activeseat.stroke_study import StrokeSettings

#: The reduction band of the paper's headline figure [Hz] (math.md §7).
BAND_HZ = (2.5, 3.0)
#: Passive damper of the paper's simulation baseline [N·s/m] (math.md §5).
DAMPER_N_S_PER_M = 600.0
#: Skyhook baseline: damping to the inertial frame [N·s/m], the same strength as the isolation
#: design's target gain (DesignOptions.skyhook_N_s_per_m).
SKYHOOK_N_S_PER_M = 1500.0
#: Half-sine shock of the "beyond the paper" scenario: 1 g peak over 0.1 s (a 5 Hz half-wave,
#: a wheel over a kerb or pothole). [A]
SHOCK_PEAK_M_PER_S2 = 9.81
SHOCK_PULSE_S = 0.1
#: Rest appended after every random record, over which the response must die out (stability).
REST_S = 5.0
#: "Settles": the seat acceleration r.m.s. over the last 2 s of rest is at most this fraction of
#: its r.m.s. under excitation. [A] 10 %: noise-free stable runs here reach 0.01–0.1 %, runs with
#: sensor noise 1.5–5 %.
SETTLE_RATIO = 0.1

ACTIVE = "active (shipped default)"
SCHEDULED = "scheduled K(σ) (issue 13)"
CONSTANT_K = "paper's constant-K adaptive"
FIXED = "fixed weight (ρ ≡ 1)"
FIXED_MIN = "fixed weight (ρ ≡ ρ_min)"
SKYHOOK = f"skyhook {SKYHOOK_N_S_PER_M:g} N·s/m"
DAMPER = f"{DAMPER_N_S_PER_M:g} N·s/m damper"
SEAT = "conventional passive seat"


@dataclass
class Case:
    """One simulated configuration: a plant and a factory of fresh controllers (None: passive)."""

    label: str
    plant: PlantParams
    controller: Callable[[], object] | None = None


@dataclass
class ReproduceSettings:
    """Sizes of the run. ``quick()`` is the short run of the tests (same scenarios, coarser)."""

    frequencies_hz: np.ndarray = field(
        default_factory=lambda: np.unique(np.r_[np.geomspace(0.5, 10.0, 25), 2.5, 2.75, 3.0])
    )
    random_duration_s: float = 60.0
    random_levels_m_per_s2: tuple[float, ...] = (0.5, 0.75, 1.0, 1.25, 1.5, 1.75)
    em_classes: tuple[str, ...] = ("EM3", "EM5")
    em_duration_s: float = 60.0
    delays_s: tuple[float, ...] = (0.0, 0.005, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.08, 0.1, 0.12)
    delay_frequencies_hz: tuple[float, ...] = (2.5, 2.75, 3.0)
    certify_full_box: bool = True
    seed: int = 1
    stroke: StrokeSettings = field(default_factory=StrokeSettings)

    @classmethod
    def quick(cls) -> ReproduceSettings:
        return cls(
            frequencies_hz=np.array([0.5, 1.0, 1.5, 2.0, 2.5, 2.75, 3.0, 4.0, 6.0, 10.0]),
            random_duration_s=20.0,
            random_levels_m_per_s2=(0.75, 1.5),
            em_duration_s=20.0,
            delays_s=(0.0, 0.01, 0.04, 0.06, 0.1),
            delay_frequencies_hz=(2.75,),
            certify_full_box=False,
            stroke=StrokeSettings.quick(),
        )
