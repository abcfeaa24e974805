"""Anderson mixing of modified-Newton updates (wingstore.solvers.anderson)."""

from __future__ import annotations

import numpy as np

from wingstore.solvers.anderson import Anderson


def _iterate(depth: int, a: np.ndarray, b: np.ndarray, p_inv: np.ndarray, n_iter: int):
    x = np.zeros(b.size)
    hist = Anderson(depth)
    res = []
    for _ in range(n_iter):
        r = a @ x - b
        res.append(np.linalg.norm(r) / np.linalg.norm(b))
        x = x + hist.update(x, -p_inv @ r)
    return np.array(res)


def test_anderson_on_a_linear_map_terminates_like_gmres() -> None:
    """For a linear fixed-point map ``x -> x - P^-1 (A x - b)`` Anderson mixing with a
    history as long as the dimension is essentially GMRES on the preconditioned system
    (Walker & Ni 2011, SIAM J. Numer. Anal. 49(4), Theorem 2.2), so it reaches round-off
    within n + 1 iterations, where the plain chord (Jacobi) iteration contracts by its
    spectral radius only.  Checked on a 6 x 6 SPD matrix with a Jacobi preconditioner:
    AA(6) below 1e-10 after 8 iterations; plain iteration still above 1e-3; depth 0 is
    the plain iteration exactly."""
    rng = np.random.default_rng(4)
    m = rng.normal(size=(6, 6))
    a = m @ m.T + 0.5 * np.eye(6)
    b = rng.normal(size=6)
    p_inv = np.diag(1.0 / np.diag(a)) * 0.5  # damped Jacobi: convergent, slow
    rho = max(abs(np.linalg.eigvals(np.eye(6) - p_inv @ a)))
    assert rho < 1.0
    plain = _iterate(0, a, b, p_inv, 9)
    mixed = _iterate(6, a, b, p_inv, 9)
    assert mixed[8] < 1e-10
    assert plain[8] > 1e-3
    x = np.zeros(6)
    for _ in range(3):  # depth 0 returns the plain update unchanged
        f = -p_inv @ (a @ x - b)
        assert np.array_equal(Anderson(0).update(x, f), f)
        x = x + f


def test_history_carries_secant_pairs_to_the_next_solve() -> None:
    """Maps that differ by a constant, ``x -> x - P^-1 (A x - b_k)``, have the same
    difference pairs; a solve started with the previous solve's history
    (:attr:`Anderson.history`) therefore begins with the secant information already
    in place (Walker & Ni 2011, eq. 2.1: the least-squares problem only involves the
    differences). Checked on a 6 x 6 SPD system with a damped Jacobi map: with the 6
    pairs of a first solve carried (they span the space), the second solve's first
    update is a Newton step, so its relative residual is below 1e-10 after one
    iteration, where a fresh history is still above 1e-4 after two; the history round-trips
    (oldest first) and an empty one is a fresh start."""
    rng = np.random.default_rng(5)
    m = rng.normal(size=(6, 6))
    a = m @ m.T + 0.5 * np.eye(6)
    p_inv = np.diag(1.0 / np.diag(a)) * 0.5

    def solve(hist: Anderson, b: np.ndarray, n_iter: int) -> list[float]:
        x = np.zeros(6)
        res = []
        for _ in range(n_iter):
            r = a @ x - b
            res.append(float(np.linalg.norm(r) / np.linalg.norm(b)))
            x = x + hist.update(x, -p_inv @ r)
        return res

    first = Anderson(6)
    solve(first, rng.normal(size=6), 7)  # 6 pairs, before round-off shrinks them
    h = first.history
    assert h.shape == (2, 6, 6)
    again = Anderson(6, h)
    assert np.array_equal(again.history, h)
    b2 = rng.normal(size=6)
    carried = solve(again, b2, 4)
    fresh = solve(Anderson(6), b2, 4)
    assert carried[1] < 1e-10
    assert fresh[2] > 1e-4
    assert Anderson(3, np.zeros((2, 0, 0))).history.shape == (2, 0, 0)
