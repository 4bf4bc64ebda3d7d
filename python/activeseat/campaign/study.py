"""Studies: the declarative description of a campaign, its validation and its runs.

A :class:`Study` (a TOML file, TOML text or a dict) names axes: categorical axes and listed values
are crossed, continuous axes (``{min, max}``) are sampled on a grid, by Latin hypercube or
uniformly at random, with a seed. :func:`load_study` and :func:`validate_study` check every field
(a :class:`StudyError` names the first invalid one) and :func:`expand` turns a study into its
runs, one dict of axis values per run with a stable ``run_id``.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from activeseat.campaign.axes import (
    CATEGORICAL_AXES,
    NUMERIC_AXES,
    _base_params,
    make_controller,
    make_excitation,
)
from activeseat.params import load_params

#: Largest number of runs (and of samples) a study may ask for: 10⁶ runs of 60 s are about
#: five days of the batch runner on 2 cores, and their table alone is about 1 GB.
MAX_RUNS = 1_000_000

SAMPLINGS = ("grid", "lhs", "random")
_NON_NEGATIVE = ("delay_s", "f_c_N", "displacement_noise_m", "acceleration_noise_m_per_s2")
#: EU physical agents directive 2002/44/EC daily exposure action value A(8) [m/s²].
EU_ACTION_VALUE_M_PER_S2 = 0.5
#: RK4 steps per sample in campaign runs (study.substeps); the simulator's default.
DEFAULT_SUBSTEPS = 8


class StudyError(ValueError):
    """An invalid study: the message names the field."""


@dataclass
class Study:
    """A declarative study. ``axes`` maps an axis name (NUMERIC_AXES, CATEGORICAL_AXES) to a
    list of values (crossed) or, for numeric axes, ``{"min": a, "max": b}`` (sampled; with
    ``sampling = "grid"`` also ``"points": n``)."""

    name: str = "study"
    plant: str = "paper_nominal"
    sampling: str = "lhs"
    samples: int = 16
    seed: int = 1
    duration_s: float = 60.0
    batch_size: int = 8
    #: RK4 steps per 2 ms sample (1–1000), a speed/accuracy setting of the whole study. Largest
    #: relative difference from the CVODE reference over EM3 and 6 m/s² random runs (SEAT, a_w,
    #: VDV, max |x|, peak force; bench/bench_campaign_accuracy.py, BENCHMARKS.md "Campaigns"):
    #: 8 (default) ≤ 3e-7, 4 ≤ 3e-6, 2 ≤ 2e-5, 1 ≤ 3e-4; end-stop hit counts, saturation time and
    #: the stability verdict were identical. The run time is about proportional to substeps + 1.
    substeps: int = DEFAULT_SUBSTEPS
    axes: dict[str, Any] = field(default_factory=dict)
    targets: dict[str, float] = field(
        default_factory=lambda: {"seat": 0.5, "a8_m_per_s2": EU_ACTION_VALUE_M_PER_S2}
    )

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "plant": self.plant,
            "sampling": self.sampling,
            "samples": self.samples,
            "seed": self.seed,
            "duration_s": self.duration_s,
            "batch_size": self.batch_size,
            "substeps": self.substeps,
            "axes": self.axes,
            "targets": self.targets,
        }


def load_study(source: str | Path | dict) -> Study:
    """A validated Study from a TOML file, TOML text or a dict (the ``[study]`` table holds the
    scalars, ``[axes]`` the axes, ``[targets]`` the comfort targets). Raises StudyError (a
    ValueError) naming the field."""
    if isinstance(source, dict):
        data = source
        origin = "study"
    else:
        path = Path(source)
        if path.suffix == ".toml" or path.exists():
            if not path.is_file():
                raise StudyError(f"study: file '{path}' does not exist")
            text, origin = path.read_text(), str(path)
        else:
            text, origin = str(source), "study"
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise StudyError(f"{origin}: not valid TOML: {exc}") from None
    head = dict(data.get("study", {}))
    known = set(Study.__dataclass_fields__) - {"axes", "targets"}
    for key in head:
        if key not in known:
            raise StudyError(
                f"{origin}: study.{key}: unknown key (known: {', '.join(sorted(known))})"
            )
    for key in data:
        if key not in ("study", "axes", "targets"):
            raise StudyError(f"{origin}: {key}: unknown table (use [study], [axes], [targets])")
    study = Study(**head, axes=dict(data.get("axes", {})))
    if "targets" in data:
        study.targets = {**study.targets, **data["targets"]}
    validate_study(study, origin)
    return study


def validate_study(study: Study, origin: str = "study") -> None:
    """Raise StudyError naming the first invalid field of ``study``."""

    def bad(fieldname: str, why: str):
        raise StudyError(f"{origin}: {fieldname}: {why}")

    name = study.name
    if (
        not isinstance(name, str)
        or not name
        or len(name) > 100
        or name[0] == "."
        or any(c in name for c in "/\\\0")
        or any(ord(c) < 0x20 or ord(c) == 0x7F for c in name)
    ):
        bad(
            "study.name",
            f"{name!r} (a plain name of at most 100 characters: it names the output folder "
            "out/campaign/<name>, so no '/', '\\', NUL, control characters or leading '.')",
        )
    if study.sampling not in SAMPLINGS:
        bad("study.sampling", f"'{study.sampling}' (must be one of {', '.join(SAMPLINGS)})")
    for name in ("samples", "batch_size"):
        v = getattr(study, name)
        if not isinstance(v, int) or isinstance(v, bool) or not 1 <= v <= MAX_RUNS:
            bad(f"study.{name}", f"{v!r} (must be an integer in [1, {MAX_RUNS:,}])")
    v = study.substeps
    if not isinstance(v, int) or isinstance(v, bool) or not 1 <= v <= 1000:
        bad("study.substeps", f"{v!r} (must be an integer in [1, 1000])")
    if not isinstance(study.seed, int) or study.seed < 0:
        bad("study.seed", f"{study.seed!r} (must be an integer >= 0)")
    if not isinstance(study.duration_s, int | float) or not (0 < study.duration_s <= 3600):
        bad("study.duration_s", f"{study.duration_s!r} (must be in (0, 3600] s)")
    try:
        load_params(study.plant)
    except (ValueError, OSError) as exc:  # a bad value, or a file that cannot be read
        bad("study.plant", str(exc))
    if not study.axes:
        bad("axes", "no axis given")
    for name, spec in study.axes.items():
        where = f"axes.{name}"
        if name not in NUMERIC_AXES and name not in CATEGORICAL_AXES:
            bad(where, f"unknown axis (known: {', '.join([*NUMERIC_AXES, *CATEGORICAL_AXES])})")
        if isinstance(spec, dict):
            if name in CATEGORICAL_AXES:
                bad(where, "a categorical axis takes a list of values")
            for key in spec:
                if key not in ("min", "max", "points"):
                    bad(f"{where}.{key}", "unknown key (use min, max, points)")
            lo, hi = spec.get("min"), spec.get("max")
            for key, v in (("min", lo), ("max", hi)):
                if not isinstance(v, int | float) or isinstance(v, bool) or not math.isfinite(v):
                    bad(f"{where}.{key}", f"{v!r} (must be a finite number)")
            if hi < lo:
                bad(f"{where}.max", f"{hi} < min {lo}")
            if study.sampling == "grid":
                pts = spec.get("points")
                if not isinstance(pts, int) or pts < 1:
                    bad(f"{where}.points", f"{pts!r} (grid sampling needs an integer >= 1)")
            for v in (lo, hi):
                _check_value(name, v, where)
        elif isinstance(spec, list):
            if not spec:
                bad(where, "empty list")
            for i, v in enumerate(spec):
                _check_value(name, v, f"{where}[{i}]")
        else:
            bad(where, f"{spec!r} (must be a list of values or {{min, max}})")
    n_runs = _run_count(study)
    if n_runs > MAX_RUNS:
        bad("study", f"{n_runs:,} runs (at most {MAX_RUNS:,}: fewer samples, points or values)")
    for key, v in study.targets.items():
        if key not in ("seat", "a8_m_per_s2"):
            bad(f"targets.{key}", "unknown target (use seat, a8_m_per_s2)")
        if not isinstance(v, int | float) or not v > 0:
            bad(f"targets.{key}", f"{v!r} (must be > 0)")


def _run_count(study: Study) -> int:
    """Runs of ``study``: the continuous samples (or grid points) times every listed value."""
    n = 1
    cont = False
    for spec in study.axes.values():
        if isinstance(spec, list):
            n *= len(spec)
        elif isinstance(spec, dict):
            cont = True
            if study.sampling == "grid":
                n *= int(spec.get("points", 1))
    if cont and study.sampling != "grid":
        n *= study.samples
    return n


def _check_value(axis: str, v: Any, where: str) -> None:
    if axis in NUMERIC_AXES:
        if not isinstance(v, int | float) or isinstance(v, bool) or not math.isfinite(v):
            raise StudyError(f"study: {where}: {v!r} (must be a finite number)")
        if axis == "seed" and (v < 0 or v != int(v)):
            raise StudyError(f"study: {where}: {v!r} (a seed is an integer >= 0)")
        if axis in _NON_NEGATIVE and v < 0:
            raise StudyError(f"study: {where}: {v!r} (must be >= 0)")
        if axis not in (*_NON_NEGATIVE, "seed", "bw_gamma_per_m") and v <= 0:
            raise StudyError(f"study: {where}: {v!r} (must be > 0)")
        return
    if not isinstance(v, str):
        raise StudyError(f"study: {where}: {v!r} (must be a string)")
    try:
        if axis == "excitation":
            make_excitation(v, 1.0, 1)
        elif axis == "plant":
            _base_params(v)
        else:
            make_controller(v)
    except (ValueError, OSError) as exc:  # a bad value, or a file that cannot be read
        raise StudyError(f"study: {where}: {exc}") from None


def expand(study: Study) -> list[dict]:
    """The runs of ``study``: one dict of axis values per run, with a stable ``run_id``.

    Categorical and listed axes are crossed (in the order given); the continuous axes are
    sampled (``samples`` points, or the product of ``points`` for a grid) with ``study.seed``.
    Every combination of the listed axes sees the same continuous samples (paired designs)."""
    listed = {k: v for k, v in study.axes.items() if isinstance(v, list)}
    cont = {k: v for k, v in study.axes.items() if isinstance(v, dict)}
    samples = _sample(study, cont)
    runs = []
    for combo in itertools.product(*listed.values()):
        base = dict(zip(listed, combo, strict=True))
        for j, s in enumerate(samples):
            run = {**base, **s, "sample": j}
            run["run_id"] = _run_id(run)
            runs.append(run)
    return runs


def _sample(study: Study, cont: dict) -> list[dict]:
    if not cont:
        return [{}]
    names = list(cont)
    lo = np.array([float(cont[k]["min"]) for k in names])
    hi = np.array([float(cont[k]["max"]) for k in names])
    if study.sampling == "grid":
        axes = [np.linspace(lo[i], hi[i], int(cont[k]["points"])) for i, k in enumerate(names)]
        pts = np.array(list(itertools.product(*axes)))
    elif study.sampling == "lhs":
        from scipy.stats import qmc

        u = qmc.LatinHypercube(d=len(names), seed=study.seed).random(study.samples)
        pts = lo + u * (hi - lo)
    else:
        u = np.random.default_rng(study.seed).random((study.samples, len(names)))
        pts = lo + u * (hi - lo)
    return [
        {k: (int(round(v)) if k == "seed" else float(v)) for k, v in zip(names, p, strict=True)}
        for p in pts
    ]


def _run_id(run: dict) -> str:
    text = json.dumps({k: v for k, v in sorted(run.items()) if k != "run_id"}, sort_keys=True)
    return hashlib.sha1(text.encode()).hexdigest()[:16]
