"""Storage and the study loop: Parquet parts, their metadata, loading and resuming.

Results are a tidy pandas DataFrame, one row per run, written batch by batch as Parquet parts in
the ``parts/`` folder of the output folder (so ``pandas.read_parquet(out / "parts")`` reads them
all) with the study and the versions in the file metadata (a part is written to a hidden
temporary name and renamed, so it is whole or absent). :func:`run_study` runs a study on an
executor; started again on the same folder it skips the runs already there (resume after
interruption) and refuses a folder holding another study.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from activeseat import __version__
from activeseat.campaign.executors import Executor, make_executor
from activeseat.campaign.study import Study, StudyError, expand, load_study, validate_study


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


#: The folder of the Parquet parts inside a campaign's output folder.
PARTS = "parts"


def _part_files(out: Path) -> list[Path]:
    """The parts of ``out``: ``parts/part-*.parquet``, then those of a folder written before the
    parts moved to ``parts/`` (its top level)."""
    return sorted((out / PARTS).glob("part-*.parquet")) + sorted(out.glob("part-*.parquet"))


def _write_part(out: Path, study: Study, rows: list[dict], index: int) -> None:
    import pandas as pd
    import pyarrow as pa
    import pyarrow.parquet as pq

    folder = out / PARTS
    folder.mkdir(exist_ok=True)
    table = pa.Table.from_pandas(pd.DataFrame(rows), preserve_index=False)
    table = table.replace_schema_metadata({**(table.schema.metadata or {}), **_metadata(study)})
    tmp = folder / f".part-{index:06d}.parquet.tmp"  # hidden: dataset readers skip it
    pq.write_table(table, tmp)
    tmp.rename(folder / f"part-{index:06d}.parquet")  # atomic: a part is whole or absent


class CampaignResults(NamedTuple):
    """The results stored in a campaign folder (:func:`load_results`); unpacks as
    ``frame, study``."""

    frame: Any  #: pandas DataFrame, one row per run, sorted by run_id (empty if none)
    study: dict | None  #: the study the results belong to (None if the folder has none)


def load_results(out: str | Path) -> CampaignResults:
    """The results stored in a campaign folder.

    Parameters
    ----------
    out : str or Path
        The folder given to :func:`run_study`.

    Returns
    -------
    CampaignResults
        ``.frame`` (a DataFrame sorted by run_id) and ``.study`` (a dict).
    """
    import pandas as pd
    import pyarrow.parquet as pq

    out = Path(out)
    parts = _part_files(out)
    if not parts:
        return CampaignResults(pd.DataFrame(), None)
    meta = pq.read_schema(parts[0]).metadata or {}
    study = json.loads(meta[b"activeseat.study"]) if b"activeseat.study" in meta else None
    df = pd.concat([pd.read_parquet(p) for p in parts], ignore_index=True)
    return CampaignResults(df.sort_values("run_id", kind="stable").reset_index(drop=True), study)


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
    """Run (or resume) a robustness study.

    Parameters
    ----------
    study : Study, dict, str or Path
        The study, or its TOML file.
    out : str or Path, optional
        Folder for the results: finished batches are written to ``out/parts/`` as Parquet
        parts, runs already there are skipped (resume); a folder holding another study is
        refused (StudyError, a ValueError).
    executor : str or Executor, optional
        "serial", "threads", "local" (process pool), "dask" or "ray".
    address, workers : optional
        The Dask/Ray scheduler address; the number of local workers.
    progress : bool, optional
        Show a progress bar (``tqdm.auto``).
    max_batches : int, optional
        Stop after that many batches (an interruption, for tests).

    Returns
    -------
    CampaignResult
        ``results`` (one row per run), ``study``, ``ran``, ``skipped``, ``wall_s``.
    """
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
    first_part = len(_part_files(out_path)) if out_path is not None else 0
    ex = executor if isinstance(executor, Executor) else make_executor(executor, address, workers)
    bar = None
    if progress:
        from tqdm.auto import tqdm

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
