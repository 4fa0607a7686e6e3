"""Time and memory of fe2flex's extraction against the floor of its work.

    python benchmarks/bench_extract.py                      # hex20, tet10 at 1e4, 1e5, 1e6 nodes
    python benchmarks/bench_extract.py --sizes 1e5 --threads 1 2 --busy 1

One table, one row per case, every ratio measured side by side in the same run:
each repeat times the floor's parts and the job one after the other, the ratio
is taken per repeat, and the table shows medians (of ``--repeat`` repeats). The
load average (``os.getloadavg``) is printed before and after: the machine is
shared, absolute times drift, ratios much less.

Case "integrate" (fe2flex.invariants.integrate on structured meshes, 50 random
modes; n nodes, N modes, m = 4 + 3N). Its floor is what any extraction of the
Gram matrix Q = Z^T Ms Z cannot avoid, and nothing less:

- load: np.load of the mode data (N, n, 3) float64 from a .npy file, the layout
  the readers deliver (mode-major), timed from the page cache;
- reorder: the node-major nodal matrix Z = [1, r, phi] (n, m) a product over the
  nodes needs, into a preallocated array: the faster of numpy's transposed copy
  and fe2flex's own tiled gather (fe2flex.fem.mass.fill_rows over all nodes);
- product: Z^T (W Z) with W the diagonal (lumped) mass weights: W Z into a
  preallocated array, then one general GEMM. Not numpy's Z^T Z, which runs as a
  symmetric rank-k update at half the flops: Ms Z is not Z, so Z^T (Ms Z) is a
  general product (only its symmetry of result can be used, as integrate does).

floor = load + reorder + product; job = integrate on the in-memory modes (so the
job's time leaves the load out and the floor keeps it: the job's own load is the
reader's). Its own work on top: the consistent mass Ms Z, element by element.
Columns: job/floor in wall time; cpu j/f the same ratio in CPU seconds of all the
process's threads (disturbed less by other processes' load; at 2 threads it
shows the work done, not the speed-up).
Memory: peak beyond the input during integrate, by tracemalloc (numpy's
allocations; the kernels take their scratch from numpy), over the mode data's
bytes. ``--baseline DIR`` times DIR/fe2flex's integrate too, in the same
repeats against the same floor (row "baseline"): before and after side by side.

Threads: ``--threads 1 2`` runs each case at each count side by side (numba's
threads with numba.set_num_threads, BLAS's with threadpoolctl), ``--busy K``
keeps K busy-loop processes running during the timings (the machine under load
from another process). Without ``--threads`` the libraries' defaults are used.

Case "curved" (issue 14): integrate on a curved mesh against an affine one of
about the same size, side by side. The curved mesh is a cylinder of the same kind
(fe2flex.fem.structured.cylinder_mesh, mid-nodes on the surface; its outer blocks,
the "curved" share of the elements, are not affine and take the exact rule of
their degree: 125 points for hex20, 64 for tet10, against the affine fast path);
the affine one is a structured box (make_mesh). Columns: floor = integrate on the
box, job = integrate on the cylinder, job/floor the cost ratio per node (median of
the per-repeat ratios; the box has somewhat more or fewer nodes), memory as for
"integrate" (on the cylinder), and the curved share of the cylinder's elements.

Adding a case: a function ``case_NAME(args, work) -> list[Row]`` registered in
CASES; ``--cases`` picks them.
"""
from __future__ import annotations

import argparse
import importlib
import importlib.util
import os
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from dataclasses import dataclass, field

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

import numba  # noqa: E402
import numpy as np  # noqa: E402
from threadpoolctl import threadpool_limits  # noqa: E402

from fe2flex.fem.mass import fill_rows  # noqa: E402
from fe2flex.fem.mesh import CellBlock, FEModes  # noqa: E402
from fe2flex.fem.structured import cylinder_mesh, structured_mesh  # noqa: E402
from fe2flex.invariants import integrate  # noqa: E402

NODES_PER_CUBE = {"hex20": 4, "hex27": 8, "hex8": 1, "tet10": 8, "tet4": 1}


