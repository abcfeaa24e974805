"""Sherman-Morrison-Woodbury solve of a sparse matrix plus a dense wing block."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from wingstore.coupling.lowrank import lowrank_factorize


def test_woodbury_matches_dense_solve() -> None:
    """(K - G^T Z G) x = b solved by Woodbury equals the dense solve to 1e-10 relative
    (Golub & Van Loan, eq. 2.1.4), for a non-symmetric Z and a selection G."""
    rng = np.random.default_rng(0)
    n, m = 60, 12
    k = sp.random(n, n, density=0.1, random_state=1) + sp.eye(n) * 10.0
    sel = rng.choice(n, m, replace=False)
    g = sp.csr_matrix((np.ones(m), (np.arange(m), sel)), shape=(m, n))
    z = rng.normal(size=(m, m))
    b = rng.normal(size=n)
    x = lowrank_factorize(k.tocsc(), g, z).solve(b)
    dense = k.toarray() - g.T.toarray() @ z @ g.toarray()
    ref = np.linalg.solve(dense, b)
    assert np.linalg.norm(x - ref) <= 1e-10 * np.linalg.norm(ref)


def test_single_precision_sparse_part() -> None:
    """``lowrank_factorize(..., precision=SINGLE)`` on a symmetric positive definite
    ``K`` (its Cholesky path) and a non-symmetric ``Z``: the solve's relative error
    against the dense solve is 1e-10 .. 1e-5 (the float32 copy of the sparse factor,
    u_32 = 6e-8; Higham 2002, Thm 10.3), iterative refinement with it and the float64
    residual reaches 1e-12 in 3 iterations (Higham 2002, §12.1), ``with_sparse`` keeps
    the precision (and the float32 ``P``) unless told otherwise, the float32 ``P``
    product is accumulated in float64, and the default stays exact (1e-10)."""
    from wingstore.coupling.lowrank import _matvec
    from wingstore.solvers._linalg import Precision

    rng = np.random.default_rng(2)
    n, m = 80, 10
    r = sp.random(n, n, density=0.05, random_state=3)
    k = (r @ r.T + sp.eye(n) * 2.0).tocsc()
    sel = rng.choice(n, m, replace=False)
    g = sp.csr_matrix((np.ones(m), (np.arange(m), sel)), shape=(m, n))
    z = 0.3 * rng.normal(size=(m, m))
    dense = k.toarray() - g.T.toarray() @ z @ g.toarray()
    b = rng.normal(size=n)
    ref = np.linalg.solve(dense, b)
    single = lowrank_factorize(k, g, z, precision=Precision.SINGLE)
    assert single.precision is Precision.SINGLE
    err = np.linalg.norm(single.solve(b) - ref) / np.linalg.norm(ref)
    assert 1e-10 < err < 1e-5
    x = np.zeros(n)
    for _ in range(3):
        x = x + single.solve(b - dense @ x)
    assert np.linalg.norm(x - ref) <= 1e-12 * np.linalg.norm(ref)
    k2 = (k + sp.eye(n)).tocsc()
    s2 = single.with_sparse(k2)
    assert s2.precision is Precision.SINGLE and s2.p32 is single.p32
    assert single.p32.dtype == np.float32
    d2 = single.with_sparse(k2, Precision.DOUBLE)
    assert d2.precision is Precision.DOUBLE and d2.p32 is None
    exact = lowrank_factorize(k, g, z)
    assert exact.precision is Precision.DOUBLE and exact.p32 is None
    assert exact.with_sparse(k2, Precision.SINGLE).p32 is not None
    # the float32 P product accumulates in float64: that of the rounded P to 1e-14
    w = rng.normal(size=m)
    pw = _matvec(single.p32, w)
    ref_pw = single.p32.astype(np.float64) @ w
    assert np.linalg.norm(pw - ref_pw) <= 1e-14 * np.linalg.norm(ref_pw)
    assert np.linalg.norm(exact.solve(b) - ref) <= 1e-10 * np.linalg.norm(ref)
