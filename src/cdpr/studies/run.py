"""Running a study: chunks of its axes evaluated on threads (default: every core) or on a Dask
cluster, written to Zarr as they finish; a study restarted with the same output skips the chunks
already written."""

from __future__ import annotations

import itertools
import os
import sys
import time
import warnings
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np

from cdpr import _core
from cdpr.analysis.grid import Grid
from cdpr.analysis.workspace import _UNITS
from cdpr.studies.config import Study, StudyError
from cdpr.studies.evaluate import Region, evaluate_region, output_variables
from cdpr.studies.parameters import PARAMETERS

__all__ = ["StudyResult", "run_study", "chunk_shape"]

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
    """What :func:`run_study` did: the dataset (opened from the Zarr store when there is one),
    where it is, and how many chunks were computed now and skipped as already written."""

    dataset: Any
    path: Path | None
    computed: int
    skipped: int
    chunks: int

    def to_table(self, path: str | os.PathLike) -> Path:
        """The dataset as a table, one row per case (Parquet for ``.parquet``, else CSV)."""
        path = Path(path)
        frame = self.dataset.drop_vars("chunk_done", errors="ignore").to_dataframe().reset_index()
        frame = frame[[c for c in frame.columns if c != "chunk"]]
        if path.suffix == ".parquet":
            try:
                import pyarrow  # noqa: F401
            except ImportError as e:  # pragma: no cover - the studies extra is installed in CI
                raise ImportError("a Parquet table needs pyarrow: pip install 'cdpr[studies]' (or write .csv)") from e
            frame.to_parquet(path, index=False)
        else:
            frame.to_csv(path, index=False)
        return path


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


def _attrs(study: Study, chunk: tuple[int, ...]) -> dict[str, Any]:
    return {"study": study.fingerprint(), "description": study.description, "robot": study.robot.name,
            "motion_pattern": study.robot.motion_pattern, "chunk_shape": list(chunk),
            "status_names": list(_core.STATUSES), "quantities": list(study.quantities)}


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
        return {"long_name": "both closed-loop runs free of events (saturation, slack, failed solves)"}
    return {"units": _UNITS[name]} if name in _UNITS else {}


def _template(study: Study, chunk: tuple[int, ...], regions: list[Region], sample: dict[str, np.ndarray]) -> Any:
    import dask.array as da
    import xarray as xr

    data = {}
    for name in output_variables(study):
        dtype = sample[name].dtype
        fill = np.nan if dtype.kind == "f" else (False if dtype.kind == "b" else -1)
        data[name] = (study.dims, da.full(study.shape, fill, dtype=dtype, chunks=chunk), _variable_attrs(study, name))
    data["chunk_done"] = (("chunk",), da.zeros(len(regions), dtype=np.int8, chunks=1))
    ds = xr.Dataset(data, coords=_coords(study), attrs=_attrs(study, chunk))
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
            with ThreadPoolExecutor(max_workers=threads) as ex:
                pending = {ex.submit(evaluate_region, study, r): i for i, r in todo}
                while pending:
                    done, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for f in done:
                        yield pending.pop(f), f.result()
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
        chunks already written are skipped: an interrupted study resumes.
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
        Replace a store that holds a different study (otherwise that is an error).

    Returns
    -------
    StudyResult

    Raises
    ------
    StudyError
        For a store that holds another study (without ``overwrite``), or an unknown scheduler.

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
    import xarray as xr

    threads = (os.cpu_count() or 1) if threads is None else int(threads)
    if threads < 1:
        raise StudyError(f"threads: expected at least 1, got {threads}")
    path = None if out is None else Path(out)
    existing = None
    if path is not None and path.exists():
        try:
            existing = xr.open_zarr(path, consolidated=False)
        except Exception:  # noqa: BLE001 - anything unreadable is not a study store
            existing = None
        if existing is None or existing.attrs.get("study") != study.fingerprint():
            if not overwrite:
                raise StudyError(f"out: {os.fspath(path)!r} holds {'another study' if existing is not None else 'something else'}"
                                 f": choose another output or pass overwrite=True (--overwrite)")
            import shutil

            shutil.rmtree(path)
            existing = None
    if existing is not None:
        chunk = tuple(existing.attrs["chunk_shape"])
        regions = _regions(study.shape, chunk)
        done = np.asarray(existing["chunk_done"].values, dtype=bool)
        sample = None
    else:
        cases, sample = _chunk_cases(study)
        chunk = chunk_shape(study.shape, cases)
        regions = _regions(study.shape, chunk)
        done = np.zeros(len(regions), dtype=bool)
        if path is not None:
            _template(study, chunk, regions, sample).to_zarr(path, compute=False, mode="w", consolidated=False)
            # chunk_done written out now: a Zarr 2 array without a fill value reads its unwritten
            # chunks as whatever memory held, which a restart would take for finished chunks
            xr.Dataset({"chunk_done": (("chunk",), np.zeros(len(regions), dtype=np.int8))}).to_zarr(
                path, region={"chunk": slice(0, len(regions))}, mode="r+", consolidated=False)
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
        dataset = xr.open_zarr(path, consolidated=False)
    else:
        arrays = {}
        first = results[0] if results else sample
        for name in output_variables(study):
            a = np.empty(study.shape, dtype=first[name].dtype)
            for index, values in results.items():
                a[regions[index]] = values[name]
            arrays[name] = (study.dims, a, _variable_attrs(study, name))
        dataset = xr.Dataset(arrays, coords=_coords(study), attrs=_attrs(study, chunk))
        for name in study.axes:
            dataset[name].attrs.update(_variable_attrs(study, name))
    return StudyResult(dataset, path, len(todo), skipped, len(regions))