@dataclass
class Row:
    """One line of the table: ``job`` and ``floor`` in s (medians), ``ratio`` the
    median of the per-repeat job / floor (wall time), ``cpu`` the same ratio in
    CPU time (all threads), which the load from other processes disturbs less,
    ``mem`` peak memory beyond the input over the input's bytes (tracemalloc),
    ``parts`` the floor's parts in s (wall)."""
    case: str
    mesh: str
    nodes: int
    threads: str
    floor: float
    job: float
    ratio: float
    cpu: float
    mem: float | None = None
    parts: dict = field(default_factory=dict)


def _median(xs):
    return statistics.median(xs)


def _timed(fn):
    """(wall s, CPU s of all the process's threads) of fn()."""
    t0, c0 = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - t0, time.process_time() - c0


class _Threads:
    """numba and BLAS threads held to ``k`` inside the block (None: as they are)."""

    def __init__(self, k):
        self.k = k

    def __enter__(self):
        if self.k is not None:
            self._old = numba.get_num_threads()
            numba.set_num_threads(self.k)
            self._blas = threadpool_limits(limits=self.k, user_api="blas")
        return self

    def __exit__(self, *exc):
        if self.k is not None:
            self._blas.restore_original_limits()
            numba.set_num_threads(self._old)


def peak_beyond(fn) -> float:
    """Peak bytes that ``fn()`` allocates beyond what is held before it (tracemalloc:
    numpy's allocations; fe2flex's kernels take their scratch from numpy)."""
    tracemalloc.start()
    base = tracemalloc.get_traced_memory()[0]
    fn()
    peak = tracemalloc.get_traced_memory()[1] - base
    tracemalloc.stop()
    return peak


def make_mesh(kind: str, target_nodes: float):
    k = max(1, round((target_nodes / NODES_PER_CUBE[kind]) ** (1 / 3)))
    return structured_mesh(kind, [k, k, k], [1.0, 1.0, 1.0])


def _reorder_numpy(shapes, pts, Z):
    n, N = pts.shape[0], shapes.shape[0]
    Z[:, 0] = 1.0
    Z[:, 1:4] = pts
    Z[:, 4:].reshape(n, N, 3)[...] = shapes.transpose(1, 0, 2)


def _reorder_gather(shapes, pts, Z, every):
    Zr = np.empty((pts.shape[0], 4))
    Zr[:, 0] = 1.0
    Zr[:, 1:] = pts
    fill_rows(every, Zr, shapes, Z)


def _jobs(args) -> dict:
    """name -> integrate function: this checkout's, and ``--baseline``'s if given."""
    jobs = {"integrate": integrate}
    if args.baseline:
        root = os.path.join(os.path.abspath(args.baseline), "fe2flex")
        spec = importlib.util.spec_from_file_location("fe2flex_baseline", os.path.join(root, "__init__.py"),
                                                      submodule_search_locations=[root])
        sys.modules["fe2flex_baseline"] = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(sys.modules["fe2flex_baseline"])
        jobs["baseline"] = importlib.import_module("fe2flex_baseline.invariants").integrate
    return jobs


def case_integrate(args, work) -> list[Row]:
    rows = []
    threads = args.threads or [None]
    jobs = _jobs(args)
    p, c = structured_mesh("hex8", [2, 2, 2], [1, 1, 1])
    for job in jobs.values():                         # compile (or load) each one's kernels first
        job(FEModes(p, [CellBlock("hex8", c, 1.0)], np.zeros((1, len(p), 3)), [1.0]))
    for kind in args.kinds:
        for size in args.sizes:
            pts, conn = make_mesh(kind, size)
            n, N = len(pts), args.modes
            path = os.path.join(work, f"modes_{kind}_{n}.npy")
            np.save(path, np.random.default_rng(0).standard_normal((N, n, 3)))
            shapes = np.load(path)
            fe = FEModes(pts, [CellBlock(kind, conn, 1000.0)], shapes, np.ones(N))
            w = np.full(n, 1.0 / n)                      # lumped mass weights (kg; any values do)
            Z, WZ = np.empty((n, 4 + 3 * N)), np.empty((n, 4 + 3 * N))
            every = np.arange(n)
            t = {(k, j): dict(load=[], reorder=[], product=[], job=[], ratio=[], cpu=[])
                 for k in threads for j in jobs}
            for _ in range(args.repeat):
                for k in threads:                         # thread counts and jobs interleaved, side by side
                    with _Threads(k):
                        tl = _timed(lambda: np.load(path))
                        tr = min(_timed(lambda: _reorder_numpy(shapes, pts, Z)),
                                 _timed(lambda: _reorder_gather(shapes, pts, Z, every)))
                        tp = _timed(lambda: (np.multiply(Z, w[:, None], out=WZ), Z.T @ WZ))
                        for name, job in jobs.items():
                            tj = _timed(lambda: job(fe))
                            d = t[k, name]
                            for key, v in (("load", tl), ("reorder", tr), ("product", tp), ("job", tj)):
                                d[key].append(v[0])
                            d["ratio"].append(tj[0] / (tl[0] + tr[0] + tp[0]))
                            d["cpu"].append(tj[1] / (tl[1] + tr[1] + tp[1]))
            for k in threads:
                for name, job in jobs.items():
                    with _Threads(k):
                        traced = peak_beyond(lambda: job(fe))
                    d = t[k, name]
                    parts = {p: _median(d[p]) for p in ("load", "reorder", "product")}
                    rows.append(Row(name, kind, n, "default" if k is None else str(k), sum(parts.values()),
                                    _median(d["job"]), _median(d["ratio"]), _median(d["cpu"]),
                                    traced / shapes.nbytes, parts))
                    _print_row(rows[-1])
            del fe, shapes, Z, WZ
            os.remove(path)
    return rows


