"""Shared pieces of the benchmark scripts (not a benchmark itself).

``import _common`` first thing in a script (the scripts run as
``python benchmarks/bench_x.py``, so this folder is on ``sys.path``): it limits numba
and BLAS to one thread before they are imported, as every target is "on one core".
"""

from __future__ import annotations

import os

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import time  # noqa: E402
from collections.abc import Callable  # noqa: E402

import numpy as np  # noqa: E402


def best(fn: Callable[[], object], repeat: int = 7, number: int = 3) -> float:
    """Best mean time [s] of ``number`` calls over ``repeat`` rounds, after one warm-up
    call (JIT compilation, cache load): the figure least disturbed by other work on
    a shared machine."""
    fn()
    out = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(number):
            fn()
        out = min(out, (time.perf_counter() - t) / number)
    return out


def deformed_effective_matrix(model, tip: float = 0.02, dt: float = 1e-3):
    """The Newmark effective matrix ``4/dt^2 M + 2/dt C + K_t(q)`` (CSC, sorted) of a
    structure deformed in its first mode to a tip deflection ``tip`` [m], and that
    state ``q``: the matrix the time step of a large-amplitude march factorises."""
    from wingstore.structure.model import dynamic_problem, natural_modes

    phi = natural_modes(model, 1).shapes[:, 0]
    q = phi * tip / np.abs(model.expand(phi)[model.wing_nodes, 2]).max()
    prob = dynamic_problem(model)
    _, k = model.internal(q)
    a = (model.mass * (4 / dt**2) + prob.damping * (2 / dt) + k).tocsc()
    a.sort_indices()
    return a, q
