"""Running a study: chunks of its axes evaluated on threads (default: every core) or on a Dask
cluster, written to Zarr as they finish; a study restarted with the same output skips the chunks
already written.

The store is written so that a run killed at any moment leaves it resumable: its template (every
variable, the study's fingerprint and the chunk bookkeeping) is written into a folder beside it
and renamed into place whole, a chunk counts as done only once its values are written, and one
run at a time holds the store (a lock file beside it, released by the system when the process
ends, however it ends).
"""

from __future__ import annotations

import itertools
import json
import os
import shutil
import socket
import sys
import time
import warnings
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np

from cdpr import _core
from cdpr._checks import shown_path
from cdpr.analysis.grid import Grid
from cdpr.analysis.workspace import _UNITS
from cdpr.studies.config import Study, StudyError
from cdpr.studies.evaluate import Region, evaluate_region, output_variables
from cdpr.studies.parameters import PARAMETERS

__all__ = ["StudyResult", "TABLE_FORMATS", "check_table_path", "run_study", "chunk_shape"]

#: The table formats :meth:`StudyResult.to_table` writes, by file suffix (Parquet needs pyarrow).
TABLE_FORMATS: tuple[str, ...] = (".csv", ".parquet")

_TARGET_SECONDS = 0.3  # work per chunk: long enough to hide the scheduling, short enough to balance


