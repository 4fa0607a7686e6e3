"""The results file of a sweep (layout: schemas/sweep-results-v1.json, prose:
schemas/sweep-results.md), written by the client alone.

It is created whole, under a temporary name then renamed, with every dataset
allocated at its final size (contiguous, filled with NaN or 0): after that a
run's results are written in place, its datasets first, flushed, then its
status, flushed. Writing a row changes no HDF5 metadata, so a client killed
at any moment leaves a file whose done runs are complete and whose other runs
read as pending; the next `fe2flex sweep` of the same spec computes only those.

Readable with bare h5py by the documented names::

    with h5py.File("study.h5") as f:
        f["/runs/status"][()]                              # (runs,) 0 pending, 1 done, 2 failed
        f["/parameters/modes.frequency[0]"][()]            # (runs,) the samples
        f["/metrics/control.final_pointing_error"][()]     # (runs,) rad
        f["/metrics/control.final_pointing_error"].attrs["units"]
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from ..atomic import atomic_path
from ..errors import ModelFileError
from ..formats.schema import parse_version
from .strings import set_text_attr, text
from .write import describe, stamp_root

FORMAT = "fe2flex-sweep-results"
FORMAT_VERSION = "1.0"
#: bytes kept of a failed run's message
MESSAGE_BYTES = 240
PENDING, DONE, FAILED = 0, 1, 2


def _allocated(group, name: str, shape: tuple, dtype, fill):
    """A contiguous dataset allocated (and filled) now, so that writing into it
    later changes no metadata (module docstring)."""
    dcpl = h5py.h5p.create(h5py.h5p.DATASET_CREATE)
    dcpl.set_alloc_time(h5py.h5d.ALLOC_TIME_EARLY)
    return group.create_dataset(name, shape=shape, dtype=dtype, fillvalue=fill, dcpl=dcpl)


def create_results(path, attrs: dict, parameters, values, metrics, histories, history_times) -> None:
    """Write a new results file at ``path`` (atomically). attrs: root text
    attributes (spec, spec_hash, model, ...); parameters: (name, units,
    description) per column of ``values`` (runs, P); metrics: (name, units,
    description); histories: (name, units, element shape); history_times (nh,) s."""
    values = np.asarray(values, dtype=float)
    runs = values.shape[0]
    nh = len(history_times)
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w", track_order=True) as f:
            stamp_root(f, FORMAT, FORMAT_VERSION, attrs.get("source", ""))
            for k, v in attrs.items():
                if k != "source":
                    set_text_attr(f, k, str(v))
            f.attrs["runs"] = np.int64(runs)
            f.attrs["sessions"] = np.int64(0)
            g = f.create_group("parameters", track_order=True)
            for (name, units, desc), col in zip(parameters, values.T):
                describe(g.create_dataset(name, data=col), units, desc)
            g = f.create_group("metrics", track_order=True)
            for name, units, desc in metrics:
                describe(_allocated(g, name, (runs,), "f8", np.nan), units, desc)
            g = f.create_group("runs", track_order=True)
            for name, dtype, fill, units, desc in (
                    ("status", "i1", 0, "1", "0 pending, 1 done, 2 failed (the run could not be finished)"),
                    ("session", "i4", 0, "1", "which invocation of `fe2flex sweep` computed the run (1, 2, ...; 0 pending)"),
                    ("wall_time", "f8", np.nan, "s", "wall time of the run (simulation and report)"),
                    ("n_rhs", "i8", 0, "1", "right-hand-side evaluations"),
                    ("message", f"S{MESSAGE_BYTES}", b"", "1", "why a failed run failed (empty otherwise)")):
                describe(_allocated(g, name, (runs,), dtype, fill), units, desc)
            g = f.create_group("histories", track_order=True)
            describe(g.create_dataset("time", data=np.asarray(history_times, dtype=float)), "s",
                     "the histories' sample times")
            for name, units, shape in histories:
                describe(_allocated(g, name, (runs, nh) + tuple(shape), "f8", np.nan), units,
                         f"{name} of each run at /histories/time")


def results_attrs(path) -> dict:
    """The root attributes of the results file at ``path`` as text (ModelFileError
    when it is not one, or is of a newer version)."""
    if not Path(path).exists():
        raise ModelFileError(f"{path}: no such file")
    try:
        with h5py.File(path, "r") as f:
            attrs = {k: (text(v) if isinstance(v, (bytes, str, np.bytes_)) else v) for k, v in f.attrs.items()}
    except OSError:
        raise ModelFileError(f"{path}: not an HDF5 file") from None
    if attrs.get("format") != FORMAT:
        raise ModelFileError(f"{path}: not an fe2flex sweep results file (format {attrs.get('format')!r})")
    if parse_version(attrs.get("format_version", "0.0"))[0] > parse_version(FORMAT_VERSION)[0]:
        raise ModelFileError(f"{path}: format version {attrs['format_version']} is newer than this fe2flex reads "
                             f"({FORMAT_VERSION})")
    return attrs


class ResultsWriter:
    """The results file open for writing runs (module docstring): ``pending()``
    the runs not done yet; ``write(results)`` a batch; as a context manager it
    starts a new session (root attribute 'sessions' + 1)."""

    def __init__(self, path):
        self.path = path
        self.f = None

    def __enter__(self) -> "ResultsWriter":
        self.f = h5py.File(self.path, "r+")
        self.session = int(self.f.attrs["sessions"]) + 1
        self.f.attrs["sessions"] = np.int64(self.session)
        self.f.flush()
        self.metrics = [self.f["metrics"][n] for n in self.f["metrics"]]
        self.histories = {n: self.f["histories"][n] for n in self.f["histories"] if n != "time"}
        return self

    def __exit__(self, *exc) -> None:
        self.f.close()

    def status(self) -> np.ndarray:
        return self.f["runs/status"][()]

    def write(self, results) -> None:
        """Write each result (index, status, metrics (M,), histories {name:
        (nh, ...)}, wall, n_rhs, message), data first, status last; a run of
        consecutive indices as one slice per dataset (an element at a time
        cost 1.6 ms of CPU per run of 7 metrics, 5 % of a 1 s run's simulation)."""
        runs = self.f["runs"]
        spans = _spans(sorted(results, key=lambda r: r.index))
        for sl, rows in spans:
            metrics = np.array([r.metrics for r in rows], dtype=float).reshape(len(rows), len(self.metrics))
            for j, ds in enumerate(self.metrics):
                ds[sl] = metrics[:, j]
            for name, ds in self.histories.items():
                h = np.full((len(rows),) + ds.shape[1:], np.nan)
                for i, r in enumerate(rows):
                    if name in r.histories:
                        h[i] = r.histories[name]
                ds[sl] = h
            runs["wall_time"][sl] = [r.wall for r in rows]
            runs["n_rhs"][sl] = [r.n_rhs for r in rows]
            runs["session"][sl] = np.full(len(rows), self.session)
            runs["message"][sl] = np.array([r.message.encode("utf-8")[:MESSAGE_BYTES] for r in rows],
                                           dtype=f"S{MESSAGE_BYTES}")
        self.f.flush()
        for sl, rows in spans:
            runs["status"][sl] = np.array([r.status for r in rows], dtype="i1")
        self.f.flush()


def _spans(results) -> list:
    """(slice, results) of each run of consecutive indices in ``results`` (sorted by index)."""
    out = []
    for r in results:
        if out and out[-1][1][-1].index + 1 == r.index:
            out[-1][1].append(r)
        else:
            out.append([None, [r]])
    return [(slice(rows[0].index, rows[-1].index + 1), rows) for _, rows in out]


@dataclass
class SweepResults:
    """A results file read back: attrs (root attributes); parameters, metrics:
    name -> (runs,) arrays in file order, with units by name; status, session,
    wall_time, n_rhs (runs,); message (runs,) str; history_times (nh,);
    histories: name -> (runs, nh, ...)."""

    attrs: dict
    parameters: dict
    parameter_units: dict
    metrics: dict
    metric_units: dict
    status: np.ndarray
    session: np.ndarray
    wall_time: np.ndarray
    n_rhs: np.ndarray
    message: list
    history_times: np.ndarray
    histories: dict
    history_units: dict

    @property
    def runs(self) -> int:
        return int(self.status.shape[0])


def read_results(path, histories: bool = True) -> SweepResults:
    """Read the results file at ``path`` (ModelFileError when it is not one)."""
    attrs = results_attrs(path)
    try:
        with h5py.File(path, "r") as f:
            units = lambda g: {n: text(g[n].attrs.get("units", b"")) for n in g}  # noqa: E731
            par, met, his = f["parameters"], f["metrics"], f["histories"]
            runs = f["runs"]
            return SweepResults(
                attrs, {n: par[n][()] for n in par}, units(par), {n: met[n][()] for n in met}, units(met),
                runs["status"][()], runs["session"][()], runs["wall_time"][()], runs["n_rhs"][()],
                [text(m) for m in runs["message"][()]], his["time"][()],
                {n: his[n][()] for n in his if n != "time"} if histories else {},
                {n: text(his[n].attrs.get("units", b"")) for n in his if n != "time"})
    except KeyError as e:
        raise ModelFileError(f"{path}: malformed sweep results file ({e})") from None
