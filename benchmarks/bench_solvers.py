"""Timing of the generic structural solvers on a plate-sized sparse system.

Prints each figure and its target. Run: ``.venv/bin/python benchmarks/bench_solvers.py``.
System: ~700 nodes x 6 DOF (the seed's model size, 649 shells), stiffness with
the sparsity of a quad-shell mesh (9-node stencil x 6x6 blocks), lumped mass.
Targets (seed: 1000 steps at dt = 1 ms should take well under a minute):

* sparse factorisation (Cholesky) of the effective tangent: < 50 ms
* linear Newmark step, full Newton (factorise each step): < 60 ms
* linear Newmark step reusing the factorisation: < 5 ms
* 20 lowest modes (shift-invert Lanczos): < 2 s
* monolithic tangent with a wing aero block G^T Z G (m = n/6 uz freedoms):
  Woodbury factorisation vs dense LU, informative
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import scipy.sparse as sp

from wingstore.solvers import (
    DynamicProblem,
    LowRank,
    Stepper,
    StepperConfig,
    factorize,
    initial_state,
    solve_modes,
    step,
)
from wingstore.solvers._linalg import add
from wingstore.solvers.dynamics import DYNAMIC_NEWTON


def plate_like(nx: int = 27, ny: int = 26) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """SPD stiffness with a 9-point nodal stencil and dense 6x6 nodal blocks, lumped mass."""

    def lap(n):
        return sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1])

    nodal = sp.kron(lap(nx), sp.identity(ny)) + sp.kron(sp.identity(nx), lap(ny))
    nodal = nodal + 0.25 * sp.kron(abs(lap(nx)), abs(lap(ny)))  # corner couplings
    rng = np.random.default_rng(0)
    b = rng.standard_normal((6, 6))
    block = b @ b.T + 6 * np.eye(6)
    k = (sp.kron(nodal, block) + 1e-3 * sp.identity(6 * nx * ny)).tocsr() * 1e3
    m = sp.diags(rng.uniform(1e-3, 2e-3, 6 * nx * ny)).tocsr()
    return k, m


def _best(fun, n_rep: int) -> float:
    fun()
    times = []
    for _ in range(n_rep):
        t0 = time.perf_counter()
        fun()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    k, m = plate_like()
    n = k.shape[0]
    print(f"system: n = {n} DOF, nnz(K) = {k.nnz}")
    dt = 1e-3
    keff = (4.0 / dt**2) * m + k
    t_lu = _best(lambda: factorize(keff), 5)
    print(f"sparse factorisation of the tangent:   {1e3 * t_lu:8.2f} ms  (target < 50 ms)")

    prob = DynamicProblem(mass=m, internal=lambda q: (k @ q, k), damping=1e-4 * k)
    rng = np.random.default_rng(1)
    s0 = initial_state(prob, 0.0, 1e-3 * rng.standard_normal(n), np.zeros(n))
    cfg = StepperConfig(Stepper.NEWMARK)
    t_full = _best(lambda: step(prob, s0, dt, cfg), 5)
    print(f"Newmark step, full Newton:             {1e3 * t_full:8.2f} ms  (target < 60 ms)")
    _, info = step(prob, s0, dt, cfg)
    opts = replace(DYNAMIC_NEWTON, modified=True)
    t_reuse = _best(lambda: step(prob, s0, dt, cfg, opts, info.factorization), 10)
    print(f"Newmark step, reused factorisation:    {1e3 * t_reuse:8.2f} ms  (target < 5 ms)")
    cfg_ga = StepperConfig(Stepper.GENERALIZED_ALPHA, 0.9)
    _, info_ga = step(prob, s0, dt, cfg_ga)
    t_ga = _best(lambda: step(prob, s0, dt, cfg_ga, opts, info_ga.factorization), 10)
    print(f"gen.-alpha step, reused factorisation: {1e3 * t_ga:8.2f} ms  (target < 5 ms)")

    t_eig = _best(lambda: solve_modes(k, m, 20), 2)
    print(f"20 lowest modes (eigsh shift-invert):  {t_eig:8.3f} s   (target < 2 s)")

    n_wing = n // 6
    g = sp.csr_matrix(
        (np.ones(n_wing), (np.arange(n_wing), 6 * np.arange(n_wing) + 2)), (n_wing, n)
    )
    z = 1e2 * rng.standard_normal((n_wing, n_wing))
    lowrank = add(keff, LowRank(g, z), -1.0)
    t_wood = _best(lambda: factorize(lowrank), 1)
    fac_w = factorize(lowrank)
    b = rng.standard_normal(n)
    t_wsolve = _best(lambda: fac_w.solve(b), 5)
    print(f"sparse + G^T Z G (m = {n_wing}), Woodbury:  {t_wood:8.3f} s   (informative)")
    print(f"  its solve:                           {1e3 * t_wsolve:8.2f} ms  (target < 10 ms)")
    dense = lowrank.toarray()
    t_dense = _best(lambda: factorize(dense), 1)
    print(f"same matrix, dense LU:                 {t_dense:8.3f} s   (informative)")


if __name__ == "__main__":
    main()
