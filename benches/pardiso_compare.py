"""MKL PARDISO's symmetric indefinite LDL^T on a matrix exported by helisim (docs/performance.md).

    pip install pypardiso scipy
    EXPORT=/tmp/A.mtx cargo run --release --example solver_timing -- 6 12
    python3 benches/pardiso_compare.py /tmp/A.mtx

Prints the factorisation (analysis + numeric) and solve times, the relative residual of one
random right-hand side without refinement, and the peak memory of the Python process.
"""
import resource
import sys
import time

import numpy as np
import pypardiso
import scipy.io
import scipy.sparse as sp

A = scipy.io.mmread(sys.argv[1]).tocsr()  # lower triangle, symmetric storage: expanded
n = A.shape[0]
b = np.random.default_rng(0).standard_normal(n)
solver = pypardiso.PyPardisoSolver(mtype=-2)  # real symmetric indefinite
Au = sp.triu(A, format="csr")
t = time.time()
solver.factorize(Au)
tf = time.time() - t
t = time.time()
x = solver.solve(Au, b)
ts = time.time() - t
r = np.linalg.norm(b - A @ x) / np.linalg.norm(b)
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6
print(f"n {n} PARDISO LDLT factor {tf:.2f}s solve {ts:.2f}s residual {r:.1e} peak RSS {peak:.2f} GB")