#: cylinder_mesh (n_side, n_radial, n_axial) per kind at about 1e5 nodes (scaled for other sizes)
CYLINDER_1E5 = {"hex20": (10, 10, 50), "tet10": (8, 8, 40)}


def case_curved(args, work) -> list[Row]:
    rows = []
    threads = args.threads or [None]
    for kind in args.kinds:
        if kind not in CYLINDER_1E5:
            continue
        for size in args.sizes:
            f = (size / 1e5) ** (1 / 3)
            ns, nr, nz = (max(1, round(c * f)) for c in CYLINDER_1E5[kind])
            cyl = cylinder_mesh(kind, ns, nr, nz, 0.5, 1.2)
            box = make_mesh(kind, len(cyl[0]))
            rng = np.random.default_rng(0)
            fes = [FEModes(p, [CellBlock(kind, c, 1000.0)], rng.standard_normal((args.modes, len(p), 3)),
                           np.ones(args.modes)) for p, c in (box, cyl)]
            census = integrate(fes[1]).quadrature
            t = {k: dict(box=[], cyl=[], ratio=[], cpu=[]) for k in threads}
            per_node = len(fes[0].points) / len(fes[1].points)
            for _ in range(args.repeat):
                for k in threads:
                    with _Threads(k):
                        tb = _timed(lambda: integrate(fes[0]))
                        tc = _timed(lambda: integrate(fes[1]))
                    t[k]["box"].append(tb[0])
                    t[k]["cyl"].append(tc[0])
                    t[k]["ratio"].append(tc[0] / tb[0] * per_node)
                    t[k]["cpu"].append(tc[1] / tb[1] * per_node)
            for k in threads:
                with _Threads(k):
                    traced = peak_beyond(lambda: integrate(fes[1]))
                d = t[k]
                data = fes[1].shapes.nbytes
                rows.append(Row("curved", kind, len(fes[1].points), "default" if k is None else str(k),
                                _median(d["box"]), _median(d["cyl"]), _median(d["ratio"]), _median(d["cpu"]),
                                traced / data,
                                {"curved share": census.exact / (census.exact + census.affine)}))
                _print_row(rows[-1])
    return rows


