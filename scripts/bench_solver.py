"""Time :func:`mjofc.controllers.lqg.solve_finite_horizon` on three standard problems, the
interpreted passes (``backend="numpy"``) against the compiled ones (``backend="numba"``), and
:func:`mjofc.controllers.infinite_horizon.solve_infinite_horizon` on Li et al. 2018's plants.

(a) Todorov & Jordan 2002's via-point task: a 2-D point mass with a first-order 40 ms muscle,
    circular motor noise σu = 0.4, sensory noise σs = 0.4, four extra states holding the
    via-point and end targets (n = 10, m = 2, p = 6, N = 50; no extra delay). Cost: via point
    at t = N/2, end point plus stopping at t = N-1, each with weight 1/4; R = 0.002/N·I.
(b) A full problem: random, seeded, n = 6, m = 2, p = 4, N = 30, two control-dependent noise
    matrices C_i and one state-dependent sensor noise matrix D, each 100 % of its signal
    (:func:`random_problem` with ``seed=2, noise=1.0``): about a hundred iterations.
(c) A random stable problem the size of the telescopic arm with M = 10 segments: n = 40,
    m = 19, p = 57, N = 100, noise 30 % of the signal (seeded, so that the iteration converges).

For each: iterations, expected cost, ms per solve and the passes' arithmetic rate
(:func:`pass_flops` per ms of the whole solve, checks included: a lower bound on the passes' own
rate) of both backends, interleaved (numpy,
numba, numpy, ...), the median of ``--repeats`` runs after one untimed warm-up (which compiles
the passes, or loads them from numba's cache), and the ratio of the medians. The two backends
run the same kernels (:mod:`mjofc.controllers._lqg_passes`), so their iterations and costs
agree. Then one core's rate on products of the passes' sizes and on a large one
(:func:`dgemm_rate`): a solve whose passes run near them is bound by its arithmetic, not by the
interpreter. Then the infinite-horizon solver
(its Kronecker-form generalized Lyapunov solves) on the 2-D point mass and the single-joint arm:
ms per solve. No assertions on time. ``--quick`` uses
small sizes (a smoke test).

On a shared machine multi-threaded BLAS can slow down ten-fold when other processes hold the
cores (threads spin-wait); set ``OPENBLAS_NUM_THREADS=1`` (or ``OMP_NUM_THREADS``) for stable
numbers. The header line shows the setting in effect and the load average; a loaded machine
stretches both backends' times, the ratios less.

    python scripts/bench_solver.py [--quick] [--repeats R] [--seed S] [--no-infinite]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from dataclasses import dataclass

import numpy as np

from mjofc.controllers._lqg_passes import numba_available
from mjofc.controllers.costs import CostBuilder, position_error, stop_error
from mjofc.controllers.lqg import make_problem, solve_finite_horizon
from mjofc.models.linear import tj_point_masses

__all__ = ["via_point_problem", "random_problem", "full_problem", "pass_flops", "dgemm_rate", "bench", "bench_infinite",
           "main"]

VIA = (0.05, 0.10)   # m, via-point target
END = (0.15, 0.0)    # m, end target


def via_point_problem(N: int = 50, *, sigma_u: float = 0.4, sigma_s: float = 0.4, r: float = 0.002):
    """The T&J via-point LQG problem (n = 10, m = 2, p = 6)."""
    plant = tj_point_masses(2, tau=(0.04,), n_extra=4, motor_noise="circular",
                            sigma_u=sigma_u, sigma_s=sigma_s)
    n, P, X = plant.n, plant.index["pos"], plant.index["extra"]
    via = position_error(n, P, target=X[:2])
    end = np.vstack([position_error(n, P, target=X[2:]),
                     stop_error(n, plant.index["vel"], plant.index["force"])])
    Q = CostBuilder(n, N).add(N // 2, via, weight=1 / 4).add(-1, end, weight=1 / 4).Q
    x1 = np.zeros(n)
    x1[X] = VIA + END
    return make_problem(plant.A, plant.B, plant.H, Q, r / N * np.eye(2), x1, np.zeros((n, n)),
                        C=plant.C, sensor_cov=plant.sensor_cov)


def random_problem(n: int = 40, m: int = 19, p: int = 57, N: int = 100, *, seed: int = 0,
                   noise: float = 0.3):
    """A random stable LQG problem with two control-dependent and one state-dependent noise
    matrix. Scales: spectral radius of A 0.98, unit-size B and H, noise ``noise`` × the signal."""
    rng = np.random.default_rng(seed)
    A = np.eye(n) + 0.3 * rng.standard_normal((n, n)) / np.sqrt(n)
    A *= 0.98 / max(abs(np.linalg.eigvals(A)))
    B = rng.standard_normal((n, m)) / np.sqrt(n)
    H = rng.standard_normal((p, n)) / np.sqrt(n)
    C = [noise * B @ (rng.standard_normal((m, m)) / np.sqrt(m)) for _ in range(2)]
    D = [noise * rng.standard_normal((p, n)) / np.sqrt(n)]
    Q = np.zeros((N, n, n))
    Q[:-1] = 0.01 * np.eye(n) / N   # a small running cost ...
    Q[-1] = np.eye(n)               # ... and the terminal cost
    R = 0.01 / N * np.eye(m)
    x1 = rng.standard_normal(n)
    return make_problem(A, B, H, Q, R, x1, 0.01 * np.eye(n), C=C, D=D,
                        process_cov=1e-4 * np.eye(n), sensor_cov=1e-2 * np.eye(p))


def full_problem(N: int = 30):
    """Problem (b): n = 6, m = 2, p = 4, control- and state-dependent noise, ~100 iterations."""
    return random_problem(n=6, m=2, p=4, N=N, seed=2, noise=1.0)


@dataclass
class Timing:
    name: str
    shape: str
    backend: str
    iterations: int
    total_ms: float
    ms_per_iter: float
    expected_cost: float


def pass_flops(problem) -> float:
    """Floating-point operations of one iteration (a forward and a backward pass of
    :mod:`mjofc.controllers._lqg_passes`) on ``problem``, counted from the kernels' products:
    2abc per (a×b)(b×c) product, p³/3 + 2p²n for the Cholesky solve, 2m³/3 + 2m²n for the LU
    solve; additions of matrices left out (they are O(n²) against O(n³)), and the
    pseudo-inverse that replaces the Cholesky solve where S is singular not counted."""
    n, m, p, k, q, T = problem.n, problem.m, problem.p, problem.C.shape[0], problem.D.shape[0], problem.N - 1
    forward = (16 * n**3 + 6 * n * n * p + 2 * n * p * p + q * (2 * p * n * n + 2 * p * p * n)
               + p**3 / 3 + 2 * p * p * n + (k > 0) * (2 * m * n * n + 2 * m * m * n)  # L Σx̂ L' where C is
               + k * (2 * n * m * m + 2 * n * n * m) + 2 * n * n * m)
    backward = (2 * n * n * p + 4 * m * n * n + 2 * m * m * n + k * (2 * m * n * n + 2 * m * m * n)
                + 2 * m**3 / 3 + 2 * m * m * n + 8 * n**3 + 6 * n * n * m + q * 4 * n**3
                + 2 * n * n * p + 2 * n * p * p + q * 2 * n * n * p)  # the last three: K H, K Ω_ω, K D_j
    return float(T * (forward + backward))


def dgemm_rate(size: int = 400, repeats: int = 20) -> float:
    """GFLOP/s of numpy's (BLAS's) ``size``×``size`` product on one thread: at 400 the rate a
    core reaches on large products, at 40–57 the passes' own sizes, for comparison with the
    passes' rate."""
    from mjofc.controllers._threads import one_blas_thread

    a, b = np.random.default_rng(0).standard_normal((2, size, size))
    out = np.empty((size, size))
    with one_blas_thread():
        np.matmul(a, b, out=out)
        t0 = time.perf_counter()
        for _ in range(repeats):
            np.matmul(a, b, out=out)
        return 2 * size**3 * repeats / (time.perf_counter() - t0) / 1e9


