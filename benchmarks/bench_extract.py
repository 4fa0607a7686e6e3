"""Time and memory of fe2flex.invariants.integrate against the floor of its work.

For structured hex20 and tet10 meshes of about 1e4, 1e5 and 1e6 nodes with 50
random modes, the mode data (N, n, 3) is written to a .npy file. The floor is the
time to read it back (np.load) plus one product of the data with itself
(Phi^T Phi, Phi the (n, 3N) node-major matrix): any extraction has to read the
data once and do at least that GEMM. integrate is timed on the in-memory data;
its peak memory (tracemalloc, which sees numpy's allocations) is compared with the
size of the mode data. Goal: time within 2x the floor and peak within 2x the data
at 1e6 nodes.

Columns: load (np.load of the .npy), PtP (numpy's Phi^T Phi, which it runs as a
symmetric rank-k update, half the flops of a GEMM), floor = load + PtP, integ
(integrate), t/floor; gemm (a general (3N x n)(n x 3N) product, what Z^T Ms Z
needs since Ms Z is not Z) and t/(l+g) the ratio against load + gemm; data
(the (N, n, 3) float64 modes), peak (tracemalloc peak during integrate), mem/data.

    python benchmarks/bench_extract.py                     # 1e4, 1e5, 1e6
    python benchmarks/bench_extract.py --sizes 1e4 1e5 --kinds hex20 --threads 1
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
import tracemalloc


def _threads_from_argv(argv) -> None:
    """--threads must act before numpy / numba start their thread pools."""
    if "--threads" in argv:
        k = argv[argv.index("--threads") + 1]
        for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
            os.environ[var] = k


_threads_from_argv(sys.argv)
sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

import numpy as np  # noqa: E402

from fe2flex.fem.mesh import CellBlock, FEModes  # noqa: E402
from fe2flex.fem.structured import structured_mesh  # noqa: E402
from fe2flex.invariants import integrate  # noqa: E402

NODES_PER_CUBE = {"hex20": 4, "hex27": 8, "hex8": 1, "tet10": 8, "tet4": 1}


def make_mesh(kind: str, target_nodes: float):
    k = max(1, round((target_nodes / NODES_PER_CUBE[kind]) ** (1 / 3)))
    return structured_mesh(kind, [k, k, k], [1.0, 1.0, 1.0])


def best_of(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def run(kind: str, target: float, n_modes: int, workdir: str, repeat: int) -> dict:
    pts, conn = make_mesh(kind, target)
    n = len(pts)
    rng = np.random.default_rng(0)
    path = os.path.join(workdir, f"modes_{kind}_{n}.npy")
    np.save(path, rng.standard_normal((n_modes, n, 3)))
    del rng
    t_load, shapes = best_of(lambda: np.load(path), repeat)
    phi = np.ascontiguousarray(shapes.transpose(1, 0, 2).reshape(n, 3 * n_modes))
    t_gemm, _ = best_of(lambda: phi.T @ phi, repeat)          # numpy runs this as a syrk
    other = phi + 0.0
    t_gemm2, _ = best_of(lambda: phi.T @ other, repeat)       # a general GEMM, twice the flops
    del phi, other
    fe = FEModes(pts, [CellBlock(kind, conn, 1000.0)], shapes, np.ones(n_modes))
    t_int, _ = best_of(lambda: integrate(fe), repeat)
    tracemalloc.start()
    base = tracemalloc.get_traced_memory()[0]
    integrate(fe)
    peak = tracemalloc.get_traced_memory()[1] - base
    tracemalloc.stop()
    os.remove(path)
    data = shapes.nbytes
    floor = t_load + t_gemm
    return dict(kind=kind, nodes=n, cells=len(conn), load=t_load, gemm=t_gemm, gemm2=t_gemm2, integrate=t_int,
                time_ratio=t_int / floor, data_mb=data / 1e6, peak_mb=peak / 1e6, mem_ratio=peak / data)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", nargs="+", type=float, default=[1e4, 1e5, 1e6], help="target node counts")
    ap.add_argument("--kinds", nargs="+", default=["hex20", "tet10"])
    ap.add_argument("--modes", type=int, default=50)
    ap.add_argument("--repeat", type=int, default=1, help="best of this many timings")
    ap.add_argument("--threads", default=None, help="BLAS and numba threads (default: their own)")
    ap.add_argument("--dir", default=None, help="where to write the mode data (default: a temp dir)")
    args = ap.parse_args(argv)
    # compile the kernel outside the timings
    p, c = structured_mesh("hex8", [1, 1, 1], [1, 1, 1])
    integrate(FEModes(p, [CellBlock("hex8", c, 1.0)], np.zeros((1, len(p), 3)), [1.0]))
    head = (f"{'kind':6s} {'nodes':>9s} {'cells':>8s} {'load s':>7s} {'PtP s':>7s} {'floor s':>7s} "
            f"{'integ s':>7s} {'t/floor':>7s} {'gemm s':>7s} {'t/(l+g)':>7s} "
            f"{'data MB':>8s} {'peak MB':>8s} {'mem/data':>8s}")
    print(head)
    with tempfile.TemporaryDirectory(dir=args.dir) as work:
        for kind in args.kinds:
            for size in args.sizes:
                r = run(kind, size, args.modes, work, args.repeat)
                print(f"{r['kind']:6s} {r['nodes']:9d} {r['cells']:8d} {r['load']:7.3f} {r['gemm']:7.3f} "
                      f"{r['load'] + r['gemm']:7.3f} {r['integrate']:7.3f} {r['time_ratio']:7.2f} "
                      f"{r['gemm2']:7.3f} {r['integrate'] / (r['load'] + r['gemm2']):7.2f} "
                      f"{r['data_mb']:8.1f} {r['peak_mb']:8.1f} {r['mem_ratio']:8.2f}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
