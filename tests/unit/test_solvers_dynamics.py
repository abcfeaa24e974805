"""Unit tests of the time-integration building blocks (wingstore.solvers.dynamics)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import scipy.sparse as sp

from wingstore.errors import InputError, SolverError
from wingstore.solvers import (
    STEPPERS,
    DynamicProblem,
    ExternalForce,
    State,
    Stepper,
    StepperConfig,
    initial_state,
    integrate,
    step,
    stepper_parameters,
    taylor_predictor,
)
from wingstore.solvers.dynamics import DYNAMIC_NEWTON


def _linear(n=3, c=0.0):
    k = sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1]).tocsr() * 50.0
    return DynamicProblem(
        mass=sp.identity(n, format="csr"),
        internal=lambda q: (k @ q, k),
        damping=c * sp.identity(n, format="csr") if c else None,
    )


def test_taylor_predictor_exact_for_constant_acceleration():
    """q + dt v + dt^2 a / 2 is exact for uniformly accelerated motion (Taylor series)."""
    s = State(t=1.0, q=np.array([1.0, 2.0]), v=np.array([0.5, -1.0]), a=np.array([2.0, 0.0]))
    p = taylor_predictor(s, 0.1)
    assert p.t == pytest.approx(1.1)
    np.testing.assert_allclose(p.q, [1.0 + 0.05 + 0.01, 2.0 - 0.1], rtol=1e-14)
    np.testing.assert_allclose(p.v, [0.7, -1.0], rtol=1e-14)
    np.testing.assert_allclose(p.a, s.a)


def test_initial_state_is_consistent_with_added_mass():
    """a0 solves (M + Ma) a0 = F0 - C v0 - K q0 when f_ext = F0 - Ma a (tol 1e-12)."""
    prob0 = _linear(3, c=0.3)
    ma = np.diag([0.5, 1.0, 2.0])
    f0 = np.array([1.0, -2.0, 0.5])
    prob = replace(prob0, external=lambda t, q, v, a: ExternalForce(f=f0 - ma @ a, df_da=-ma))
    q0, v0 = np.array([0.1, 0.0, -0.1]), np.array([0.0, 1.0, 0.0])
    s = initial_state(prob, 0.0, q0, v0)
    k = prob.internal(q0)[1].toarray()
    a_ref = np.linalg.solve(np.eye(3) + ma, f0 - 0.3 * v0 - k @ q0)
    np.testing.assert_allclose(s.a, a_ref, rtol=1e-12)
    np.testing.assert_allclose(s.force, k @ q0 - (f0 - ma @ a_ref), rtol=1e-12)


def test_factorisation_reuse_matches_full_newton():
    """Modified Newton with the factorisation carried across steps reproduces full Newton.

    For a linear constant-coefficient problem the tangent is constant, so the
    two must agree to round-off (1e-12 relative), with one iteration per step.
    """
    prob = _linear(4, c=0.1)
    s0 = initial_state(prob, 0.0, np.array([0.01, 0.0, -0.02, 0.0]), np.zeros(4))
    cfg = StepperConfig(Stepper.GENERALIZED_ALPHA, 0.6)
    full = integrate(prob, s0, 0.01, 50, cfg)
    reuse = integrate(prob, s0, 0.01, 50, cfg, replace(DYNAMIC_NEWTON, modified=True))
    np.testing.assert_allclose(reuse.q, full.q, rtol=0, atol=1e-12 * np.abs(full.q).max())
    assert np.all(reuse.iterations == 1)


def test_single_precision_factorisation_is_a_preconditioner():
    """Modified Newton with ``factor_precision=SINGLE`` (a float32 copy of the sparse
    Cholesky factor, :class:`~wingstore.solvers.cholesky.Precision`) on the linear
    problem of :func:`test_factorisation_reuse_matches_full_newton`: the solve is no
    longer exact (relative error ~u_32 = 6e-8), so each step takes 2 iterations instead
    of 1 (the second contracts the residual by ~1e-8, the chord method's linear rate,
    Kelley 1995, ch. 5), and the march reproduces full Newton to round-off (1e-12
    relative): the residual is float64, only the correction is approximate."""
    from wingstore.solvers._linalg import Precision

    prob = _linear(4, c=0.1)
    s0 = initial_state(prob, 0.0, np.array([0.01, 0.0, -0.02, 0.0]), np.zeros(4))
    cfg = StepperConfig(Stepper.GENERALIZED_ALPHA, 0.6)
    full = integrate(prob, s0, 0.01, 50, cfg)
    opts = replace(DYNAMIC_NEWTON, modified=True, factor_precision=Precision.SINGLE)
    single = integrate(prob, s0, 0.01, 50, cfg, opts)
    np.testing.assert_allclose(single.q, full.q, rtol=0, atol=1e-12 * np.abs(full.q).max())
    assert np.all(single.iterations == 2)
    _, info = step(prob, s0, 0.01, cfg, opts)
    assert info.factorization.precision is Precision.SINGLE
    assert info.residual_norms[1] < 1e-6 * info.residual_norms[0]


def test_step_caches_force_and_equilibrium_for_newmark():
    """With alpha_f = alpha_m = 0 the converged state satisfies M a + C v + f_int = f_ext.

    Tolerance: the Newton residual tolerance (1e-10 relative).
    """
    prob = _linear(3, c=0.2)
    s0 = initial_state(prob, 0.0, np.array([0.0, 0.02, 0.0]), np.zeros(3))
    s1, info = step(prob, s0, 0.01)
    k = prob.internal(s1.q)[1]
    r = s1.a + 0.2 * s1.v + k @ s1.q
    assert np.linalg.norm(r) <= 1e-9 * np.linalg.norm(k @ s1.q)
    np.testing.assert_allclose(s1.force, k @ s1.q, rtol=1e-14)
    assert info.converged and info.iterations == 1


def test_registry_parameters():
    """Registry: Newmark (1/4, 1/2); generalized-alpha at rho_inf = 1 is the trapezoidal rule
    with alpha_m = alpha_f = 1/2 (Chung & Hulbert 1993, eq. 25); HHT gamma = 1/2 + alpha_f.
    """
    assert set(STEPPERS) == set(Stepper)
    nm = stepper_parameters(StepperConfig(Stepper.NEWMARK))
    assert (nm.beta, nm.gamma, nm.alpha_m, nm.alpha_f) == (0.25, 0.5, 0.0, 0.0)
    ga = stepper_parameters(StepperConfig(Stepper.GENERALIZED_ALPHA, 1.0))
    assert (ga.alpha_m, ga.alpha_f, ga.beta, ga.gamma) == pytest.approx((0.5, 0.5, 0.25, 0.5))
    hht = stepper_parameters(StepperConfig(Stepper.HHT_ALPHA, 0.5))
    assert hht.alpha_f == pytest.approx(1 / 3)
    assert hht.gamma == pytest.approx(0.5 + 1 / 3)


def test_bad_input():
    """rho_inf outside the stable range and non-positive dt are InputErrors."""
    with pytest.raises(InputError):
        StepperConfig(Stepper.HHT_ALPHA, 0.3)
    with pytest.raises(InputError):
        StepperConfig(Stepper.GENERALIZED_ALPHA, 1.2)
    prob = _linear(2)
    s0 = initial_state(prob, 0.0, np.zeros(2), np.zeros(2))
    with pytest.raises(InputError):
        step(prob, s0, 0.0)


def test_nonfinite_internal_force_raises_solver_error():
    """A structure returning NaN makes the step fail with the time in the message."""
    k = sp.identity(1, format="csr")

    def internal(q):
        return (np.array([np.nan]) if abs(q[0]) > 0.5 else q.copy()), k

    prob = DynamicProblem(mass=sp.identity(1, format="csr"), internal=internal)
    s0 = State(t=2.0, q=np.array([0.4]), v=np.array([100.0]), a=np.array([0.0]))
    with pytest.raises(SolverError, match=r"t = 2"):
        step(prob, s0, 0.01)


def test_time_step_newton_is_quadratic_with_full_jacobian():
    """The step tangent is consistent: Newton inside a step converges quadratically.

    Generalized-alpha (rho_inf = 0.7) on a hardening spring chain (s = k e + k3 e^3)
    with a q-, v- and a-dependent load carrying its Jacobians. A wrong factor in
    J (1 - alpha_f, gamma/(beta dt), 1/(beta dt^2)) would make the rate linear.
    Measured order log(r_k+1/r_k)/log(r_k/r_k-1) on the last three residuals
    >= 1.8 (measured 1.97; Dennis & Schnabel Thm 5.2.1). Negative control: the
    same step with the cubic part of df_ext/dq left out converges only
    linearly (measured order 1.000; tolerance < 1.2).
    """
    n = 4
    d = sp.diags([np.ones(n), -np.ones(n)], [0, -1], shape=(n + 1, n)).tocsr()
    k, k3 = 100.0, 5.0e5

    def internal(q):
        e = d @ q
        return d.T @ (k * e + k3 * e**3), (d.T @ sp.diags(k + 3 * k3 * e**2) @ d).tocsr()

    rng = np.random.default_rng(4)
    aq, av, aa = (s * rng.standard_normal((n, n)) for s in (20.0, 0.5, 0.1))

    def load(c3):
        def ext(t, q, v, a):
            f = -aq @ q - av @ v - aa @ a - c3 * q**3
            return ExternalForce(f=f, df_dq=-aq - np.diag(3 * c3 * q**2), df_dv=-av, df_da=-aa)

        return ext

    def order(external):
        prob = DynamicProblem(
            mass=sp.identity(n, format="csr"), internal=internal, external=external
        )
        s0 = initial_state(prob, 0.0, np.array([0.05, -0.04, 0.06, 0.02]), np.zeros(n))
        opts = replace(DYNAMIC_NEWTON, rtol=1e-15, atol=1e-16, max_iter=60)
        _, info = step(prob, s0, 0.02, StepperConfig(Stepper.GENERALIZED_ALPHA, 0.7), opts)
        r = info.residual_norms
        r = r[r > 1e-11 * r[0]]
        assert len(r) >= 4
        return np.log(r[-1] / r[-2]) / np.log(r[-2] / r[-3])

    assert order(load(0.2)) >= 1.8
    full = load(1.0e5)

    def partial(t, q, v, a):  # drops the cubic part of df_ext/dq
        e = full(t, q, v, a)
        return ExternalForce(f=e.f, df_dq=-aq, df_dv=-av, df_da=-aa)

    assert order(full) >= 1.8
    assert order(partial) < 1.2


def _duffing_chain(n=4, k3=2e4):
    """Fixed-free spring chain with cubic springs ``f = k d + k3 d^3`` per spring (SDOF
    Duffing oscillators in series): a hardening tangent that changes along the motion."""
    k = 50.0

    def internal(q):
        d = np.diff(np.concatenate([[0.0], q]))
        t = k * d + k3 * d**3
        dt = k + 3 * k3 * d**2
        f = t.copy()
        f[:-1] -= t[1:]
        main = dt.copy()
        main[:-1] += dt[1:]
        kt = sp.diags([-dt[1:], main, -dt[1:]], [-1, 0, 1]).tocsr()
        return f, kt

    return DynamicProblem(mass=sp.identity(n, format="csr"), internal=internal)


def test_refresh_before_refactorises_at_the_predictor_after_a_slow_step():
    """Modified Newton in a march (``integrate``) on a hardening Duffing chain at large
    amplitude: the tangent frozen at an earlier state goes stale, so a step needs many
    chord iterations (linear rate, Kelley 1995 ch. 5). With ``refresh_before`` the step
    after one that needed that many updates refactorises at its predictor (``step(...,
    refactor=True)``), which restores Newton's quadratic rate there. Checked: both
    marches agree to the Newton tolerance (1e-8 of the amplitude), the refreshing one
    takes fewer iterations in total than the frozen one (refresh_before = 0, never;
    refresh_ratio = 1, no refresh within a step), and a step with ``refactor`` returns a
    new factorisation."""
    prob = _duffing_chain()
    s0 = initial_state(prob, 0.0, np.zeros(4), np.array([0.0, 0.0, 0.0, 3.0]))
    cfg = StepperConfig(Stepper.NEWMARK)
    base = replace(DYNAMIC_NEWTON, rtol=1e-11, modified=True, refresh_ratio=1.0, max_iter=200)
    frozen = integrate(prob, s0, 0.01, 60, cfg, replace(base, refresh_before=0))
    fresh = integrate(prob, s0, 0.01, 60, cfg, replace(base, refresh_before=3))
    amp = np.abs(frozen.q).max()
    assert amp > 0.05  # large amplitude: the cubic term dominates the tangent
    np.testing.assert_allclose(fresh.q, frozen.q, rtol=0, atol=1e-8 * amp)
    assert fresh.iterations.sum() < 0.8 * frozen.iterations.sum()
    s1, info = step(prob, s0, 0.01, cfg, base)
    _, again = step(prob, s1, 0.01, cfg, base, info.factorization, refactor=True)
    _, reused = step(prob, s1, 0.01, cfg, base, info.factorization)
    assert again.factorization is not info.factorization
    assert reused.factorization is info.factorization