def _shape(problem) -> str:
    return (f"n={problem.n} m={problem.m} p={problem.p} N={problem.N} "
            f"C={problem.C.shape[0]} D={problem.D.shape[0]}")


def bench(name: str, problem, repeats: int = 5, backends=("numpy", "numba")) -> list[Timing]:
    """Median wall time of ``repeats`` solves of ``problem`` per backend, the backends'
    runs interleaved, after one untimed warm-up each."""
    args = (problem.A, problem.B, problem.H, problem.Q, problem.R, problem.x1, problem.S1)
    kw = dict(C=tuple(problem.C), D=tuple(problem.D), process_cov=problem.process_cov,
              sensor_cov=problem.sensor_cov, internal_cov=problem.internal_cov)
    policies = {b: solve_finite_horizon(*args, **kw, backend=b) for b in backends}  # warm-up
    times: dict = {b: [] for b in backends}
    for _ in range(repeats):
        for b in backends:
            t0 = time.perf_counter()
            policies[b] = solve_finite_horizon(*args, **kw, backend=b)
            times[b].append(time.perf_counter() - t0)
    out = []
    for b in backends:
        total = statistics.median(times[b]) * 1000
        pol = policies[b]
        out.append(Timing(name, _shape(problem), b, pol.iterations, total, total / pol.iterations,
                          pol.expected_cost))
    return out


