"""Rig logs: load and save the logged-data schema that identification reads (CSV and HDF5).

This is the format the rig daemon writes. A log is one record (one experiment) with a
``schema``:

``component`` (force–motion test of the friction/hysteresis element, math.md §4, eqs. 42–43)
    ``time`` [s], ``force`` [N] (positive opposing extension), the motion as ``deformation`` [m]
    or as the suspension ``height`` [m] (h = h0 + x, math.md §1; the fits need h0, from the
    metadata key ``h0_m`` [m] or given to them), and optionally ``deformation_rate`` [m/s]
    (otherwise derived by the smoothing differentiator).
``plant`` (the seat driven by the platform and/or the actuator)
    ``time`` [s], ``deformation`` [m] (x = x_s − x_b), and at least one input:
    ``platform_acceleration`` [m/s²] and/or the drive, as ``command`` [V] or as the measured
    ``actuator_force`` [N] (k_u·u; used when there is no command). Optional extra columns use the
    simulator's signal names and units (:data:`activeseat.sim.SIGNAL_UNITS`), e.g.
    ``platform_displacement``, ``seat_acceleration``.

Column names are the simulator's signal names; units are SI and fixed per column
(:data:`COLUMN_UNITS`). Time is strictly increasing and uniformly sampled. Common other names
are accepted and renamed on loading (:data:`COLUMN_ALIASES`; e.g. ``force`` is the
``actuator_force`` of a ``plant`` log); an unknown column's error suggests the right name.

Empty, header-only and truncated files raise a ValueError naming the file.

Metadata is a JSON-serialisable dict with at least ``schema`` and ``format_version`` (1), plus
free keys such as ``sample_rate_hz``, ``provenance`` (how the data were made) and ``true_values``
(for synthetic logs).

File layouts:

CSV
    ``#``-comment lines first, one ``# key = <JSON value>`` per metadata key, then a header row of
    column names and the data rows (comma separated).
HDF5 (``.h5``/``.hdf5``)
    root attribute ``metadata`` (the JSON text) and one 1-D float dataset per column in the
    group ``/signals`` (``time`` float64; others float64 or float32), each with a ``unit``
    attribute.
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

FORMAT_VERSION = 1

#: The unit of every known column (SI).
COLUMN_UNITS: dict[str, str] = {
    "time": "s",
    "deformation": "m",
    "height": "m",
    "deformation_rate": "m/s",
    "force": "N",
    "platform_acceleration": "m/s²",
    "platform_velocity": "m/s",
    "platform_displacement": "m",
    "seat_displacement": "m",
    "seat_acceleration": "m/s²",
    "driver_acceleration": "m/s²",
    "command": "V",
    "actuator_force": "N",
    # Telemetry of the rig daemon activeseatd (cpp/device/telemetry_writer.hpp; docs/rig.md):
    # loop bookkeeping (integer counters, timestamps in ns, enum codes as numbers) and the
    # controller's internal signals.
    "cycle": "1",
    "sequence": "1",
    "t_scheduled_ns": "ns",
    "t_wake_ns": "ns",
    "t_host_ns": "ns",
    "t_device_ns": "ns",
    "latency_ns": "ns",
    "exec_ns": "ns",
    "missed_cycles": "1",
    "read_status": "1",
    "write_status": "1",
    "sample_status": "1",
    "last_command_seq": "1",
    "drive_enable": "1",
    "dac_counts": "1",
    "supervisor_state": "1",
    "faults": "1",
    "latched_faults": "1",
    "ramp_gain": "1",
    "controller_command": "V",
    "controller_status": "1",
    "rho": "1",
    "controller_deformation_rate": "m/s",
    "controller_acceleration": "m/s²",
    "controller_x3": "m/s²",
    "controller_x4": "m",
    "controller_command_unsaturated": "V",
    "controller_enable_gain": "1",
}

#: Required columns per schema, and the groups of which at least one column is required.
SCHEMAS: dict[str, dict[str, tuple[str, ...]]] = {
    "component": {"required": ("time", "force"), "any_of": ("deformation", "height")},
    "plant": {
        "required": ("time", "deformation"),
        "any_of": ("platform_acceleration", "command", "actuator_force"),
    },
}


class IncompleteLogWarning(UserWarning):
    """A rig log that its writer did not close: a ``.part`` file left by a daemon that was killed,
    or a file whose metadata says ``complete: false`` (full disk, crash). The rows up to the
    writer's last flush are loaded; the metadata key ``records`` says how many are valid."""