def chunk_shape(shape: tuple[int, ...], cases: int) -> tuple[int, ...]:
    """The chunk: whole trailing dimensions while they hold at most ``cases`` cases, part of the
    next one, 1 along the rest (so every chunk is a rectangular region of the study).

    Parameters
    ----------
    shape : tuple of int
        The study's shape (:attr:`Study.shape`).
    cases : int
        The most cases a chunk should hold (a chunk holds at least one).

    Returns
    -------
    tuple of int
        The chunk's size along each dimension of ``shape``.

    Examples
    --------
    >>> from cdpr.studies import chunk_shape
    >>> chunk_shape((2, 4, 4), 10), chunk_shape((2, 4, 4), 100), chunk_shape((2, 4, 4), 1)
    ((1, 2, 4), (2, 4, 4), (1, 1, 1))
    """
    out = [1] * len(shape)
    inner = 1
    for d in range(len(shape) - 1, -1, -1):
        if inner * shape[d] <= cases:
            out[d] = shape[d]
            inner *= shape[d]
        else:
            out[d] = max(1, cases // inner)
            break
    return tuple(out)


def _regions(shape: tuple[int, ...], chunk: tuple[int, ...]) -> list[Region]:
    starts = [range(0, n, c) for n, c in zip(shape, chunk)]
    return [tuple(slice(s, min(s + c, n)) for s, c, n in zip(start, chunk, shape)) for start in itertools.product(*starts)]


@dataclass(frozen=True)
class StudyResult:
    """What :func:`run_study` did: the dataset (opened from the Zarr store when there is one,
    without the store's bookkeeping), where it is, and how many chunks were computed now and
    skipped as already written."""

    dataset: Any
    path: Path | None
    computed: int
    skipped: int
    chunks: int

    def to_table(self, path: str | os.PathLike) -> Path:
        """The dataset as a table, one row per case: the study's dimensions, the positions'
        coordinates, then the variables, in the study's order.

        Parameters
        ----------
        path : str or os.PathLike
            A ``.csv`` or ``.parquet`` file (:data:`TABLE_FORMATS`).

        Returns
        -------
        Path
            ``path``.

        Raises
        ------
        StudyError
            For another suffix, or Parquet without pyarrow (:func:`check_table_path`).

        Examples
        --------
        >>> import tempfile, cdpr
        >>> from cdpr.studies import Study, run_study
        >>> robot = cdpr.load_robot("planar5")
        >>> result = run_study(Study(robot, [robot.home_pose[:2]], axes={"t_max": [50.0, 100.0]}))
        >>> path = result.to_table(f"{tempfile.mkdtemp()}/t.csv")
        >>> path.read_text().splitlines()[0]
        't_max,point,x,z,feasible,margin,status_code,limiting_wrench'
        """
        path = check_table_path(path)
        ds = self.dataset
        frame = ds.to_dataframe().reset_index()
        coords = [c for c in ds.coords if c not in ds.dims]
        frame = frame[[*ds.feasible.dims, *coords, *ds.data_vars]]
        if path.suffix.lower() == ".parquet":
            frame.to_parquet(path, index=False)
        else:
            frame.to_csv(path, index=False)
        return path


def check_table_path(path: str | os.PathLike) -> Path:
    """``path`` as a table :meth:`StudyResult.to_table` can write: a suffix of
    :data:`TABLE_FORMATS` (and pyarrow for Parquet). For a caller that checks before the work.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    Path

    Raises
    ------
    StudyError
        For another suffix (no other format is written), or Parquet without pyarrow.

    Examples
    --------
    >>> from cdpr.studies import StudyError, check_table_path
    >>> check_table_path("t.csv").name
    't.csv'
    >>> try:
    ...     check_table_path("t.xlsx")
    ... except StudyError as e:
    ...     print(e)
    table t.xlsx: cannot write .xlsx (the formats: .csv, .parquet)
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in TABLE_FORMATS:
        what = suffix or "a file without an extension"
        raise StudyError(f"table {shown_path(p)}: cannot write {what} (the formats: {', '.join(TABLE_FORMATS)})")
    if suffix == ".parquet":
        try:
            import pyarrow  # noqa: F401
        except ImportError:  # pragma: no cover - the studies extra is installed in CI
            raise StudyError(f"table {shown_path(p)}: a Parquet table needs pyarrow: pip install 'cdpr[studies]' "
                             "(or write .csv)") from None
    return p


class _Progress:
    """A one-line progress bar on stderr."""

    def __init__(self, total: int, done: int) -> None:
        self.total, self.done, self.start = total, done, time.perf_counter()
        self.show()

    def show(self) -> None:
        width = 30
        filled = int(width * self.done / max(self.total, 1))
        sys.stderr.write(f"\r[{'#' * filled}{' ' * (width - filled)}] {self.done}/{self.total} chunks "
                         f"{time.perf_counter() - self.start:6.1f} s")
        sys.stderr.flush()

    def step(self) -> None:
        self.done += 1
        self.show()
        if self.done == self.total:
            sys.stderr.write("\n")


def _coords(study: Study) -> dict[str, Any]:
    coords: dict[str, Any] = {name: values for name, values in study.axes.items()}
    if isinstance(study.positions, Grid):
        coords.update(zip(study.position_dims, study.positions.axes))
    else:
        from cdpr.analysis.grid import translation_names

        for j, name in enumerate(translation_names(study.robot.motion_pattern)):
            coords[name] = ("point", study.positions[:, j])
    return coords


def _attrs(study: Study) -> dict[str, Any]:
    """What the dataset is (the same whatever ran it: no chunking, threads or timing)."""
    return {"study": study.fingerprint(), "description": study.description, "robot": study.robot.name,
            "motion_pattern": study.robot.motion_pattern, "status_names": list(_core.STATUSES),
            "quantities": list(study.quantities)}


def _variable_attrs(study: Study, name: str) -> dict[str, str]:
    if name in study.axes:
        return {"units": PARAMETERS[name].unit, "long_name": PARAMETERS[name].description}
    if name == "status_code":
        return {"flag_values": list(range(len(_core.STATUSES))), "flag_meanings": " ".join(_core.STATUSES)}
    if name.startswith("closed_loop_displacement"):
        return {"units": "m"}
    if name == "closed_loop_reduction":
        return {"units": "%"}
    if name == "closed_loop_ok":
        return {"long_name": "both closed-loop runs free of events that void the steady displacement (saturation, "
                             "slack, failed solves)"}
    if name == "closed_loop_peak_over_t_max":
        return {"units": "N", "long_name": "the largest cable tension minus its t_max over both runs (positive: "
                                           "the transient overshoots t_max)"}
    return {"units": _UNITS[name]} if name in _UNITS else {}


def _template(study: Study, chunk: tuple[int, ...], regions: list[Region], sample: dict[str, np.ndarray]) -> Any:
    import dask.array as da
    import xarray as xr

    data = {}
    for name in output_variables(study):
        dtype = sample[name].dtype
        fill = np.nan if dtype.kind == "f" else (False if dtype.kind == "b" else -1)
        data[name] = (study.dims, da.full(study.shape, fill, dtype=dtype, chunks=chunk), _variable_attrs(study, name))
    data["chunk_done"] = (("chunk",), da.zeros(len(regions), dtype=np.int8, chunks=1),
                          {"chunk_shape": list(chunk), "long_name": "1 once the chunk's values are written (the "
                           "store's bookkeeping for resuming; not part of the results)"})
    ds = xr.Dataset(data, coords=_coords(study), attrs=_attrs(study))
    for name in study.axes:
        ds[name].attrs.update(_variable_attrs(study, name))
    return ds


def _write(path: Path, study: Study, index: int, region: Region, values: dict[str, np.ndarray]) -> None:
    import xarray as xr

    part = xr.Dataset({k: (study.dims, v) for k, v in values.items()})
    part.to_zarr(path, region=dict(zip(study.dims, region)), mode="r+", consolidated=False)
    xr.Dataset({"chunk_done": (("chunk",), np.ones(1, dtype=np.int8))}).to_zarr(
        path, region={"chunk": slice(index, index + 1)}, mode="r+", consolidated=False)


def _chunk_cases(study: Study) -> tuple[int, dict[str, np.ndarray]]:
    """Cases per chunk for about _TARGET_SECONDS of work, timed on a small probe region."""
    probe_shape = chunk_shape(study.shape, 1 if "closed_loop" in study.quantities else 64)
    region = tuple(slice(0, c) for c in probe_shape)
    start = time.perf_counter()
    sample = evaluate_region(study, region)
    per_case = (time.perf_counter() - start) / int(np.prod(probe_shape))
    cases = study.chunk_cases or int(np.clip(_TARGET_SECONDS / max(per_case, 1e-9), 1, 1_000_000))
    return cases, sample


def _scheduler(scheduler: Any, threads: int) -> tuple[Callable[[Study, list[tuple[int, Region]]], Iterator], Any]:
    """A function that yields (index, values) for each chunk as it finishes, and a closer."""
    if scheduler in (None, "threads"):
        def local(study: Study, todo: list[tuple[int, Region]]) -> Iterator:
            if threads == 1:
                for i, r in todo:
                    yield i, evaluate_region(study, r)
                return
            ex = ThreadPoolExecutor(max_workers=threads)
            try:
                pending = {ex.submit(evaluate_region, study, r): i for i, r in todo}
                while pending:
                    done, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for f in done:
                        yield pending.pop(f), f.result()
            finally:  # interrupted: the chunks not started are dropped, not run to the end
                ex.shutdown(wait=True, cancel_futures=True)
        return local, None
    try:
        from distributed import Client, as_completed
    except ImportError as e:  # pragma: no cover - the studies extra is installed in CI
        raise ImportError("scheduler='dask' needs dask.distributed: pip install 'cdpr[studies]'") from e
    own = not isinstance(scheduler, Client)
    if isinstance(scheduler, Client):
        client = scheduler
    elif scheduler == "dask":
        client = Client(n_workers=threads, threads_per_worker=1, processes=True, dashboard_address=None)
    elif isinstance(scheduler, str):
        try:
            client = Client(scheduler, timeout=10)
        except OSError as e:
            raise StudyError(f"scheduler: cannot reach a Dask scheduler at {scheduler!r} ({e})") from None
    else:
        raise StudyError(f"scheduler: expected 'threads', 'dask', a scheduler address or a distributed.Client, got {scheduler!r}")

    def remote(study: Study, todo: list[tuple[int, Region]]) -> Iterator:
        shared = client.scatter(study, broadcast=True, hash=False)  # a key of its own: another client may hold the same study
        futures = {client.submit(evaluate_region, shared, r, pure=False): i for i, r in todo}
        for f in as_completed(futures):
            yield futures[f], f.result()

    return remote, client if own else None


def run_study(study: Study, out: str | os.PathLike | None = None, *, scheduler: Any = None, threads: int | None = None,
              progress: bool | Callable[[int, int], None] = False, overwrite: bool = False) -> StudyResult:
    """Evaluates a study, chunk by chunk.

    Parameters
    ----------
    study : Study
    out : path, optional
        A Zarr store (a folder, e.g. ``study.zarr``) to write to as chunks finish; without it the
        dataset is built in memory. If the store holds the same study (its fingerprint), the
        chunks already written are skipped: an interrupted (or killed) study resumes. While it
        runs, the study holds a lock on the store (``.NAME.lock`` beside it): a second run on
        the same store is refused, naming the process that holds it.
    scheduler : None, "threads", "dask", an address or a distributed.Client
        Threads in this process (default; the C++ evaluation releases the GIL), a local Dask
        cluster of ``threads`` worker processes, or the Dask scheduler at an address
        ("tcp://host:8786"), or a client of one.
    threads : int, optional
        Threads (or local Dask workers); default: every core.
    progress : bool or callable
        True: a progress bar on stderr; a callable is called with (chunks done, chunks) after
        each chunk.
    overwrite : bool
        Replace a store that holds a different study or cannot be read (otherwise that is an
        error). A folder that is not a Zarr store is never removed.

    Returns
    -------
    StudyResult

    Raises
    ------
    StudyError
        For a store that holds another study (without ``overwrite``), is in use by another run,
        or is not a Zarr store, or an unknown scheduler.

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.studies import Study, run_study
    >>> robot = cdpr.load_robot("planar5")
    >>> study = Study(robot, cdpr.Grid.over_frame(robot, 5), axes={"t_max": [50.0, 100.0]})
    >>> ds = run_study(study).dataset
    >>> bool(ds.feasible.sel(t_max=100.0).sum() >= ds.feasible.sel(t_max=50.0).sum())
    True
    """
    from cdpr.model.robot import RobotWarning
    from cdpr.sim.simulate import SimulationWarning

    # One filter around every thread (evaluate_region's own catch_warnings is not thread-safe).
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RobotWarning)
        warnings.simplefilter("ignore", SimulationWarning)
        return _run_study(study, out, scheduler=scheduler, threads=threads, progress=progress, overwrite=overwrite)


def _run_study(study: Study, out: str | os.PathLike | None = None, *, scheduler: Any = None, threads: int | None = None,
               progress: bool | Callable[[int, int], None] = False, overwrite: bool = False) -> StudyResult:
    threads = (os.cpu_count() or 1) if threads is None else int(threads)
    if threads < 1:
        raise StudyError(f"threads: expected at least 1, got {threads}")
    if out is None:
        return _evaluate(study, None, scheduler, threads, progress, overwrite)
    path = Path(out)
    with _store_lock(path):
        return _evaluate(study, path, scheduler, threads, progress, overwrite)


def _evaluate(study: Study, path: Path | None, scheduler: Any, threads: int, progress: Any,
              overwrite: bool) -> StudyResult:
    existing = None if path is None else _existing_store(path, study, overwrite)
    if existing is not None:
        chunk = tuple(existing["chunk_done"].attrs["chunk_shape"])
        regions = _regions(study.shape, chunk)
        done = _done_chunks(path, len(regions))
    else:
        cases, sample = _chunk_cases(study)
        chunk = chunk_shape(study.shape, cases)
        regions = _regions(study.shape, chunk)
        done = np.zeros(len(regions), dtype=bool)
        if path is not None:
            _create_store(path, _template(study, chunk, regions, sample), len(regions))
    todo = [(i, r) for i, r in enumerate(regions) if not done[i]]
    skipped = len(regions) - len(todo)
    bar = _Progress(len(regions), skipped) if progress is True else None
    results: dict[int, dict[str, np.ndarray]] = {}
    run, closer = _scheduler(scheduler, threads)
    finished = skipped
    try:
        for index, values in run(study, todo):
            if path is not None:
                _write(path, study, index, regions[index], values)
            else:
                results[index] = values
            finished += 1
            if bar is not None:
                bar.step()
            elif callable(progress):
                progress(finished, len(regions))
    finally:
        if closer is not None:
            closer.close()
    if path is not None:
        dataset = _in_study_order(study, _open(path))
    else:
        dataset = _in_memory(study, regions, results)
    return StudyResult(dataset, path, len(todo), skipped, len(regions))


def _in_memory(study: Study, regions: list[Region], results: dict[int, dict[str, np.ndarray]]) -> Any:
    import xarray as xr

    arrays = {}
    first = next(iter(results.values()))
    for name in output_variables(study):
        a = np.empty(study.shape, dtype=first[name].dtype)
        for index, values in results.items():
            a[regions[index]] = values[name]
        arrays[name] = (study.dims, a, _variable_attrs(study, name))
    dataset = xr.Dataset(arrays, coords=_coords(study), attrs=_attrs(study))
    for name in study.axes:
        dataset[name].attrs.update(_variable_attrs(study, name))
    return dataset


def _in_study_order(study: Study, stored: Any) -> Any:
    """The stored dataset as the study describes it: its variables and coordinates in the
    study's order (a Zarr store lists them in any order), without the store's bookkeeping."""
    import xarray as xr

    coords = {name: stored.coords[name].variable for name in _coords(study)}
    return xr.Dataset({name: stored[name].variable for name in output_variables(study)}, coords=coords,
                      attrs=stored.attrs)


def _open(path: Path) -> Any:
    import xarray as xr

    return xr.open_zarr(path, consolidated=False)


def _beside(path: Path, what: str) -> Path:
    """A file or folder beside the store, hidden, named for it: the lock, the template being
    written, a replaced store being removed."""
    return path.with_name(f".{path.name}.{what}")


def _existing_store(path: Path, study: Study, overwrite: bool) -> Any:
    """The store at ``path`` if it holds this study (to resume), else None once nothing is in the
    way: a store of another study is removed with ``overwrite``, anything else is an error."""
    for leftover in (_beside(path, "partial"), _beside(path, "removing")):  # of a run that was killed
        if leftover.exists():
            shutil.rmtree(leftover)
    if not path.exists():
        return None
    if path.is_dir() and not any(path.iterdir()):
        path.rmdir()
        return None
    is_store = path.is_dir() and ((path / "zarr.json").is_file() or (path / ".zgroup").is_file())
    if not is_store:
        raise StudyError(f"out: {shown_path(path)} is not a Zarr store (a file or a folder of something else): "
                         "choose another output; it is not removed, even with overwrite")
    try:
        existing = _open(path)
    except Exception:  # noqa: BLE001 - anything unreadable is a damaged store
        existing = None
    same = existing is not None and existing.attrs.get("study") == study.fingerprint()
    if same and _complete(existing, study):
        return existing
    if not overwrite:
        what = "a damaged (or older) store of this study" if same else "another study" if existing is not None else \
            "an unreadable store"
        raise StudyError(f"out: {shown_path(path)} holds {what}: choose another output or pass overwrite=True "
                         "(--overwrite)")
    trash = _beside(path, "removing")
    os.replace(path, trash)  # the store is gone at once; its files go next
    shutil.rmtree(trash)
    return None


def _done_chunks(path: Path, chunks: int) -> np.ndarray:
    """Which chunks are written, read one at a time: the flag of a chunk whose writing was cut
    short (a killed run) may not decode, and that chunk is then simply not done."""
    import zarr

    flags = zarr.open_array(store=os.fspath(path), path="chunk_done", mode="r")
    try:
        return np.asarray(flags[:], dtype=bool)  # all at once, as nearly always
    except Exception:  # noqa: BLE001 - a damaged flag: find which, one at a time
        pass
    done = np.zeros(chunks, dtype=bool)
    for i in range(chunks):
        try:
            done[i] = bool(flags[i])
        except Exception:  # noqa: BLE001 - a truncated chunk file: any decoding error
            done[i] = False
    return done


def _complete(stored: Any, study: Study) -> bool:
    """Whether a store of the study has every variable and its bookkeeping."""
    names = ["chunk_done", *output_variables(study)]
    return all(n in stored for n in names) and "chunk_shape" in stored["chunk_done"].attrs


def _create_store(path: Path, template: Any, chunks: int) -> None:
    """The template written beside the store and renamed into place: the store appears whole,
    fingerprint and bookkeeping included, or not at all."""
    import xarray as xr

    partial = _beside(path, "partial")
    template.to_zarr(partial, compute=False, mode="w", consolidated=False)
    # chunk_done written out now: an array chunk that was never written reads as the fill value,
    # which must not be taken for a finished chunk
    xr.Dataset({"chunk_done": (("chunk",), np.zeros(chunks, dtype=np.int8))}).to_zarr(
        partial, region={"chunk": slice(0, chunks)}, mode="r+", consolidated=False)
    os.replace(partial, path)


@contextmanager
def _store_lock(path: Path) -> Iterator[None]:
    """One run at a time on a store: an exclusive lock on a file beside it (the system releases it
    when the process ends, however it ends), holding who has it for the next run's message."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - no advisory locks (Windows): no lock is taken
        yield
        return
    lock = _beside(path, "lock")
    lock.parent.mkdir(parents=True, exist_ok=True)
    while True:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 4096).decode(errors="replace")
            os.close(fd)
            raise StudyError(f"out: {shown_path(path)} is in use by another run ({_holder(holder)}): wait for it to "
                             "finish or stop it") from None
        except OSError as e:  # a file system without locks (some network ones): run, and say so
            os.close(fd)
            warnings.warn(f"out: {shown_path(path)}: the store cannot be locked ({os.strerror(e.errno)}): a second "
                          "run on it at the same time would not be stopped", UserWarning, stacklevel=4)
            yield
            return
        try:
            same_file = os.stat(lock).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same_file = False
        if same_file:
            break
        os.close(fd)  # the previous holder removed the file after this run opened it: lock the new one
    try:
        info = {"pid": os.getpid(), "host": socket.gethostname(), "started": time.strftime("%Y-%m-%d %H:%M:%S %z")}
        os.ftruncate(fd, 0)
        os.write(fd, json.dumps(info).encode())
        yield
    finally:
        os.unlink(lock)
        os.close(fd)


def _holder(text: str) -> str:
    try:
        info = json.loads(text)
        return f"pid {info['pid']} on {info['host']}, started {info['started']}"
    except (ValueError, KeyError, TypeError):
        return "it is starting"
