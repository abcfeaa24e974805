"""Factorisations, including the sparse + low-rank (Woodbury) form (wingstore.solvers._linalg)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from wingstore.errors import SolverError
from wingstore.solvers import (
    DynamicProblem,
    ExternalForce,
    LowRank,
    StaticProblem,
    Stepper,
    StepperConfig,
    factorize,
    initial_state,
    integrate,
    solve_static,
)
from wingstore.solvers._linalg import add


def _setup(n=60, m=12, seed=0):
    rng = np.random.default_rng(seed)
    lap = sp.diags([-np.ones(n - 1), 2.5 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1]).tocsr()
    g = sp.random(m, n, density=0.2, random_state=seed, format="csr")
    z = rng.standard_normal((m, m))  # non-symmetric, like an aerodynamic block
    return lap, g, z, rng


def test_woodbury_solve_matches_dense():
    """(S + c G^T Z G) x = b by Woodbury equals the dense LU solve to 1e-10.

    Source: Sherman-Morrison-Woodbury identity (Golub & Van Loan 2013, §2.1.4).
    One and several right-hand sides; two low-rank terms with different
    bases (stacked) and with the same basis (cores summed).
    """
    s, g, z, rng = _setup()
    lr = LowRank(g, z)
    a = add(add(s, lr, -0.7), LowRank(g, 0.3 * z), 2.0)  # same basis: merged
    a2 = add(a, LowRank(sp.random(5, 60, density=0.3, random_state=9, format="csr"), np.eye(5)))
    for mat in (a, a2):
        dense = mat.toarray()
        b = rng.standard_normal((60, 3))
        x = factorize(mat).solve(b)
        np.testing.assert_allclose(x, np.linalg.solve(dense, b), rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(mat @ b[:, 0], dense @ b[:, 0], rtol=1e-12)
        x1 = factorize(mat).solve(b[:, 0])
        assert x1.shape == (60,)


def test_singular_sparse_part_raises():
    """A singular matrix is a SolverError, not a silent NaN."""
    with pytest.raises(SolverError):
        factorize(sp.csr_matrix((3, 3)))


def test_lowrank_jacobian_in_static_and_dynamic_solvers():
    """LowRank Jacobians give the same results as their dense equivalents.

    Static: f_ext = f0 + G^T Z G q with a cubic-spring structure (tolerance
    1e-10). Dynamic: load -G^T (Zq G q + Zv G v + Za G a) with Newmark, 50
    steps, monolithic; trajectories agree to 1e-10 relative and take one
    iteration per step on the linear structure.
    """
    n, m = 40, 8
    s, g, z, rng = _setup(n, m, seed=1)
    k = 100.0 * s
    kd = 5.0 * z
    f0 = rng.standard_normal(n)

    def internal(q):
        return k @ q + q**3, (k + sp.diags(3 * q**2)).tocsr()

    lr = LowRank(g, kd)
    dense = lr.toarray()
    p_lr = solve_static(StaticProblem(internal, lambda q: (f0 + lr @ q, lr)), np.zeros(n))
    p_de = solve_static(StaticProblem(internal, lambda q: (f0 + dense @ q, dense)), np.zeros(n))
    np.testing.assert_allclose(p_lr.q_final, p_de.q_final, rtol=1e-10, atol=1e-12)
    np.testing.assert_array_equal(p_lr.iterations, p_de.iterations)

    zq, zv, za = 5.0 * z, 0.1 * rng.standard_normal((m, m)), 0.05 * np.eye(m)

    def ext(low_rank: bool):
        def f(t, q, v, a):
            force = -(g.T @ (zq @ (g @ q) + zv @ (g @ v) + za @ (g @ a))) + f0 * np.cos(t)
            if low_rank:
                return ExternalForce(force, LowRank(g, -zq), LowRank(g, -zv), LowRank(g, -za))
            return ExternalForce(
                force,
                LowRank(g, -zq).toarray(),
                LowRank(g, -zv).toarray(),
                LowRank(g, -za).toarray(),
            )

        return f

    trajs = []
    for low_rank in (True, False):
        prob = DynamicProblem(
            mass=sp.identity(n, format="csr"),
            internal=lambda q: (k @ q, k),
            external=ext(low_rank),
        )
        s0 = initial_state(prob, 0.0, np.zeros(n), np.zeros(n))
        trajs.append(integrate(prob, s0, 0.01, 50, StepperConfig(Stepper.GENERALIZED_ALPHA, 0.8)))
    scale = np.abs(trajs[1].q).max()
    np.testing.assert_allclose(trajs[0].q, trajs[1].q, rtol=0, atol=1e-10 * scale)
    assert np.all(trajs[0].iterations == 1)


def test_factorization_with_reused_ordering_solves_a_new_matrix() -> None:
    """A symmetric-mode LU returns its fill-reducing ordering; factorising another matrix
    of the same pattern with it (no minimum-degree pass) solves that matrix.  Source:
    construction (``A[p][:, p] = L U``).  Tolerance: 1e-10 relative residual for a
    well-conditioned SPD matrix; and the ordered path falls back to the default one for
    a matrix whose diagonal pivot vanishes (here a symmetric indefinite one with a zero
    diagonal)."""
    n = 80
    rng = np.random.default_rng(3)
    a = sp.random(n, n, density=0.05, random_state=2)
    a = (a + a.T + sp.eye(n) * 5.0).tocsc()
    f0 = factorize(a)
    assert f0.ordering is not None and sorted(f0.ordering) == list(range(n))
    b = sp.csc_matrix(a.copy())
    b.data = b.data * (1.0 + 0.1 * rng.random(b.data.size))
    b = ((b + b.T) * 0.5).tocsc()
    f1 = factorize(b, like=f0)
    rhs = rng.normal(size=(n, 2))
    x = f1.solve(rhs)
    assert np.linalg.norm(b @ x - rhs) <= 1e-10 * np.linalg.norm(rhs)
    saddle = sp.bmat(
        [[sp.eye(2), sp.csc_matrix(np.ones((2, 1)))], [sp.csc_matrix(np.ones((1, 2))), None]]
    ).tocsc()
    from wingstore.solvers._linalg import Factorization

    fake = Factorization(3, lambda x: x, np.array([2, 0, 1]), saddle.nnz)
    fs = factorize(saddle, like=fake)
    y = fs.solve(np.array([1.0, 2.0, 3.0]))
    assert np.allclose(saddle @ y, [1.0, 2.0, 3.0], atol=1e-12)


def _spd_grid(nx: int = 7, ny: int = 6, seed: int = 0) -> sp.csc_matrix:
    """SPD matrix on a 2-D grid with 3x3 node blocks: ``kron(L2, S) + I`` (Kronecker
    product of SPD factors plus the identity; Horn & Johnson, Topics, Thm 4.2.12)."""
    rng = np.random.default_rng(seed)

    def lap1(k):
        return sp.diags([-np.ones(k - 1), 2 * np.ones(k), -np.ones(k - 1)], [-1, 0, 1])

    l2 = sp.kron(lap1(nx), sp.eye(ny)) + sp.kron(sp.eye(nx), lap1(ny))
    g = rng.standard_normal((3, 3))
    return (sp.kron(l2, g @ g.T + 3 * np.eye(3)) + sp.eye(3 * nx * ny)).tocsc()


def test_factorize_paths_cholesky_superlu() -> None:
    """``factorize`` picks the sparse Cholesky for exactly symmetric positive definite
    matrices, Cholesky of the symmetric part + Woodbury for a skew part on a few
    freedoms (here one entry one ulp off), and SuperLU otherwise (skew part
    everywhere; symmetric indefinite), and every path solves its matrix: relative
    residual <= 1e-12 (backward-stable factorisations of well-conditioned matrices,
    Higham 2002, Thms 9.3 and 10.4; the Woodbury identity, Golub & Van Loan 2013,
    §2.1.4).
    ``like=`` a Cholesky factorisation of the same pattern reuses its symbolic
    analysis (the same object) for new values, and falls back to SuperLU with the
    same ordering for a non-symmetric or an indefinite matrix of that pattern."""
    from wingstore.solvers._linalg import FactorMethod

    a = _spd_grid()
    n = a.shape[0]
    rng = np.random.default_rng(1)
    rhs = rng.standard_normal((n, 3))

    def check(fac, mat, method):
        assert fac.method is method
        b2 = np.random.default_rng(5).standard_normal((mat.shape[0], 3))
        for b in (b2, b2[:, 0]):
            x = fac.solve(b)
            assert x.shape == b.shape
            assert np.linalg.norm(mat @ x - b) <= 1e-12 * np.linalg.norm(b)

    f0 = factorize(a)
    check(f0, a, FactorMethod.CHOLESKY)
    assert f0.symbolic is not None and np.array_equal(np.sort(f0.ordering), np.arange(n))
    # new values, same pattern: symbolic reused
    a2 = a.copy()
    a2.data = a2.data * (1.0 + 0.2 * rng.random(a2.nnz))
    a2 = ((a2 + a2.T) * 0.5 + sp.eye(n)).tocsc()
    f1 = factorize(a2, like=f0)
    check(f1, a2, FactorMethod.CHOLESKY)
    assert f1.symbolic is f0.symbolic
    # not symmetric by one ulp in one entry: Cholesky of the symmetric part + Woodbury
    a3 = a2.copy()
    k = np.flatnonzero(a3.indices != np.repeat(np.arange(n), np.diff(a3.indptr)))[3]
    a3.data[k] = np.nextafter(a3.data[k], np.inf)
    f3 = factorize(a3, like=f0)
    check(f3, a3, FactorMethod.CHOLESKY_WOODBURY)
    assert f3.symbolic is f0.symbolic
    check(factorize(a3), a3, FactorMethod.CHOLESKY_WOODBURY)
    # a skew part on every freedom: SuperLU with the Cholesky ordering
    a6 = a2.copy()
    a6.data = a6.data * (1.0 + 0.01 * rng.random(a6.nnz))
    check(factorize(a6, like=f0), a6, FactorMethod.SUPERLU_SYMMETRIC)
    check(factorize(a6), a6, FactorMethod.SUPERLU_SYMMETRIC)
    # symmetric indefinite (shift past the smallest eigenvalue): SuperLU
    lam = np.linalg.eigvalsh(a.toarray())
    a4 = (a - 0.5 * (lam[0] + lam[1]) * sp.eye(n)).tocsc()
    check(factorize(a4, like=f0), a4, FactorMethod.SUPERLU_SYMMETRIC)
    check(factorize(a4), a4, FactorMethod.SUPERLU_SYMMETRIC)
    # another pattern: a fresh analysis
    a5 = _spd_grid(5, 4, seed=2)
    f5 = factorize(a5, like=f0)
    assert f5.method is FactorMethod.CHOLESKY and f5.symbolic is not f0.symbolic
    check(f5, a5, FactorMethod.CHOLESKY)
    # CSR input and non-canonical (duplicate entries) input
    check(factorize(a.tocsr(), like=f0), a, FactorMethod.CHOLESKY)
    coo = sp.coo_matrix(a)
    dup = sp.coo_matrix(
        (np.r_[coo.data * 0.5, coo.data * 0.5], (np.r_[coo.row, coo.row], np.r_[coo.col, coo.col])),
        shape=a.shape,
    )
    check(factorize(dup.tocsc()), a, FactorMethod.CHOLESKY)
    # Woodbury on a symmetric sparse part uses the Cholesky inside
    g = sp.random(4, n, density=0.3, random_state=3, format="csr")
    lr = add(a, LowRank(g, rng.standard_normal((4, 4))))
    x = factorize(lr).solve(rhs)
    assert np.linalg.norm(lr.toarray() @ x - rhs) <= 1e-10 * np.linalg.norm(rhs)


def test_cholesky_woodbury_skew_part() -> None:
    """A symmetric positive definite matrix plus a skew-symmetric block on 6 freedoms
    (two neighbouring nodes; like the store's aerodynamic damping) is factorised as
    Cholesky of ``S`` plus the Woodbury correction; the solution equals the dense LU
    solution to 1e-12 relative (Golub & Van Loan 2013, §2.1.4), for one and several
    right-hand sides, fresh and with ``like=`` (the symbolic analysis reused)."""
    from wingstore.solvers._linalg import FactorMethod

    a = _spd_grid(6, 6, seed=4)
    n = a.shape[0]
    rng = np.random.default_rng(8)
    idx = np.arange(6)  # the freedoms of nodes 0 and 1, coupled in the pattern of a
    blk = 3.0 * rng.standard_normal((6, 6))
    skew = sp.csc_matrix(((blk - blk.T).ravel(), (np.repeat(idx, 6), np.tile(idx, 6))), (n, n))
    mat = (a + skew).tocsc()
    assert mat.nnz == a.nnz  # same pattern
    dense = mat.toarray()
    f0 = factorize(a)
    for fac in (factorize(mat), factorize(mat, like=f0)):
        assert fac.method is FactorMethod.CHOLESKY_WOODBURY
        b = rng.standard_normal((n, 2))
        ref = np.linalg.solve(dense, b)
        assert np.linalg.norm(fac.solve(b) - ref) <= 1e-12 * np.linalg.norm(ref)
        assert np.linalg.norm(fac.solve(b[:, 0]) - ref[:, 0]) <= 1e-12 * np.linalg.norm(ref)
    assert factorize(mat, like=f0).symbolic is f0.symbolic


def test_factorize_single_precision_paths() -> None:
    """``factorize(a, precision=Precision.SINGLE)``: the plain Cholesky, the Cholesky +
    skew Woodbury and the sparse + LowRank Woodbury (its sparse part by Cholesky) paths
    record SINGLE and their one-vector solves are approximate, relative error 1e-10 ..
    1e-5 against the dense solve (the float32 rounding of ``L``, u_32 = 6e-8, times the
    conditioning of these well-conditioned matrices; Higham 2002, Thm 10.3), while
    several right-hand sides are exact (float64 values, <= 1e-12); SuperLU (a skew part
    everywhere) and dense LU ignore it (DOUBLE, exact). The default stays DOUBLE and
    exact (<= 1e-12), and ``like=`` a single-precision factorisation reuses its analysis."""
    from wingstore.solvers._linalg import FactorMethod, Precision

    a = _spd_grid(6, 6, seed=4)
    n = a.shape[0]
    rng = np.random.default_rng(8)
    idx = np.arange(6)
    blk = 3.0 * rng.standard_normal((6, 6))
    skew = sp.csc_matrix(((blk - blk.T).ravel(), (np.repeat(idx, 6), np.tile(idx, 6))), (n, n))
    g = sp.random(4, n, density=0.3, random_state=3, format="csr")
    lr = add(a, LowRank(g, rng.standard_normal((4, 4))))
    a6 = a.copy()
    a6.data = a6.data * (1.0 + 0.01 * rng.random(a6.nnz))
    b = rng.standard_normal(n)
    bk = rng.standard_normal((n, 3))
    single = Precision.SINGLE
    cases = (
        (a, FactorMethod.CHOLESKY, single),
        ((a + skew).tocsc(), FactorMethod.CHOLESKY_WOODBURY, single),
        (lr, FactorMethod.WOODBURY, single),
        (a6, FactorMethod.SUPERLU_SYMMETRIC, Precision.DOUBLE),
        (a.toarray(), FactorMethod.DENSE, Precision.DOUBLE),
    )
    for mat, method, recorded in cases:
        dense = mat.toarray() if hasattr(mat, "toarray") else mat
        ref, refk = np.linalg.solve(dense, b), np.linalg.solve(dense, bk)
        fac = factorize(mat, precision=single)
        assert fac.method is method and fac.precision is recorded
        err = np.linalg.norm(fac.solve(b) - ref) / np.linalg.norm(ref)
        if recorded is single:
            assert 1e-10 < err < 1e-5, (method, err)
        else:
            assert err <= 1e-12
        assert np.linalg.norm(fac.solve(bk) - refk) <= 1e-12 * np.linalg.norm(refk)
        exact = factorize(mat)
        assert exact.precision is Precision.DOUBLE
        assert np.linalg.norm(exact.solve(b) - ref) <= 1e-12 * np.linalg.norm(ref)
    f0 = factorize(a, precision=single)
    a2 = (a + sp.eye(n)).tocsc()
    f1 = factorize(a2, like=f0, precision=single)
    assert f1.symbolic is f0.symbolic and f1.precision is single
    assert factorize(a2, like=f0).precision is Precision.DOUBLE
