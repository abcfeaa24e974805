"""Force-only path, precomputed mesh data and the round-off floor of the shell kernels."""

from __future__ import annotations

import numpy as np
import pytest

from wingstore.structure.shell import (
    isotropic_section,
    shell_forces,
    shell_forces_tangent,
    shell_precompute,
)
from wingstore.structure.theory import Theory

SEC = isotropic_section(3.3e9, 0.3, 1.47e-3)


def _mesh(nx: int, ny: int, h: float, seed: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Distorted flat nx x ny quad mesh of ~h elements in z = 0, counter-clockwise."""
    xs, ys = np.meshgrid(np.arange(nx + 1) * h, np.arange(ny + 1) * h, indexing="ij")
    rng = np.random.default_rng(seed)
    xs = xs + 0.15 * h * rng.uniform(-1, 1, xs.shape)
    ys = ys + 0.15 * h * rng.uniform(-1, 1, ys.shape)
    X0 = np.column_stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)])
    idx = np.arange(X0.shape[0]).reshape(nx + 1, ny + 1)
    conn = np.column_stack(
        [idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()]
    )
    return X0, conn


def _state(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    U = rng.normal(size=(n, 6)) * np.r_[1e-4, 1e-4, 5e-3, 0.2, 0.2, 0.2]
    U[0, 3:] = [1.2, -0.8, 0.9]  # one node with a large rotation
    return U


@pytest.mark.parametrize("theory", list(Theory))
def test_force_only_path_is_bitwise_equal(theory: Theory) -> None:
    """``shell_forces`` returns exactly (np.array_equal) the forces and energies of
    ``shell_forces_tangent``, with and without a precomputed mesh.

    Source: construction (both call the same force kernel; the tangent is computed after
    it from its stored kinematics).  Tolerance: none (bitwise).
    """
    X0, conn = _mesh(4, 3, 0.02)
    U = _state(X0.shape[0])
    pre = shell_precompute(X0, conn, SEC)
    fe_t, Ke, en_t = shell_forces_tangent(X0, conn, U, SEC, theory)
    fe, en = shell_forces(X0, conn, U, SEC, theory)
    fe_p, en_p = shell_forces(X0, conn, U, SEC, theory, pre=pre)
    fe_tp, Ke_p, en_tp = shell_forces_tangent(X0, conn, U, SEC, theory, pre=pre)
    assert np.array_equal(fe, fe_t) and np.array_equal(en, en_t)
    assert np.array_equal(fe_p, fe_t) and np.array_equal(en_p, en_t)
    assert np.array_equal(fe_tp, fe_t) and np.array_equal(Ke_p, Ke)
    assert np.all(np.isfinite(Ke)) and np.abs(fe).max() > 0.0


def test_corotational_rest_state_is_exactly_force_free() -> None:
    """At ``U = 0`` the corotational forces and energy are exactly zero, even for a mesh
    far from the origin (geometry formed from displacement differences, so the initial
    frame and local coordinates are reproduced bit for bit).  Source: construction
    (docs/structure.md, round-off floor).  Tolerance: the rotation part ``log(E0^T E0)``
    is zero to ~eps, so |f| < 1e-12 of the force of a 1e-6 m displacement.
    """
    X0, conn = _mesh(3, 3, 0.02)
    X0 = X0 + np.array([120.0, -75.0, 30.0])
    U = np.zeros((X0.shape[0], 6))
    fe, en = shell_forces(X0, conn, U, SEC, Theory.COROTATIONAL)
    U1 = U.copy()
    U1[:, 2] = 1e-6 * np.random.default_rng(1).normal(size=X0.shape[0])
    f1, _ = shell_forces(X0, conn, U1, SEC, Theory.COROTATIONAL)
    assert np.abs(fe).max() <= 1e-12 * np.abs(f1).max()
    assert np.abs(en).max() <= 1e-24 * np.abs(f1).max()


def test_corotational_small_displacement_matches_linear_far_from_origin() -> None:
    """At displacements ~1e-10 m the corotational forces equal the LINEAR ones ``K0 u``
    to < 1e-5 relative, for a 2 cm mesh placed 100 m from the origin.

    Source: consistency (EICR linearises to the core element, Felippa & Haugen 2005).
    The nonlinear terms are ~|psi| ~ 1e-8 relative; the round-off of the old
    ``x = X + u`` formulation was ~eps |X| / |u| ~ 0.2 here, of the difference-based
    geometry ~eps h / |u| ~ 4e-8.  Tolerance 1e-5.
    """
    X0, conn = _mesh(3, 3, 0.02)
    X0 = X0 + np.array([100.0, 40.0, 0.0])
    rng = np.random.default_rng(2)
    U = rng.normal(size=(X0.shape[0], 6)) * np.r_[1e-10, 1e-10, 1e-10, 1e-8, 1e-8, 1e-8]
    fc, _ = shell_forces(X0, conn, U, SEC, Theory.COROTATIONAL)
    fl, _ = shell_forces(X0, conn, U, SEC, Theory.LINEAR)
    assert np.abs(fc - fl).max() < 1e-5 * np.abs(fl).max()


def test_precompute_rejects_bad_state_shape() -> None:
    """A state of the wrong node count raises InputError (brief: bad input)."""
    from wingstore.errors import InputError

    X0, conn = _mesh(2, 2, 0.02)
    pre = shell_precompute(X0, conn, SEC)
    with pytest.raises(InputError):
        shell_forces(X0, conn, np.zeros((3, 6)), SEC, Theory.COROTATIONAL, pre=pre)


@pytest.mark.parametrize("theory", [Theory.VON_KARMAN, Theory.COROTATIONAL])
def test_model_internal_force_equals_internal(theory: Theory) -> None:
    """``StructureModel.internal_force`` (force-only shell path, cached precomputation)
    equals the force of ``StructureModel.internal`` bit for bit, for shells + beams +
    point masses with constraints.  Source: construction.  Tolerance: none (bitwise).
    """
    from wingstore.geometry.structural_mesh import rectangular_strip
    from wingstore.structure.beam import BeamSection, reference_frames
    from wingstore.structure.constraints import rigid_tie
    from wingstore.structure.mass import point_mass_matrix
    from wingstore.structure.model import (
        BeamGroup,
        MassGroup,
        ShellGroup,
        assemble_structure,
        node_dofs,
    )

    mesh = rectangular_strip(0.3, 0.1, 4, 2)
    xy = mesh.nodes
    pb = int(np.argmin(np.hypot(xy[:, 0] - 0.3, xy[:, 1] - 0.1)))
    n_w = xy.shape[0]
    new = np.linspace(xy[pb], xy[pb] + [0.0, 0.0, -0.05], 3)
    nodes = np.vstack([xy, new])
    sec = BeamSection.rectangle(2e11, 7.7e10, 7850.0, 0.01, 0.001)
    beams = BeamGroup(
        np.array([[0, 1], [1, 2]]) + n_w,
        np.tile(sec.as_array(), (2, 1)),
        reference_frames(new[:-1], new[1:]),
    )
    masses = MassGroup(np.array([n_w + 2]), point_mass_matrix(0.03)[None])
    model = assemble_structure(
        nodes,
        shells=ShellGroup(mesh.quads, SEC, 1299.0),
        beams=beams,
        masses=masses,
        constraints=rigid_tie(n_w, pb),
        fixed=node_dofs(mesh.clamped_nodes),
        theory=theory,
    )
    q = np.random.default_rng(5).normal(size=model.n) * 1e-3
    f_only = model.internal_force(q)
    f, K = model.internal(q)
    assert np.array_equal(f_only, f) and np.abs(f).max() > 0.0
    assert np.array_equal(model.internal_force(q), f_only)  # cached precomputation reused


@pytest.mark.parametrize("nonlinear", [False, True])
def test_precomputed_core_matches_reference_core(nonlinear: bool) -> None:
    """The precomputed, sparse core (``core_precompute`` + ``core_force`` +
    ``core_linear_tangent`` / ``core_tangent_packed``) equals the reference dense core
    ``core_element`` (helper-1's implementation) for a distorted element with a coupled
    (B != 0) section.  Source: two implementations of the same element (MITC4 + Q4
    membrane + drilling, von Karman).  Tolerance: 1e-13 relative (round-off of the
    different operation order).
    """
    from tests.unit._corot_reference import core_element
    from wingstore.structure.shell import section_matrix
    from wingstore.structure.shell_core import (
        core_force,
        core_linear_tangent,
        core_precompute,
        core_tangent_packed,
        pack_upper,
    )

    xy = np.array([[0.0, 0.0], [0.021, 0.002], [0.019, 0.022], [-0.001, 0.018]])
    C = section_matrix(SEC)
    C[:3, 3:6] = C[3:6, :3] = 0.05 * np.sqrt(np.abs(C[:3, :3] * C[3:6, 3:6]))  # coupling
    y = np.random.default_rng(7).normal(size=24) * np.tile([1e-4, 1e-4, 2e-3, 0.05, 0.05, 0.05], 4)
    f_ref, K_ref, V_ref = core_element(xy, y, C, nonlinear)
    dNx = np.empty((4, 2, 4))
    wdet = np.empty(4)
    Bs = np.empty((4, 2, 12))
    core_precompute(xy, dNx, wdet, Bs)
    f = np.empty(24)
    sg = np.empty((4, 9))
    V = core_force(y, dNx, wdet, Bs, C, nonlinear, f, sg)
    K0 = np.empty((24, 24))
    CB0 = np.empty((4, 3, 24))
    core_linear_tangent(dNx, wdet, Bs, C, K0, CB0)
    K0u = np.empty(300)
    pack_upper(K0, K0u)
    K = np.empty((24, 24))
    core_tangent_packed(y, dNx, wdet, C, nonlinear, sg, K0u, CB0, K, np.empty((4, 24)))
    assert np.abs(f - f_ref).max() <= 1e-13 * np.abs(f_ref).max()
    assert np.abs(K - K_ref).max() <= 1e-13 * np.abs(K_ref).max()
    assert abs(V - V_ref) <= 1e-13 * abs(V_ref)
    assert np.array_equal(K, K.T)
