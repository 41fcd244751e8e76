"""The results folder of a study: manifest, lock, chunk files, the final table.

The client writes every finished chunk to ``chunk-<k>.parquet``, atomically (a temporary
file, then a rename), so a file that exists is complete. A study started again on the same
folder skips the chunks it finds; the manifest guards against mixing studies (a different
seed, dispersion, parameter set or step); a lock refuses a second writer.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
from pathlib import Path

import numpy as np

from ..core.atomicio import atomic_open
from ..core.jsonsafe import dump_json
from ..params import Parameters
from .study import Study, _comparable

__all__ = ["default_out_dir", "load_results", "StudyFolderBusy"]

#: Parent of the default results folders (one subfolder per study, see default_out_dir).
RESULTS_ROOT = "montecarlo-results"
MANIFEST = "manifest.json"
LOCK = ".lock"
RESULTS = "results.parquet"


class StudyFolderBusy(ValueError):
    """Another process is writing the study folder (its lock is held)."""


def _chunk_path(out_dir: Path, k: int) -> Path:
    return out_dir / f"chunk-{k:05d}.parquet"


def _chunk_complete(path: Path, expected: np.ndarray) -> bool:
    import pyarrow.parquet as pq

    if not path.exists():
        return False
    try:
        got = pq.read_table(path, columns=["run_index"]).column("run_index").to_numpy()
    except Exception:  # noqa: BLE001 - unreadable: compute the chunk again
        return False
    return got.shape == expected.shape and bool(np.all(got == expected))


def _write_parquet(frame, path: Path):
    with atomic_open(path, "wb") as handle:
        frame.to_parquet(handle, engine="pyarrow", index=False)


def _prepare_out_dir(out_dir: Path, study: Study, overwrite: bool):
    out_dir.mkdir(parents=True, exist_ok=True)
    manifest = study.manifest()
    path = out_dir / MANIFEST
    if not path.exists() and not overwrite and any(out_dir.glob("chunk-*.parquet")):
        raise ValueError(f"out_dir: {out_dir} holds chunk files but no manifest; use overwrite")
    if path.exists() and not overwrite:
        try:
            old = json.loads(path.read_text())
        except ValueError:
            raise ValueError(f"{path}: unreadable manifest; remove it or pass overwrite") from None
        for key in ("format", "seed", "chunk_size", "dt_s", "max_step_s", "params", "dispersions"):
            if _comparable(old.get(key)) != _comparable(manifest[key]):
                raise ValueError(
                    f"out_dir: {out_dir} holds a study with a different {key}; "
                    "use another folder or overwrite"
                )
    # Temporary files of a writer that was killed mid-write (chunks, results, manifest);
    # the caller holds the folder's lock, so no live writer owns them.
    stale = list(out_dir.glob(".*.tmp"))
    if overwrite:
        stale += list(out_dir.glob("chunk-*.parquet")) + [out_dir / RESULTS]
    for p in stale:
        with contextlib.suppress(FileNotFoundError):
            p.unlink()
    dump_json(manifest, path)


def default_out_dir(study: Study, runs: int) -> Path:
    """The default folder of a study: ``montecarlo-results/<set>-seed<S>-runs<N>-<hash>``.

    ``<hash>`` is :meth:`Study.fingerprint` (parameters, dispersions, steps, chunk
    size), so two different studies never share a default folder and the same command
    resumes its own.
    """
    name = "".join(c if c.isalnum() or c in "-_." else "_" for c in study.params.name)
    return Path(RESULTS_ROOT) / f"{name}-seed{study.seed}-runs{runs}-{study.fingerprint()}"


@contextlib.contextmanager
def _folder_lock(out_dir: Path):
    """Hold an exclusive lock on the study folder; a second writer is refused.

    ``fcntl.flock`` on ``out_dir/.lock`` (``msvcrt.locking`` on Windows): the system
    releases it when the holder exits, killed or not, so a stale lock never blocks a
    resume.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    handle = open(out_dir / LOCK, "a+")  # noqa: SIM115 - held for the whole study
    try:
        try:
            _lock_file(handle)
        except OSError:
            handle.seek(0)
            holder = handle.read().strip() or "another process"
            raise StudyFolderBusy(
                f"out_dir: {out_dir} is in use by a running study ({holder}); wait for it "
                "to finish or use another folder"
            ) from None
        handle.seek(0)
        handle.truncate()
        handle.write(f"pid {os.getpid()}")
        handle.flush()
        yield
    finally:
        handle.close()


def _lock_file(handle):
    """Take an exclusive, non-blocking lock on an open file (OSError when held)."""
    try:
        import fcntl
    except ImportError:  # Windows
        import msvcrt

        handle.seek(0)
        msvcrt.locking(handle.fileno(), msvcrt.LK_NBLCK, 1)
        return
    fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)


def _collect(out_dir: Path, study: Study, runs: int, n_chunks: int):
    """The chunk files in run order; (table, complete) with every run checked once."""
    import pandas as pd

    frames = []
    for k in range(n_chunks):
        path = _chunk_path(out_dir, k)
        if _chunk_complete(path, study.chunk_runs(k, runs)):
            frames.append(pd.read_parquet(path))
    if not frames:
        return pd.DataFrame(), False
    table = pd.concat(frames, ignore_index=True).sort_values("run_index", kind="stable")
    table = table.reset_index(drop=True)
    idx = table["run_index"].to_numpy()
    if np.unique(idx).size != idx.size:
        raise RuntimeError(f"{out_dir}: a run index appears twice among the chunk files")
    return table, bool(idx.size == runs and np.array_equal(idx, np.arange(runs)))


def load_results(out_dir):
    """Re-open a finished study from its folder (manifest and ``results.parquet``)."""
    import pandas as pd

    from .dispersions import Dispersions as _D
    from .results import MonteCarloResult

    out_dir = Path(out_dir)
    try:
        manifest = json.loads((out_dir / MANIFEST).read_text())
        table = pd.read_parquet(out_dir / RESULTS)
    except (OSError, ValueError) as exc:
        raise ValueError(f"out_dir: {out_dir} holds no finished study ({exc})") from None
    params = Parameters.from_dict(manifest["params"], name="manifest")
    return MonteCarloResult(
        table=table,
        runs=len(table),
        seed=manifest["seed"],
        engine={"kind": "loaded", "workers": 0},
        dispersions=_D.from_dict(manifest["dispersions"], where=str(out_dir / MANIFEST)),
        params=params,
        results_path=out_dir / RESULTS,
        out_dir=out_dir,
        complete=True,
        chunks={"computed": 0, "reused": math.ceil(len(table) / manifest["chunk_size"])},
        elapsed_s=0.0,
        integration={"dt_s": manifest["dt_s"], "max_step_s": manifest["max_step_s"]},
    )