#: Other names of columns, per schema, renamed on loading (alias → column).
COLUMN_ALIASES: dict[str, dict[str, str]] = {
    "plant": {
        "force": "actuator_force",
        "x": "deformation",
        "displacement": "deformation",
        "acceleration": "platform_acceleration",
        "base_acceleration": "platform_acceleration",
        "u": "command",
        "t": "time",
    },
    "component": {
        "x": "deformation",
        "displacement": "deformation",
        "velocity": "deformation_rate",
        "rate": "deformation_rate",
        "t": "time",
    },
}


def _apply_aliases(data: pd.DataFrame, schema: str, origin: str) -> pd.DataFrame:
    aliases = COLUMN_ALIASES.get(schema, {})
    rename = {c: aliases[c] for c in data.columns if c in aliases}
    clash = [f"{a} → {c}" for a, c in rename.items() if c in data.columns]
    if clash:
        raise ValueError(
            f"{origin}: columns {', '.join(clash)}: both the alias and the column are present"
        )
    return data.rename(columns=rename) if rename else data


def _suggest(name: str) -> str:
    import difflib

    for aliases in COLUMN_ALIASES.values():
        if name in aliases:
            return f" (did you mean '{aliases[name]}'?)"
    close = difflib.get_close_matches(str(name), list(COLUMN_UNITS), n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


@dataclass
class RigLog:
    """One logged record: ``data`` (a DataFrame with one column per signal, units in
    ``data.attrs["units"]``), ``metadata`` (dict) and the ``path`` it came from.

    Unpacks as ``data, metadata = load_log(path)``.
    """

    data: pd.DataFrame
    metadata: dict[str, Any] = field(default_factory=dict)
    path: Path | None = None

    def __iter__(self):
        yield self.data
        yield self.metadata

    @property
    def schema(self) -> str:
        return self.metadata["schema"]

    @property
    def name(self) -> str:
        return self.path.name if self.path is not None else self.metadata.get("name", "log")

    def column(self, name: str) -> np.ndarray | None:
        """The column as a float array, or None if absent."""
        if name not in self.data.columns:
            return None
        return self.data[name].to_numpy(dtype=float)


def _check(data: pd.DataFrame, metadata: dict[str, Any], origin: str) -> None:
    schema = metadata.get("schema")
    if schema is None:
        raise ValueError(
            f"{origin}: no metadata 'schema' (a CSV log starts with a line "
            f"'# schema = \"plant\"' or '# schema = \"component\"')"
        )
    if schema not in SCHEMAS:
        raise ValueError(f"{origin}: metadata schema = {schema!r} (allowed: {', '.join(SCHEMAS)})")
    version = metadata.get("format_version", FORMAT_VERSION)
    if version != FORMAT_VERSION:
        raise ValueError(f"{origin}: format_version = {version!r} (supported: {FORMAT_VERSION})")
    # Unknown names first: a misspelt column is then named with a suggestion, not reported
    # as missing.
    unknown = [c for c in data.columns if c not in COLUMN_UNITS]
    if unknown:
        named = ", ".join(f"'{c}'{_suggest(c)}" for c in unknown)
        raise ValueError(f"{origin}: unknown column(s) {named} (known: {', '.join(COLUMN_UNITS)})")
    spec = SCHEMAS[schema]
    missing = [c for c in spec["required"] if c not in data.columns]
    if missing:
        raise ValueError(
            f"{origin}: missing column(s) {', '.join(missing)} for schema '{schema}' "
            f"(columns: {', '.join(map(str, data.columns))})"
        )
    if spec["any_of"] and not any(c in data.columns for c in spec["any_of"]):
        raise ValueError(
            f"{origin}: schema '{schema}' needs at least one of {', '.join(spec['any_of'])}"
        )
    units = metadata.get("units", {})
    for col, unit in units.items():
        if col in COLUMN_UNITS and unit != COLUMN_UNITS[col]:
            raise ValueError(
                f"{origin}: column '{col}' has unit '{unit}' (the schema's unit is "
                f"'{COLUMN_UNITS[col]}')"
            )
    for col in data.columns:
        if not pd.api.types.is_numeric_dtype(data[col]):
            raise ValueError(f"{origin}: column '{col}' is not numeric")


def _finish(data: pd.DataFrame, metadata: dict[str, Any], path: Path | None) -> RigLog:
    origin = str(path) if path is not None else "log"
    if metadata.get("schema") in SCHEMAS:
        data = _apply_aliases(data, metadata["schema"], origin)
    _check(data, metadata, origin)
    data = data.astype(float)
    data.attrs["units"] = {c: COLUMN_UNITS[c] for c in data.columns}
    return RigLog(data=data, metadata=dict(metadata), path=path)


def make_log(data: pd.DataFrame | dict[str, Any], metadata: dict[str, Any]) -> RigLog:
    """A RigLog from columns (DataFrame or dict of arrays) and metadata, checked against the
    schema (ValueError naming the problem)."""
    frame = pd.DataFrame(data).reset_index(drop=True)
    meta = {"format_version": FORMAT_VERSION, **metadata}
    return _finish(frame, meta, None)


def _read_csv(path: Path) -> RigLog:
    metadata: dict[str, Any] = {}
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a UTF-8 text CSV file") from None
    if not text.strip():
        raise ValueError(f"{path}: the file is empty (no metadata, header or data)")
    lines = text.splitlines()
    for lineno, line in enumerate(lines, start=1):
        if not line.startswith("#"):
            break
        body = line[1:].strip()
        if not body:
            continue
        key, sep, value = body.partition("=")
        if not sep:
            raise ValueError(f"{path}:{lineno}: metadata line without '=': {line.strip()}")
        try:
            metadata[key.strip()] = json.loads(value)
        except json.JSONDecodeError as exc:
            raise ValueError(f"{path}:{lineno}: metadata value is not JSON ({exc})") from None
    body = [(i, ln) for i, ln in enumerate(lines, start=1) if ln.strip() and not ln.startswith("#")]
    if not body:
        raise ValueError(f"{path}: only metadata lines, no header row and no data rows")
    # A log its writer did not close (kill -9, full disk) may end with a header only or with a
    # row cut short: the rows before it are what the writer flushed, and they are loaded.
    incomplete = metadata.get("complete") is False or path.suffix == ".part"
    header_fields = len(body[0][1].split(","))
    if len(body) == 1 and not incomplete:
        raise ValueError(f"{path}: a header row ({body[0][1].strip()}) but no data rows")
    rows = len(body) - 1
    last_no, last = body[-1]
    if rows and len(last.split(",")) != header_fields:
        if not incomplete:
            raise ValueError(
                f"{path}:{last_no}: {len(last.split(','))} of {header_fields} fields "
                "(truncated file?)"
            )
        rows -= 1
    try:
        data = pd.read_csv(path, comment="#", nrows=rows)
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise ValueError(f"{path}: not a readable CSV log ({exc})") from None
    data.columns = [str(c).strip() for c in data.columns]
    for name in data.columns:
        if not pd.api.types.is_numeric_dtype(data[name]):
            coerced = pd.to_numeric(data[name], errors="coerce")
            rows = np.flatnonzero(coerced.isna() & data[name].notna())
            if len(rows):
                bad = data[name].iloc[rows[0]]
                raise ValueError(
                    f"{path}: column '{name}' row {int(rows[0]) + 1} = {bad!r} is not a number"
                )
    return _finish(_valid_rows(data, metadata, path), metadata, path)


def _read_hdf5(path: Path) -> RigLog:
    import h5py

    if path.stat().st_size == 0:
        raise ValueError(f"{path}: the file is empty (0 bytes)")
    try:
        fh = h5py.File(path, "r")
    except OSError as exc:
        raise ValueError(
            f"{path}: not a readable HDF5 file (truncated or corrupt?): {exc}"
        ) from None
    try:
        with fh:
            return _read_hdf5_content(fh, path)
    except OSError as exc:
        raise ValueError(f"{path}: cannot read the HDF5 data (truncated file?): {exc}") from None


def _read_hdf5_content(fh, path: Path) -> RigLog:
    if "metadata" not in fh.attrs:
        raise ValueError(f"{path}: no 'metadata' attribute at the root")
    raw = fh.attrs["metadata"]
    try:
        metadata = json.loads(raw.decode() if isinstance(raw, bytes) else str(raw))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: the 'metadata' attribute is not JSON ({exc})") from None
    if "signals" not in fh:
        raise ValueError(f"{path}: no '/signals' group")
    group = fh["signals"]
    order = metadata.get("columns", list(group.keys()))
    columns = {}
    for name in order:
        if name not in group:
            raise ValueError(f"{path}: metadata lists column '{name}' missing in /signals")
        ds = group[name]
        unit = ds.attrs.get("unit")
        if isinstance(unit, bytes):
            unit = unit.decode()
        if unit is not None and name in COLUMN_UNITS and unit != COLUMN_UNITS[name]:
            raise ValueError(
                f"{path}: column '{name}' has unit '{unit}' (the schema's unit is "
                f"'{COLUMN_UNITS[name]}')"
            )
        columns[name] = np.asarray(ds[()], dtype=float)
    if not columns:
        raise ValueError(f"{path}: the '/signals' group has no datasets")
    lengths = {len(v) for v in columns.values()}
    if len(lengths) > 1:
        raise ValueError(f"{path}: the /signals datasets have different lengths {sorted(lengths)}")
    if lengths == {0} and metadata.get("complete") is not False:
        raise ValueError(f"{path}: the /signals datasets are empty (no samples)")
    return _finish(_valid_rows(pd.DataFrame(columns), metadata, path), metadata, path)


def _valid_rows(data: pd.DataFrame, metadata: dict[str, Any], path: Path) -> pd.DataFrame:
    """The rows of an incomplete log (metadata ``complete: false``) that its metadata says are
    valid (``records``): rows past it belong to a flush that was cut short (a warning says so)."""
    if metadata.get("complete") is not False:
        return data
    records = metadata.get("records")
    if isinstance(records, bool) or not isinstance(records, int) or records < 0:
        return data
    reason = metadata.get("write_error") or "the writer did not close it"
    warnings.warn(
        f"{path}: incomplete log ({reason}); {min(records, len(data))} valid rows",
        IncompleteLogWarning,
        stacklevel=4,
    )
    if records < len(data):
        data = data.iloc[:records].reset_index(drop=True)
    return data


def rig_logs_dir() -> Path:
    """The folder of the shipped synthetic rig logs (``data/rig_logs``: installed copy inside
    the package first, then the repository's)."""
    from activeseat.params import data_dir

    return data_dir() / "rig_logs"


def shipped_logs() -> list[str]:
    """File names of the shipped synthetic rig logs (see tools/make_rig_logs.py)."""
    folder = rig_logs_dir()
    if not folder.is_dir():
        return []
    return sorted(p.name for p in folder.iterdir() if p.suffix.lower() in (".csv", ".h5", ".hdf5"))


def load_log(path: str | Path) -> RigLog:
    """Loads a rig log (``.csv``, ``.h5`` or ``.hdf5``) into a :class:`RigLog` — a DataFrame of
    the columns plus the metadata; ``data, meta = load_log(path)`` also works. A bare file name
    that is not an existing file but one of :func:`shipped_logs` loads the shipped log. Raises
    ValueError for an unknown format or schema, missing or unknown columns, wrong units or
    non-numeric data. NaN values and bad time bases are left for the fits to report.

    A ``<name>.part`` file (the CSV log of a daemon that was killed before ``stop_log``) and a
    log whose metadata says ``complete: false`` load with an :class:`IncompleteLogWarning`: the
    rows up to the daemon's last flush, as many as the metadata's ``records``."""
    path = Path(path)
    if not path.is_file() and path.parent == Path(".") and path.name in shipped_logs():
        path = rig_logs_dir() / path.name
    if not path.is_file():
        raise ValueError(f"log file not found: {path}")
    suffix = path.suffix.lower()
    if suffix == ".part":
        suffix = Path(path.stem).suffix.lower()
        warnings.warn(
            f"{path}: a part file (its writer was stopped before closing it); loading it as "
            f"'{suffix or '?'}'",
            IncompleteLogWarning,
            stacklevel=2,
        )
    if suffix == ".csv":
        return _read_csv(path)
    if suffix in (".h5", ".hdf5"):
        return _read_hdf5(path)
    raise ValueError(f"{path}: unknown log format '{suffix}' (use .csv, .h5 or .hdf5)")


def _json_default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def save_log(
    path: str | Path,
    log: RigLog | pd.DataFrame | dict[str, Any],
    metadata: dict[str, Any] | None = None,
    *,
    float_format: str = "%.9g",
    compression: str | None = "gzip",
    signal_dtype: str = "float64",
) -> Path:
    """Writes a log as CSV or HDF5 (by the file suffix), after checking it against the schema.

    ``log`` is a RigLog, or columns with ``metadata``. CSV numbers use ``float_format``; HDF5
    datasets use ``compression`` (gzip, lossless) and shuffle; ``time`` is always float64, the
    other columns ``signal_dtype`` ("float64", or "float32": half the size, relative rounding
    6e-8, far below sensor noise).
    """
    if not isinstance(log, RigLog):
        log = make_log(log, metadata or {})
    elif metadata:
        log = make_log(log.data, {**log.metadata, **metadata})
    path = Path(path)
    meta = {"format_version": FORMAT_VERSION, **log.metadata}
    meta["units"] = {c: COLUMN_UNITS[c] for c in log.data.columns}
    meta["columns"] = list(log.data.columns)
    suffix = path.suffix.lower()
    if suffix == ".csv":
        lines = [
            f"# {k} = {json.dumps(v, default=_json_default, ensure_ascii=False)}"
            for k, v in meta.items()
        ]
        with path.open("w", encoding="utf-8", newline="") as fh:
            fh.write("\n".join(lines) + "\n")
            log.data.to_csv(fh, index=False, float_format=float_format, lineterminator="\n")
    elif suffix in (".h5", ".hdf5"):
        import h5py

        with h5py.File(path, "w") as fh:
            fh.attrs["metadata"] = json.dumps(meta, default=_json_default, ensure_ascii=False)
            group = fh.create_group("signals")
            for col in log.data.columns:
                dtype = "float64" if col == "time" else signal_dtype
                values = log.data[col].to_numpy(dtype=dtype)
                kwargs = {}
                if compression and len(values) > 1:
                    kwargs = {"compression": compression, "shuffle": True}
                ds = group.create_dataset(col, data=values, **kwargs)
                ds.attrs["unit"] = COLUMN_UNITS[col]
    else:
        raise ValueError(f"{path}: unknown log format '{suffix}' (use .csv, .h5 or .hdf5)")
    return path


def sample_rate_hz(log: RigLog) -> float:
    """The mean sample rate of a log [Hz] (NaN for fewer than two samples)."""
    t = log.column("time")
    if t is None or len(t) < 2:
        return math.nan
    return (len(t) - 1) / float(t[-1] - t[0])