def case_nastran(args, work) -> list[Row]:
    """Reading an OP2 of n grids and N modes (fe2flex.readers.nastran.op2.read_op2,
    which returns the eigenvectors) against reading the same bytes with np.fromfile;
    the file written by the tests' OP2 writer (tests/nastran_op2_writer.py: float32,
    records of 16386 words that do not align with the 8-word grid entries, as
    Nastran writes them), read once before the timings so both come from the page
    cache. The ratio is of the fastest repeat of each (see below), the median of
    the paired ratios printed beside it."""
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
    from nastran_op2_writer import write_op2
    from fe2flex.readers.nastran.op2 import read_op2
    rows = []
    for size in args.sizes:
        n, N = int(size), args.modes
        path = os.path.join(work, f"modes_{n}.op2")
        # one random mode repeated: the writer takes the (N, n, 6) view without a copy
        mode = np.random.default_rng(0).standard_normal((1, n, 6)).astype(np.float32)
        write_op2(path, np.arange(1, n + 1), np.broadcast_to(mode, (N, n, 6)), np.linspace(1.0, 1e6, N))
        nbytes = os.path.getsize(path)
        np.fromfile(path, dtype=np.uint8)                 # into the page cache
        t = dict(floor=[], job=[], ratio=[], cpu=[])
        for _ in range(args.repeat):
            tf = _timed(lambda: np.fromfile(path, dtype=np.uint8))
            tj = _timed(lambda: read_op2(path))
            t["floor"].append(tf[0])
            t["job"].append(tj[0])
            t["ratio"].append(tj[0] / tf[0])
            t["cpu"].append(tj[1] / tf[1])
        traced = peak_beyond(lambda: read_op2(path))
        # minima, not medians: at 10^6 grids (1.6 GB) each np.fromfile maps a fresh
        # buffer and its page faults swing 1.5-12 s on a shared machine (measured
        # 15 Dec 2026, load 7), more than the reading itself; the fastest of the
        # repeats is each side's cost without the others' memory traffic
        fmin, jmin = min(t["floor"]), min(t["job"])
        rows.append(Row("nastran", "op2", n, "-", fmin, jmin, jmin / fmin,
                        _median(t["cpu"]), traced / nbytes,
                        {"np.fromfile": fmin, "median ratio": _median(t["ratio"])}))
        _print_row(rows[-1])
        os.remove(path)
    return rows


#: name -> case function; add a case here
CASES = {"integrate": case_integrate, "curved": case_curved, "nastran": case_nastran}


def _print_head():
    print(f"{'case':10s} {'mesh':6s} {'nodes':>9s} {'thr':>7s} {'floor s':>8s} {'job s':>8s} {'job/floor':>9s} "
          f"{'cpu j/f':>7s} {'mem/data':>8s}  floor parts (s)")


def _print_row(r: Row):
    mem = "" if r.mem is None else f"{r.mem:8.2f}"
    parts = " ".join(f"{k} {v:.3f}" for k, v in r.parts.items())
    print(f"{r.case:10s} {r.mesh:6s} {r.nodes:9d} {r.threads:>7s} {r.floor:8.3f} {r.job:8.3f} {r.ratio:9.2f} {r.cpu:7.2f} "
          f"{mem:>8s}  {parts}", flush=True)


def _busy(k: int) -> list[subprocess.Popen]:
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(k)]


def _warm_up():
    """Compile (or load from numba's cache) the kernels outside the timings."""
    p, c = structured_mesh("hex8", [2, 2, 2], [1, 1, 1])
    integrate(FEModes(p, [CellBlock("hex8", c, 1.0)], np.zeros((1, len(p), 3)), [1.0]))
    fill_rows(np.arange(len(p)), np.zeros((len(p), 4)), np.zeros((1, len(p), 3)), np.empty((len(p), 7)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument("--sizes", nargs="+", type=float, default=[1e4, 1e5, 1e6], help="target node counts")
    ap.add_argument("--kinds", nargs="+", default=["hex20", "tet10"])
    ap.add_argument("--modes", type=int, default=50)
    ap.add_argument("--repeat", type=int, default=3, help="median of this many side-by-side repeats")
    ap.add_argument("--threads", nargs="+", type=int, default=None,
                    help="numba and BLAS thread counts to run side by side (default: the libraries' own)")
    ap.add_argument("--busy", type=int, default=0, help="busy-loop processes running during the timings")
    ap.add_argument("--baseline", default=None, metavar="DIR",
                    help="also time DIR/fe2flex's integrate side by side (e.g. a git worktree of an older commit)")
    ap.add_argument("--dir", default=None, help="where to write the mode data (default: a temp dir)")
    args = ap.parse_args(argv)
    _warm_up()
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; numba threads "
          f"{numba.get_num_threads()}; busy-loop processes {args.busy}; medians of {args.repeat}")
    _print_head()
    busy = _busy(args.busy)
    try:
        with tempfile.TemporaryDirectory(dir=args.dir) as work:
            for name in args.cases:
                CASES[name](args, work)
    finally:
        for p in busy:
            p.terminate()
            p.wait()
    print(f"load average {os.getloadavg()[0]:.2f} at the end")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
