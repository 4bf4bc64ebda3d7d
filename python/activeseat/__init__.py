"""activeseat: active seat suspension design, simulation and vibration metrics."""

from activeseat import _core

__version__ = _core.__version__