def bench_infinite(repeats: int = 3) -> list[tuple[str, float, int]]:
    """(plant, median ms per solve, iterations) of the infinite-horizon solver on Li et al.
    2018's 2-D point mass and single-joint arm."""
    from mjofc.controllers.infinite_horizon import solve_infinite_horizon
    from mjofc.models import li2018

    rows = []
    for name, build in (("2-D point mass (Li 2018)", li2018.point_mass),
                        ("single-joint arm (Li 2018)", li2018.single_joint_arm)):
        kw = build()
        pol = solve_infinite_horizon(**kw)  # warm-up
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            pol = solve_infinite_horizon(**kw)
            times.append(time.perf_counter() - t0)
        rows.append((name, statistics.median(times) * 1000, getattr(pol, "iterations", -1)))
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="bench_solver", description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true",
                        help="small problems and 2 repeats (a smoke test, seconds)")
    parser.add_argument("--repeats", type=int, default=None,
                        help="timed repeats per problem; the median is reported (default 5, 2 with --quick)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random problem (c) (default 0)")
    parser.add_argument("--no-infinite", action="store_true", help="skip the infinite-horizon solver")
    args = parser.parse_args(argv)
    repeats = args.repeats if args.repeats is not None else (2 if args.quick else 5)
    if repeats < 1:
        parser.error("--repeats must be >= 1")
    if args.quick:
        problems = [("via-point (T&J 2002)", via_point_problem(N=20)),
                    ("full (n=6, C and D noise)", full_problem(N=10)),
                    ("random (quick)", random_problem(n=8, m=3, p=10, N=20, seed=args.seed))]
    else:
        problems = [("via-point (T&J 2002)", via_point_problem()),
                    ("full (n=6, C and D noise)", full_problem()),
                    ("random (telescopic M=10 size)", random_problem(seed=args.seed))]
    backends = ("numpy", "numba") if numba_available() else ("numpy",)
    threads = {k: os.environ[k] for k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
               if k in os.environ}
    blas = ", ".join(f"{k}={v}" for k, v in threads.items()) or "BLAS threads: library default"
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "n/a"
    print(f"solve_finite_horizon: median of {repeats} interleaved repeats per backend "
          f"({os.cpu_count()} CPUs; load average {load}; {blas})"
          + ("" if len(backends) == 2 else "; numba is not installed: the numpy backend only"))
    rows = []
    for name, problem in problems:
        ts = bench(name, problem, repeats, backends)
        rows.append(ts)
        print(f"  {name:<30} {ts[0].shape}   {pass_flops(problem) / 1e6:.2f} MFLOP per iteration")
        for t in ts:
            print(f"    {t.backend:<6} iterations {t.iterations:>3}   total {t.total_ms:9.2f} ms   "
                  f"{t.ms_per_iter:7.3f} ms/iter   {pass_flops(problem) / t.ms_per_iter / 1e6:5.1f} GFLOP/s   "
                  f"cost {t.expected_cost:.15g}")
        if len(ts) == 2:
            print(f"    numpy/numba time ratio {ts[0].total_ms / ts[1].total_ms:5.1f}×   "
                  f"same iterations: {ts[0].iterations == ts[1].iterations}   relative cost difference "
                  f"{abs(ts[0].expected_cost - ts[1].expected_cost) / abs(ts[0].expected_cost):.1e}")
        sys.stdout.flush()
    print("  one core's n×n product (BLAS, one thread): "
          + ", ".join(f"n = {k} {dgemm_rate(k, 20 if k > 100 else 2000):.1f}" for k in (40, 57, 400)) + " GFLOP/s")
    if not args.no_infinite and not args.quick:
        print(f"solve_infinite_horizon: median of {min(repeats, 3)} repeats")
        for name, ms, it in bench_infinite(min(repeats, 3)):
            print(f"  {name:<30} {ms:9.1f} ms per solve" + (f"   ({it} iterations)" if it >= 0 else ""))
    print("summary: " + "; ".join(
        f"{ts[0].name}: {ts[-1].iterations} it, " + ", ".join(
            f"{t.backend} {t.total_ms:.1f} ms ({t.ms_per_iter:.2f} ms/it)" for t in ts) for ts in rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
