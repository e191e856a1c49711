"""Times scipy.linalg.eigh(K, M) on the same 200-DOF chain as `cargo bench --bench model`
(chain_200_dof_modes), for a ratio. Run: /work/venv/bin/python benches/model_scipy.py"""
import timeit

import numpy as np
import scipy
import scipy.linalg

N = 200
masses = np.array([1.0 + 0.5 * ((i * 7) % 5) for i in range(N)])
k = 1e5
K = np.zeros((N, N))
for e in range(N):  # fixed-free chain: spring e joins node e-1 (ground for e = 0) to node e
    K[e, e] += k
    if e > 0:
        K[e - 1, e - 1] += k
        K[e - 1, e] -= k
        K[e, e - 1] -= k
M = np.diag(masses)

reps = 50
t = min(timeit.repeat(lambda: scipy.linalg.eigh(K, M), number=reps, repeat=5)) / reps
print(f"scipy {scipy.__version__} eigh(K, M), {N} DOF: {t * 1e3:.2f} ms")
w = np.sqrt(np.abs(scipy.linalg.eigh(K, M, eigvals_only=True)))
print(f"lowest f_n {w[0] / (2 * np.pi):.6f} Hz, highest {w[-1] / (2 * np.pi):.6f} Hz")
