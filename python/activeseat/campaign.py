"""Robustness campaigns: declarative studies over plant, delay, excitation and controller axes.

A study (a TOML file or a dict, see :class:`Study`) names axes. Categorical axes (a list of
values: excitations, controllers, or explicit numbers) are crossed; continuous axes
(``{min, max}``) are sampled on a grid (``points`` per axis), by Latin hypercube or uniformly at
random, with a seed. Every run is one nonlinear simulation of the record and a rest, and runs are
batched (``batch_size`` per task) so that the scheduler sees few, long tasks. A batch runs in C++
(``_core.run_batch``, cpp/sim/batch_runner.hpp) with the GIL released, and the metrics are
streamed while each run simulates (no signal is stored); ``engine="python"`` of
:func:`run_batch` / :func:`simulate_run` is the reference path (``simulate`` and the metrics
module on the recorded signals), equal to round-off. Executors
share one interface: a local process pool (default), threads, Dask distributed or Ray (optional
extras ``activeseat[dask]``, ``activeseat[ray]``).

Results are a tidy pandas DataFrame, one row per run, written batch by batch as Parquet parts in
the output folder with the study and the versions in the file metadata; a study started again
on the same folder skips the runs already there (resume after interruption).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import time
import tomllib
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from activeseat import __version__, _core, excitation
from activeseat.params import PlantParams, load_params, scaled_plant

#: Largest number of runs (and of samples) a study may ask for: 10⁶ runs of 60 s are about
#: five days of the batch runner on 2 cores, and their table alone is about 1 GB.
MAX_RUNS = 1_000_000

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
    "excitation": 'ISO 7096 "EM1"–"EM9", "road:<A-H>:<speed m/s>", "random:<rms m/s²>" '
    '(0.5–10 Hz), "shock:<peak m/s²>" (half-sine, 0.1 s), "replay:<rig log .csv/.h5>" (its '
    "platform_acceleration column, truncated to duration_s)",
    "controller": '"passive", "default" (data/controllers/default.toml), "skyhook", or a '
    "controller file path",
    "plant": 'a shipped parameter set ("paper_nominal", "paper_perturbed", "passive_seat": the '
    "conventional seat with its damper and no actuator) or a params TOML path; replaces "
    "study.plant, and the numeric plant axes scale it",
}
SAMPLINGS = ("grid", "lhs", "random")
_NON_NEGATIVE = ("delay_s", "f_c_N", "displacement_noise_m", "acceleration_noise_m_per_s2")
#: EU physical agents directive 2002/44/EC daily exposure action value A(8) [m/s²].
EU_ACTION_VALUE_M_PER_S2 = 0.5
#: Rest after the excitation over which the response must die out ("stable").
REST_S = 5.0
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
    except ValueError as exc:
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
    except ValueError as exc:
        raise StudyError(f"study: {where}: {exc}") from None


# ---- runs ---------------------------------------------------------------------------------------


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


@lru_cache(maxsize=64)
def make_excitation(name: str, duration_s: float, seed: int):
    """The platform motion named ``name`` (see CATEGORICAL_AXES["excitation"]). Cached per
    (name, duration, seed): the excitations are immutable, so the runs of a batch that share one
    (every controller and plant of a paired study) share its record instead of regenerating it
    (or re-reading a replayed log)."""
    kind, _, rest = name.partition(":")
    if kind.upper().startswith("EM") and not rest:
        return excitation.iso7096(kind.upper(), duration_s=duration_s, seed=seed)
    if kind == "road":
        cls, _, speed = rest.partition(":")
        return excitation.iso8608_road(cls, float(speed), duration_s=duration_s, seed=seed)
    if kind == "random":
        return excitation.band_limited_random(
            float(rest), 0.5, 10.0, duration_s=duration_s, seed=seed
        )
    if kind == "replay":
        from activeseat import io

        log = io.load_log(rest)
        t, a = log.column("time"), log.column("platform_acceleration")
        if t is None or a is None:
            raise ValueError(f"replay log '{rest}' has no time and platform_acceleration columns")
        sel = t <= t[0] + duration_s
        return excitation.replay(t[sel] - t[0], a[sel])
    if kind == "shock":
        return excitation.half_sine_shock(
            float(rest), pulse_duration_s=0.1, duration_s=min(duration_s, 5.0)
        )
    raise ValueError(f"excitation '{name}' is not one of {CATEGORICAL_AXES['excitation']}")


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
    from activeseat import reproduce

    if name == "passive":
        return None
    f = _controller_file(name)
    if name == "skyhook":
        p = reproduce.skyhook_params(
            f, plant if plant is not None else load_params("paper_nominal")
        )
        return lambda: _core.DeformationFeedbackController(p)
    cfg = f.controller
    return lambda: _core.AdaptiveWeightedController(cfg)


#: How a run is simulated and measured: "cpp" streams the metrics in the C++ batch runner
#: (cpp/sim/batch_runner.hpp, the default), "python" records every signal and measures with the
#: metrics module (the reference the C++ path is tested against).
ENGINES = ("cpp", "python")


@lru_cache(maxsize=16)
def _base_params(name: str) -> PlantParams:
    return load_params(name)


def _setup(study: dict, run: dict):
    """The plant, excitation, controller factory, options and limits of ``run``."""
    from activeseat.sim import SimulationOptions

    base = _base_params(run.get("plant", study["plant"]))
    plant = scaled_plant(
        base,
        m_d_kg=run.get("m_d_kg"),
        k_s_N_per_m=run.get("k_s_N_per_m"),
        c_s_N_s_per_m=run.get("c_s_N_s_per_m"),
    )
    if "f_c_N" in run:
        plant.friction.f_c_N = run["f_c_N"]
    for axis, fieldname in (
        ("bw_alpha_N_per_m", "alpha_N_per_m"),
        ("bw_beta_per_m", "beta_per_m"),
        ("bw_gamma_per_m", "gamma_per_m"),
    ):
        if axis in run:
            setattr(plant.bouc_wen, fieldname, run[axis])
    seed = int(run.get("seed", study["seed"]))
    exc = make_excitation(run.get("excitation", "EM3"), study["duration_s"], seed)
    ctrl = make_controller(run.get("controller", "passive"), plant)
    opts = SimulationOptions()
    opts.substeps = int(study.get("substeps", DEFAULT_SUBSTEPS))
    if "delay_s" in run:
        opts.delay.tau_s = run["delay_s"]
    opts.sensor_noise = _core.SensorNoise(
        displacement_std_m=run.get("displacement_noise_m", 0.0),
        acceleration_std_m_per_s2=run.get("acceleration_noise_m_per_s2", 0.0),
        seed=seed,
    )
    limits = {
        "F_max_N": plant.actuator.F_max_N,
        "x_max_m": plant.end_stop.x_max_m,
        "u_max_V": _u_max(run.get("controller", "passive")),
    }
    return plant, exc, ctrl, opts, limits


def simulate_run(study: dict, run: dict, engine: str = "cpp") -> dict:
    """One run: build the plant, excitation and controller, simulate the record and rest, and
    measure. Returns a flat dict (the run's axis values and its metrics). ``engine`` is one of
    ENGINES; both give the same numbers to round-off (tests/python/test_campaign_batch.py)."""
    if engine == "cpp":
        return run_batch(study, [run], engine="cpp")[0]
    if engine != "python":
        raise ValueError(f"engine = '{engine}' (must be one of {', '.join(ENGINES)})")
    from activeseat import reproduce

    plant, exc, ctrl, opts, limits = _setup(study, run)
    case = reproduce.Case(run.get("controller", "passive"), plant, ctrl)
    t0 = time.perf_counter()
    r = reproduce.random_run(case, exc, exc.duration_s + REST_S, limits, opts)
    m = r.metrics
    row = {**run, "ok": bool(m.get("ok", False)), "message": m.get("message", "")}
    if row["ok"]:
        res = r.result
        driven = res.time <= exc.duration_s
        contact = np.abs(res.end_stop_force[driven]) > 0
        row.update(
            a_w_platform_m_per_s2=m["a_w_platform_m_per_s2"],
            a_w_seat_m_per_s2=m["a_w_seat_m_per_s2"],
            seat=m["seat"],
            vdv_seat_m_per_s175=m["vdv_seat_m_per_s175"],
            a8_m_per_s2=m["a_w_seat_m_per_s2"],  # A(8) for an 8 h exposure at this a_w
            peak_force_N=m["max_abs_actuator_force_N"],
            rms_force_N=m["force_rms_N"],
            max_abs_x_m=m["max_abs_deformation_m"],
            end_stop_hits=int(np.count_nonzero(np.diff(contact.astype(int)) == 1) + contact[0]),
            end_stop_time_percent=m["end_stop_time_percent"],
            saturation_time_percent=m["saturation_time_percent"],
            stable=bool(m["settles"]),
        )
    row["wall_s"] = time.perf_counter() - t0
    return row


def _u_max(controller: str) -> float:
    return math.inf if controller == "passive" else _controller_file(controller).controller.u_max_V


def _batch_run(study: dict, run: dict):
    from activeseat import reproduce

    plant, exc, ctrl, opts, limits = _setup(study, run)
    opts.t_end_s = exc.duration_s + REST_S
    return _core.BatchRun(
        plant=plant,
        excitation=exc,
        controller=ctrl() if ctrl is not None else None,
        options=opts,
        record_s=exc.duration_s,
        u_max_V=limits["u_max_V"],
        settle_window_s=2.0,
        settle_ratio=reproduce.SETTLE_RATIO,
    )


def _row(run: dict, m) -> dict:
    ok = m.status == _core.SimulationStatus.ok
    row = {**run, "ok": ok, "message": "" if ok else f"{m.status.name}: {m.message}"}
    if ok:
        row.update(
            a_w_platform_m_per_s2=m.a_w_platform_m_per_s2,
            a_w_seat_m_per_s2=m.a_w_seat_m_per_s2,
            seat=m.seat,
            vdv_seat_m_per_s175=m.vdv_seat_m_per_s175,
            a8_m_per_s2=m.a_w_seat_m_per_s2,  # A(8) for an 8 h exposure at this a_w
            peak_force_N=m.max_abs_actuator_force_N,
            rms_force_N=m.force_rms_N,
            max_abs_x_m=m.max_abs_deformation_m,
            end_stop_hits=int(m.end_stop_hits),
            end_stop_time_percent=m.end_stop_time_percent,
            saturation_time_percent=m.saturation_time_percent,
            stable=bool(m.settles),
        )
    row["wall_s"] = m.wall_time_s
    return row


def run_batch(study: dict, runs: list[dict], engine: str = "cpp") -> list[dict]:
    """Simulate ``runs`` (one task of an executor). With ``engine="cpp"`` (default) the whole
    batch runs in C++ with the GIL released and the metrics streamed while each run simulates;
    ``"python"`` runs :func:`simulate_run` with the Python reference path one run at a time."""
    if engine == "python":
        return [simulate_run(study, r, engine="python") for r in runs]
    if engine != "cpp":
        raise ValueError(f"engine = '{engine}' (must be one of {', '.join(ENGINES)})")
    batch = [_batch_run(study, r) for r in runs]
    return [_row(r, m) for r, m in zip(runs, _core.run_batch(batch), strict=True)]


# ---- executors ----------------------------------------------------------------------------------


class Executor:
    """Runs batches and yields their results as they finish (any order)."""

    name = "executor"

    def map_unordered(self, study: dict, batches: list[list[dict]]) -> Iterator[list[dict]]:
        raise NotImplementedError

    def close(self) -> None:
        pass


class SerialExecutor(Executor):
    """In this process, one batch after the other (the reference for bit-for-bit checks)."""

    name = "serial"

    def map_unordered(self, study, batches):
        for b in batches:
            yield run_batch(study, b)


class LocalExecutor(Executor):
    """A local process pool (``threads=True``: a thread pool; the simulator releases the GIL)."""

    def __init__(self, workers: int | None = None, threads: bool = False):
        from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

        self.workers = workers or os.cpu_count() or 1
        self.name = "threads" if threads else "local"
        if threads:
            self._pool = ThreadPoolExecutor(self.workers)
        else:
            import multiprocessing as mp

            self._pool = ProcessPoolExecutor(self.workers, mp_context=mp.get_context("spawn"))

    def map_unordered(self, study, batches):
        from concurrent.futures import as_completed

        futures = [self._pool.submit(run_batch, study, b) for b in batches]
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            for fut in futures:
                fut.cancel()

    def close(self):
        self._pool.shutdown(cancel_futures=True)


class DaskExecutor(Executor):
    """Dask distributed: a scheduler at ``address``, or a LocalCluster started here."""

    name = "dask"

    def __init__(self, address: str | None = None, workers: int | None = None):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise ValueError(
                "executor 'dask' needs dask distributed: pip install activeseat[dask]"
            ) from None
        self._cluster = None
        if address:
            self._client = Client(address)
        else:
            self._cluster = LocalCluster(
                n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True
            )
            self._client = Client(self._cluster)

    def map_unordered(self, study, batches):
        from distributed import as_completed

        futures = [self._client.submit(run_batch, study, b, pure=False) for b in batches]
        for fut in as_completed(futures):
            yield fut.result()

    def close(self):
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


class RayExecutor(Executor):
    """Ray: a cluster at ``address``, or a local ``ray.init`` started here."""

    name = "ray"

    def __init__(self, address: str | None = None, workers: int | None = None):
        try:
            import ray
        except ImportError:
            raise ValueError("executor 'ray' needs ray: pip install activeseat[ray]") from None
        self._ray = ray
        self._started = False
        if not ray.is_initialized():
            kw = {"address": address} if address else {"num_cpus": workers or os.cpu_count()}
            ray.init(include_dashboard=False, log_to_driver=False, **kw)
            self._started = True
        self._task = ray.remote(run_batch)

    def map_unordered(self, study, batches):
        pending = [self._task.remote(study, b) for b in batches]
        while pending:
            done, pending = self._ray.wait(pending, num_returns=1)
            yield self._ray.get(done[0])

    def close(self):
        if self._started:
            self._ray.shutdown()


def make_executor(name: str, address: str | None = None, workers: int | None = None) -> Executor:
    """``"serial"``, ``"local"`` (process pool), ``"threads"``, ``"dask"`` or ``"ray"``."""
    if name == "serial":
        return SerialExecutor()
    if name in ("local", "threads"):
        return LocalExecutor(workers, threads=name == "threads")
    if name == "dask":
        return DaskExecutor(address, workers)
    if name == "ray":
        return RayExecutor(address, workers)
    raise ValueError(f"executor '{name}' (must be serial, local, threads, dask or ray)")


# ---- storage and the study loop ------------------------------------------------------------------


def _metadata(study: Study) -> dict[bytes, bytes]:
    import pandas
    import pyarrow

    versions = {
        "activeseat": __version__,
        "numpy": np.__version__,
        "pandas": pandas.__version__,
        "pyarrow": pyarrow.__version__,
    }
    return {
        b"activeseat.study": json.dumps(study.to_dict()).encode(),
        b"activeseat.versions": json.dumps(versions).encode(),
    }


def _write_part(out: Path, study: Study, rows: list[dict], index: int) -> None:
    import pandas as pd
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pandas(pd.DataFrame(rows), preserve_index=False)
    table = table.replace_schema_metadata({**(table.schema.metadata or {}), **_metadata(study)})
    tmp = out / f".part-{index:06d}.parquet.tmp"
    pq.write_table(table, tmp)
    tmp.rename(out / f"part-{index:06d}.parquet")  # atomic: a part is whole or absent


def load_results(out: str | Path):
    """The results in ``out`` as a DataFrame (sorted by run_id) and the study they belong to."""
    import pandas as pd
    import pyarrow.parquet as pq

    out = Path(out)
    parts = sorted(out.glob("part-*.parquet"))
    if not parts:
        return pd.DataFrame(), None
    meta = pq.read_schema(parts[0]).metadata or {}
    study = json.loads(meta[b"activeseat.study"]) if b"activeseat.study" in meta else None
    df = pd.concat([pd.read_parquet(p) for p in parts], ignore_index=True)
    return df.sort_values("run_id", kind="stable").reset_index(drop=True), study


@dataclass
class CampaignResult:
    """Outcome of :func:`run_study`: the tidy results, and what this call did."""

    results: Any  #: pandas DataFrame, one row per run
    study: Study
    out: Path | None
    ran: int  #: runs simulated by this call
    skipped: int  #: runs found done in ``out`` and not redone
    wall_s: float
    executor: str


def run_study(
    study: Study | dict | str | Path,
    out: str | Path | None = None,
    *,
    executor: str | Executor = "local",
    address: str | None = None,
    workers: int | None = None,
    progress: bool = True,
    max_batches: int | None = None,
) -> CampaignResult:
    """Run (or resume) a study. With ``out``, finished batches are written there as Parquet
    parts and runs already present are skipped; a folder holding another study is refused.
    ``max_batches`` stops after that many batches (an interruption, for tests)."""
    study = study if isinstance(study, Study) else load_study(study)
    validate_study(study)
    runs = expand(study)
    done: set[str] = set()
    out_path = Path(out) if out is not None else None
    if out_path is not None:
        out_path.mkdir(parents=True, exist_ok=True)
        prev, prev_study = load_results(out_path)
        if prev_study is not None and prev_study != json.loads(json.dumps(study.to_dict())):
            raise StudyError(
                f"out: '{out_path}' holds results of another study ('{prev_study.get('name')}'); "
                "use a new folder"
            )
        if len(prev):
            done = set(prev["run_id"])
    todo = [r for r in runs if r["run_id"] not in done]
    batches = [todo[i : i + study.batch_size] for i in range(0, len(todo), study.batch_size)]
    if max_batches is not None:
        batches = batches[:max_batches]
    first_part = len(list(out_path.glob("part-*.parquet"))) if out_path is not None else 0
    ex = executor if isinstance(executor, Executor) else make_executor(executor, address, workers)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(runs), initial=len(done), desc=study.name, unit="run")
    rows: list[dict] = []
    t0 = time.perf_counter()
    try:
        for i, batch_rows in enumerate(ex.map_unordered(study.to_dict(), batches)):
            rows.extend(batch_rows)
            if out_path is not None:
                _write_part(out_path, study, batch_rows, first_part + i)
            if bar is not None:
                bar.update(len(batch_rows))
    finally:
        if bar is not None:
            bar.close()
        if not isinstance(executor, Executor):
            ex.close()
    wall = time.perf_counter() - t0
    if out_path is not None:
        df, _ = load_results(out_path)
    else:
        import pandas as pd

        df = pd.DataFrame(rows).sort_values("run_id", kind="stable").reset_index(drop=True)
    return CampaignResult(df, study, out_path, len(rows), len(done), wall, ex.name)


# ---- summaries and plots ------------------------------------------------------------------------


def comfort_fraction(df, targets: dict[str, float] | None = None, by: str = "controller"):
    """Per group: the fraction of runs that are stable and meet every target (SEAT below
    ``targets["seat"]``, A(8) below ``targets["a8_m_per_s2"]``), with the worst SEAT."""
    targets = targets or Study().targets
    ok = df["ok"] & df["stable"]
    for key, limit in targets.items():
        ok &= df[key] < limit
    g = df.assign(meets=ok).groupby(by)
    return g.agg(
        runs=("run_id", "size"),
        meets_targets=("meets", "mean"),
        stable=("stable", "mean"),
        seat_median=("seat", "median"),
        seat_worst=("seat", "max"),
        max_abs_x_worst_m=("max_abs_x_m", "max"),
        peak_force_worst_N=("peak_force_N", "max"),
    )


def plot_distributions(df, metric: str = "seat", by: str = "controller", ax=None):
    """Empirical CDF of ``metric`` per group (a population view), with axes and legend."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4))
    for name, g in df.groupby(by):
        v = np.sort(g[metric].to_numpy())
        ax.step(v, np.arange(1, v.size + 1) / v.size, where="post", label=str(name))
    ax.set_xlabel(metric)
    ax.set_ylabel("fraction of runs ≤ value [-]")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return ax


def worst_cases(df, metric: str = "seat", n: int = 5, by: str = "controller"):
    """The ``n`` runs with the largest ``metric`` per group."""
    return df.sort_values(metric, ascending=False).groupby(by).head(n)


def summarize(result: CampaignResult) -> str:
    """A short text summary (the CLI prints it)."""
    df = result.results
    lines = [
        f"study '{result.study.name}': {len(df)} runs ({result.ran} simulated now, "
        f"{result.skipped} resumed) on '{result.executor}' in {result.wall_s:.1f} s"
    ]
    if len(df) and "controller" in df:
        lines.append(comfort_fraction(df, result.study.targets).to_string())
    return "\n".join(lines)


def write_summary(result: CampaignResult, out: str | Path, metric: str = "seat") -> list[Path]:
    """Write ``summary.md`` (comfort fraction per controller and input, worst cases) and
    ``<metric>_ecdf.png`` (distribution per controller) to ``out``; return the paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    df = result.results
    by = [k for k in ("controller", "excitation") if k in df]
    paths = []
    if not len(df) or not by:
        return paths
    table = comfort_fraction(df, result.study.targets, by=by)
    worst = worst_cases(df, "max_abs_x_m", n=3, by=by[0])
    text = [
        f"# Campaign '{result.study.name}'",
        "",
        f"{len(df)} runs; targets: "
        + ", ".join(f"{k} < {v:g}" for k, v in result.study.targets.items())
        + " (and stable).",
        "",
        table.to_markdown() if _has_tabulate() else "```\n" + table.to_string() + "\n```",
        "",
        "Largest stroke per controller:",
        "",
        "```\n" + worst.drop(columns=["message"], errors="ignore").to_string() + "\n```",
        "",
        f"![{metric}]({metric}_ecdf.png)",
        "",
    ]
    paths.append(out / "summary.md")
    paths[-1].write_text("\n".join(text))
    fig, ax = plt.subplots(figsize=(7, 4))
    plot_distributions(df, metric, by=by[0], ax=ax)
    if metric in result.study.targets:
        ax.axvline(result.study.targets[metric], color="k", ls="--", lw=0.8, label="target")
        ax.legend()
    ax.set_title(f"{result.study.name}: {metric} over {len(df)} runs")
    fig.tight_layout()
    paths.append(out / f"{metric}_ecdf.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    return paths


def _has_tabulate() -> bool:
    try:
        import tabulate  # noqa: F401
    except ImportError:
        return False
    return True
