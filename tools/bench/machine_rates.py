"""The two machine rates the read-out floors in docs/benchmarks.md are computed with, measured on one
core: the float64 matrix-multiply rate (numpy/OpenBLAS dgemm, 3000 × 3000, one thread) and the memory
bandwidth of a large copy (read + write of 2 × 800 MB arrays). Best of 5 each.

    OPENBLAS_NUM_THREADS=1 "$(tools/venv.sh stats)" tools/bench/machine_rates.py
"""
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import numpy as np  # noqa: E402


def best(f, reps=5):
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


n = 3000
a, b = np.random.default_rng(1).random((2, n, n))
t = best(lambda: a @ b)
print(f"dgemm {n}x{n}, 1 thread: {2 * n**3 / t / 1e9:.1f} GFLOP/s")

m = 100_000_000  # 800 MB of float64
src, dst = np.ones(m), np.empty(m)
t = best(lambda: np.copyto(dst, src))
print(f"copy 800 MB: {2 * 8 * m / t / 1e9:.1f} GB/s (bytes read + written)")
