"""Whole-body vibration metrics and seat transmissibility (ISO 2631-1, ISO 8041-1, ISO 10326-1).

A numpy-friendly layer over the C++ core (``activeseat._core``, documented in ``cpp/metrics/``).
Signals are 1-D sequences (lists or arrays) sampled uniformly; give the sample rate ``fs`` [Hz] or
the sample times ``timepts`` [s]. Weightings are given as ``"Wk"``, ``"Wd"``, ... or
:class:`Weighting` members. Functions defined by ISO 2631-1 on the *weighted* signal (``vdv``,
``mtvv``, ``crest_factor``, ...) weight their input with ``weighting`` first; pass
``weighting=None`` if the input is already weighted. Bad input raises ``ValueError`` whose message
starts with the offending argument's name.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from activeseat import _core

__all__ = [
    "BASIC_METHOD_MAX_CREST_FACTOR",
    "MTVV_RATIO_THRESHOLD",
    "VDV_RATIO_THRESHOLD",
    "WBV_A8_ACTION_VALUE",
    "WBV_A8_LIMIT_VALUE",
    "WBV_VDV_ACTION_VALUE",
    "WBV_VDV_LIMIT_VALUE",
    "Discretization",
    "SteppedSineResult",
    "TransmissibilityEstimate",
    "Weighting",
    "WeightingFilter",
    "apply_weighting",
    "crest_factor",
    "daily_exposure_a8",
    "h1_transmissibility",
    "lock_in_amplitude",
    "mtvv",
    "mtvv_ratio",
    "peak",
    "reduction_ratio",
    "rms",
    "running_rms",
    "seat",
    "seat_from_transmissibility",
    "stepped_sine_ratio",
    "vdv",
    "vdv_ratio",
    "weighted_rms",
    "weighting_filter",
    "weighting_parameters",
    "weighting_response",
]

Weighting = _core.Weighting
Discretization = _core.Discretization
WeightingFilter = _core.WeightingFilter
SteppedSineResult = _core.SteppedSineResult

BASIC_METHOD_MAX_CREST_FACTOR = _core.BASIC_METHOD_MAX_CREST_FACTOR
MTVV_RATIO_THRESHOLD = _core.MTVV_RATIO_THRESHOLD
VDV_RATIO_THRESHOLD = _core.VDV_RATIO_THRESHOLD
WBV_A8_ACTION_VALUE = _core.WBV_A8_ACTION_VALUE
WBV_A8_LIMIT_VALUE = _core.WBV_A8_LIMIT_VALUE
WBV_VDV_ACTION_VALUE = _core.WBV_VDV_ACTION_VALUE
WBV_VDV_LIMIT_VALUE = _core.WBV_VDV_LIMIT_VALUE

# C++ argument names -> names used here, so errors raised by the core name our arguments.
_CORE_NAMES = {
    "fs_hz": "fs",
    "f_hz": "f",
    "t0_s": "t0",
    "t1_s": "t1",
    "tau_s": "tau",
    "a_w": "a",
    "exposure_duration_s": "duration",
}
_LEADING_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


# ---- argument handling ---------------------------------------------------------------------------


def _enum(enum_type, value, name: str):
    """Accepts an ``enum_type`` member or its name (case-insensitive)."""
    if isinstance(value, enum_type):
        return value
    members = enum_type.__members__
    if isinstance(value, str):
        for key, member in members.items():
            if key.lower() == value.lower():
                return member
    raise ValueError(f"{name}: {value!r} is not one of {sorted(members)}")


def _weighting(value, name: str = "weighting") -> _core.Weighting:
    return _enum(_core.Weighting, value, name)


def _signal(name: str, a, min_size: int = 1) -> np.ndarray:
    """Returns `a` as a finite 1-D float64 array, or raises ValueError naming `name`."""
    try:
        arr = np.asarray(a, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: cannot be converted to a real array ({exc})") from None
    if arr.ndim != 1:
        raise ValueError(f"{name}: must be 1-D, got shape {arr.shape}")
    if arr.size < min_size:
        raise ValueError(f"{name}: has {arr.size} samples (needs at least {min_size})")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise ValueError(f"{name}: [{bad[0]}] = {arr[bad[0]]} (must be finite)")
    return arr


def _positive(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: {value!r} is not a number") from None
    if not np.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} = {v} (must be finite and > 0)")
    return v


def _sample_rate(fs, timepts, n: int) -> float:
    """The sample rate from `fs` or from uniformly spaced `timepts` of length `n`."""
    if timepts is None:
        if fs is None:
            raise ValueError("fs: give the sample rate fs [Hz] or the sample times timepts [s]")
        return _positive("fs", fs)
    if fs is not None:
        raise ValueError("timepts: give either fs or timepts, not both")
    t = _signal("timepts", timepts, min_size=2)
    if t.size != n:
        raise ValueError(f"timepts: has {t.size} points but the signal has {n} samples")
    dt = (t[-1] - t[0]) / (t.size - 1)
    if not dt > 0.0:
        raise ValueError("timepts: must be strictly increasing")
    if np.max(np.abs(np.diff(t) - dt)) > 1e-6 * dt:
        raise ValueError("timepts: must be uniformly spaced (resample the record first)")
    return 1.0 / dt


def _call(fn, *args, **kwargs):
    """Calls the core, renaming a leading C++ argument name in a ValueError message."""
    try:
        return fn(*args, **kwargs)
    except ValueError as exc:
        msg = str(exc)
        match = _LEADING_NAME.match(msg)
        if match and match.group(0) in _CORE_NAMES:
            raise ValueError(_CORE_NAMES[match.group(0)] + msg[match.end() :]) from None
        raise


def _weighted(a: np.ndarray, fs: float, weighting, discretization) -> np.ndarray:
    if weighting is None:
        return a
    return _call(
        _core.apply_weighting,
        a,
        fs,
        _weighting(weighting),
        _enum(_core.Discretization, discretization, "discretization"),
    )


# ---- weightings ----------------------------------------------------------------------------------


def weighting_response(weighting, f):
    """Analog ISO 8041-1 weighting response H(j2πf) at frequencies `f` [Hz] (complex, same shape).

    H = H_h·H_l·H_t·H_s (ISO 8041-1 Formula (5)); ``abs`` gives the ISO 2631-1 Table 3 factor.
    """
    f_arr = np.asarray(f, dtype=float)
    if not np.all(np.isfinite(f_arr)):
        raise ValueError("f: must be finite")
    out = _core.weighting_response(_weighting(weighting), f_arr)
    return complex(out) if np.ndim(out) == 0 else out


def weighting_parameters(weighting) -> _core.WeightingParameters:
    """ISO 8041-1 Table 3 cascade parameters of `weighting` (``inf`` marks an absent stage)."""
    return _core.get_weighting_parameters(_weighting(weighting))


def weighting_filter(
    weighting="Wk", fs=None, discretization="prewarped_bilinear"
) -> _core.WeightingFilter:
    """Discrete weighting filter (biquad cascade, zero state) at sample rate `fs` [Hz].

    Use fs >= 500 Hz for 0.5–80 Hz accuracy (prewarped); fs >= 200 Hz suffices up to 16 Hz.
    """
    return _call(
        _core.WeightingFilter,
        _weighting(weighting),
        _positive("fs", fs),
        _enum(_core.Discretization, discretization, "discretization"),
    )


def apply_weighting(
    a, fs=None, weighting="Wk", *, discretization="prewarped_bilinear", timepts=None
) -> np.ndarray:
    """Frequency-weighted signal a_w [m/s²] of acceleration `a` [m/s²], from zero filter state."""
    arr = _signal("a", a)
    return _weighted(arr, _sample_rate(fs, timepts, arr.size), weighting, discretization)


# ---- metrics -------------------------------------------------------------------------------------


def rms(a) -> float:
    """Unweighted r.m.s. [(1/N) Σ a²]^½."""
    return _core.rms(_signal("a", a))


def peak(a) -> float:
    """Peak value max |a|."""
    return _core.peak(_signal("a", a))


def weighted_rms(
    a, fs=None, weighting="Wk", *, discretization="prewarped_bilinear", timepts=None
) -> float:
    """Weighted r.m.s. a_w [m/s²] (ISO 2631-1 Eq. 1) of acceleration `a` [m/s²]."""
    return _core.rms(
        apply_weighting(a, fs, weighting, discretization=discretization, timepts=timepts)
    )


def _running(fn, a, fs, weighting, tau, integration, discretization, timepts):
    """Weights `a`, then calls a running-r.m.s. based C++ metric `fn(a_w, fs, tau, method)`."""
    arr = _signal("a", a)
    fs_ = _sample_rate(fs, timepts, arr.size)
    a_w = _weighted(arr, fs_, weighting, discretization)
    method = _enum(_core.RunningRmsMethod, integration, "integration")
    return _call(fn, a_w, fs_, _positive("tau", tau), method)


def running_rms(
    a,
    fs=None,
    weighting="Wk",
    *,
    tau=1.0,
    integration="linear",
    discretization="prewarped_bilinear",
    timepts=None,
) -> np.ndarray:
    """Running r.m.s. a_w(t0) [m/s²] at every sample (ISO 2631-1 Eq. 2 ``"linear"`` or Eq. 3
    ``"exponential"``), integration time `tau` [s] (1 s = "slow")."""
    return _running(_core.running_rms, a, fs, weighting, tau, integration, discretization, timepts)


def mtvv(
    a,
    fs=None,
    weighting="Wk",
    *,
    tau=1.0,
    integration="linear",
    discretization="prewarped_bilinear",
    timepts=None,
) -> float:
    """Maximum transient vibration value MTVV = max running r.m.s. [m/s²] (ISO 2631-1 Eq. 4)."""
    return float(
        np.max(
            running_rms(
                a,
                fs,
                weighting,
                tau=tau,
                integration=integration,
                discretization=discretization,
                timepts=timepts,
            )
        )
    )


def vdv(a, fs=None, weighting="Wk", *, discretization="prewarped_bilinear", timepts=None) -> float:
    """Vibration dose value VDV = (Σ a_w⁴ Δt)^¼ [m/s^1.75] (ISO 2631-1 Eq. 5; not divided by T)."""
    arr = _signal("a", a)
    fs_ = _sample_rate(fs, timepts, arr.size)
    return _call(_core.vdv, _weighted(arr, fs_, weighting, discretization), fs_)


def crest_factor(
    a, fs=None, weighting="Wk", *, discretization="prewarped_bilinear", timepts=None
) -> float:
    """Crest factor max|a_w| / a_w of the weighted signal (ISO 2631-1 6.2.1).

    `fs` (or `timepts`) is needed only when `weighting` is not None.
    """
    arr = _signal("a", a)
    if weighting is not None:
        arr = _weighted(arr, _sample_rate(fs, timepts, arr.size), weighting, discretization)
    return _call(_core.crest_factor, arr)


def mtvv_ratio(
    a,
    fs=None,
    weighting="Wk",
    *,
    tau=1.0,
    integration="linear",
    discretization="prewarped_bilinear",
    timepts=None,
) -> float:
    """MTVV / a_w; above :data:`MTVV_RATIO_THRESHOLD` (1.5) ISO 2631-1 asks for more methods."""
    return _running(_core.mtvv_ratio, a, fs, weighting, tau, integration, discretization, timepts)


def vdv_ratio(
    a, fs=None, weighting="Wk", *, discretization="prewarped_bilinear", timepts=None
) -> float:
    """VDV / (a_w T^¼); above :data:`VDV_RATIO_THRESHOLD` (1.75) ISO 2631-1 asks for more."""
    arr = _signal("a", a)
    fs_ = _sample_rate(fs, timepts, arr.size)
    return _call(_core.vdv_ratio, _weighted(arr, fs_, weighting, discretization), fs_)


def daily_exposure_a8(a, duration) -> float:
    """Daily exposure A(8) = a √(T / 8 h) [m/s²] for weighted r.m.s. `a` lasting `duration` [s]."""
    return _call(_core.daily_exposure_a8, float(a), float(duration))


def seat(
    a_platform,
    a_seat,
    fs=None,
    weighting="Wk",
    *,
    discretization="prewarped_bilinear",
    timepts=None,
) -> float:
    """SEAT = a_wS / a_wP (ISO 10326-1 Formula 2), both signals weighted by `weighting`."""
    p = _signal("a_platform", a_platform)
    s = _signal("a_seat", a_seat)
    if p.size != s.size:
        raise ValueError(f"a_seat: has {s.size} samples but a_platform has {p.size}")
    fs_ = _sample_rate(fs, timepts, p.size)
    return _call(
        _core.seat,
        p,
        s,
        fs_,
        _weighting(weighting),
        _enum(_core.Discretization, discretization, "discretization"),
    )


def seat_from_transmissibility(f, transmissibility, floor_psd, weighting="Wk") -> float:
    """SEAT = [∫|T|² G_pp W² df / ∫ G_pp W² df]^½ from a transmissibility on the grid `f` [Hz].

    `transmissibility` may be complex (its magnitude is used); `floor_psd` is the one-sided floor
    acceleration PSD [(m/s²)²/Hz]; W is the analog weighting; trapezoid rule on the given grid.
    """
    f_arr = _signal("f", f, min_size=2)
    t_arr = np.asarray(transmissibility)
    if np.iscomplexobj(t_arr):
        t_arr = np.abs(t_arr)
    t_arr = _signal("transmissibility", t_arr)
    g_arr = _signal("floor_psd", floor_psd)
    for name, arr in (("transmissibility", t_arr), ("floor_psd", g_arr)):
        if arr.size != f_arr.size:
            raise ValueError(f"{name}: has {arr.size} points but f has {f_arr.size}")
    return _call(_core.seat_from_transmissibility, f_arr, t_arr, g_arr, _weighting(weighting))


# ---- transmissibility ----------------------------------------------------------------------------


def _t1(t1) -> float:
    return np.inf if t1 is None else float(t1)


def lock_in_amplitude(x, fs=None, f=None, t0=0.0, t1=None, *, timepts=None) -> complex:
    """Complex amplitude X of `x` at frequency `f` [Hz] over whole periods in [t0, t1] [s].

    x(t) ≈ Re(X e^{j2πft}), t from the first sample; ``t1=None`` means the end of the record.
    """
    arr = _signal("x", x, min_size=2)
    fs_ = _sample_rate(fs, timepts, arr.size)
    return _call(_core.lock_in_amplitude, arr, fs_, _positive("f", f), float(t0), _t1(t1))


def stepped_sine_ratio(
    x, y, fs=None, f=None, t0=0.0, t1=None, *, timepts=None
) -> _core.SteppedSineResult:
    """Stepped-sine transmissibility T = Y/X of output `y` (seat) over input `x` (platform) at the
    drive frequency `f` [Hz], by lock-in over whole periods of [t0, t1] [s] (start after the
    transient). Returns a :class:`SteppedSineResult` (``.ratio``, ``.magnitude``, ``.phase_rad``).
    """
    xa = _signal("x", x, min_size=2)
    ya = _signal("y", y, min_size=2)
    if xa.size != ya.size:
        raise ValueError(f"y: has {ya.size} samples but x has {xa.size}")
    fs_ = _sample_rate(fs, timepts, xa.size)
    return _call(_core.stepped_sine_ratio, xa, ya, fs_, _positive("f", f), float(t0), _t1(t1))


@dataclass(frozen=True)
class TransmissibilityEstimate:
    """H1 transmissibility estimate from random records (see :func:`h1_transmissibility`)."""

    frequency: np.ndarray  #: bin frequencies k·fs/nperseg [Hz]
    h1: np.ndarray  #: complex H1 = G_xy / G_xx
    coherence: np.ndarray  #: γ² = |G_xy|² / (G_xx G_yy)
    g_xx: np.ndarray  #: input (platform) one-sided PSD [(unit x)²/Hz]
    g_yy: np.ndarray  #: output (seat) one-sided PSD [(unit y)²/Hz]
    g_xy: np.ndarray  #: one-sided cross-spectral density conj(X)·Y
    nperseg: int  #: segment length [samples]
    noverlap: int  #: overlap [samples]
    num_segments: int  #: number of averaged segments

    @property
    def magnitude(self) -> np.ndarray:
        """|H1|, the transmissibility magnitude."""
        return np.abs(self.h1)


def h1_transmissibility(
    x,
    y,
    fs=None,
    *,
    nperseg=256,
    noverlap=None,
    window="hann",
    detrend="constant",
    timepts=None,
) -> TransmissibilityEstimate:
    """H1 = G_xy/G_xx and coherence of output `y` (seat) on input `x` (platform), Welch-averaged
    with the same segments, window and scaling as ``scipy.signal.csd``/``welch``/``coherence``
    (``window`` "hann"/"hamming"/"boxcar", ``detrend`` "constant"/"linear"/"none",
    ``noverlap=None`` → nperseg // 2)."""
    xa = _signal("x", x, min_size=2)
    ya = _signal("y", y, min_size=2)
    if xa.size != ya.size:
        raise ValueError(f"y: has {ya.size} samples but x has {xa.size}")
    fs_ = _sample_rate(fs, timepts, xa.size)
    if isinstance(nperseg, bool) or int(nperseg) != nperseg:
        raise ValueError(f"nperseg: {nperseg!r} is not an integer")
    nperseg = int(nperseg)
    if not 2 <= nperseg <= xa.size:
        raise ValueError(f"nperseg = {nperseg} (must be in [2, {xa.size}], the record length)")
    opts = _core.WelchOptions()
    opts.nperseg = nperseg
    if noverlap is not None:
        if isinstance(noverlap, bool) or int(noverlap) != noverlap:
            raise ValueError(f"noverlap: {noverlap!r} is not an integer")
        if not 0 <= int(noverlap) < nperseg:
            raise ValueError(f"noverlap = {noverlap} (must be in [0, nperseg = {nperseg}))")
        opts.noverlap = int(noverlap)
    opts.window = _enum(_core.WelchWindow, window, "window")
    opts.detrend = _enum(_core.Detrend, "none" if detrend is False else detrend, "detrend")
    r = _call(_core.h1_transmissibility, xa, ya, fs_, opts)
    return TransmissibilityEstimate(
        frequency=r.frequency_hz,
        h1=r.h1,
        coherence=r.coherence,
        g_xx=r.g_xx,
        g_yy=r.g_yy,
        g_xy=r.g_xy,
        nperseg=r.nperseg,
        noverlap=r.noverlap,
        num_segments=r.num_segments,
    )


def reduction_ratio(t_passive, t_active):
    """Transmissibility reduction ratio R = (T_p − T_a)/T_p × 100 [%] (math.md Eq. 47).

    Scalars or matching arrays; complex transmissibilities are reduced to their magnitude.
    """
    tp = np.abs(np.asarray(t_passive)) if np.iscomplexobj(t_passive) else t_passive
    ta = np.abs(np.asarray(t_active)) if np.iscomplexobj(t_active) else t_active
    if np.ndim(tp) == 0 and np.ndim(ta) == 0:
        return _call(_core.reduction_ratio, float(tp), float(ta))
    tp_arr = _signal("t_passive", np.atleast_1d(tp))
    ta_arr = _signal("t_active", np.atleast_1d(ta))
    if tp_arr.size != ta_arr.size:
        raise ValueError(f"t_active: has {ta_arr.size} points but t_passive has {tp_arr.size}")
    return _call(_core.reduction_ratio, tp_arr, ta_arr)
