"""Local (flat) four-node shell core: membrane + drilling, MITC4 bending/shear, von Karman.

The core element works in its own flat frame with nodal coordinates ``xy (4, 2)`` [m] and
local nodal freedoms per node ``(u, v, w, theta_x, theta_y, theta_z)``; 24 in all, node-major.

* Membrane: bilinear (Q4) displacements, 2x2 Gauss.
* Drilling: Hughes & Brezzi (1989) penalty ``1/2 k_d (theta_z - (v_,x - u_,y)/2)^2`` with
  bilinear ``theta_z``, 2x2 Gauss (Hughes, Masud & Harari 1995), ``k_d`` small (section).
* Bending: Reissner-Mindlin, ``kappa = (theta_y,x, -theta_x,y, theta_y,y - theta_x,x)``;
  transverse shear ``gamma = (w_,x + theta_y, w_,y - theta_x)`` by the MITC4 assumed
  covariant strains tied at the edge midpoints (Dvorkin & Bathe 1984; Bathe & Dvorkin
  1985), free of shear locking.
* Optional von Karman membrane strain ``eps += (w_,x^2/2, w_,y^2/2, w_,x w_,y)``
  (total Lagrangian, moderate rotations), which gives the geometric stiffness
  ``G^T N G`` of the membrane forces.

Section: generalised strains ``e = (eps (3), kappa (3), gamma (2), delta (1))`` and resultants
``s = (N, M, Q, m_d) = C e`` with ``C = [[A, B, 0, 0], [B, D, 0, 0], [0, 0, S, 0],
[0, 0, 0, k_d]]`` (a 9x9 array built by ``shell.section_matrix``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

GP = 0.5773502691896257645  # 1/sqrt(3)
XI_N = np.array([-1.0, 1.0, 1.0, -1.0])
ETA_N = np.array([-1.0, -1.0, 1.0, 1.0])


@njit(cache=True, error_model="numpy")
def bilinear_shape(xi: float, eta: float) -> np.ndarray:
    """Bilinear shape functions ``N_i(xi, eta) = (1 + xi_i xi)(1 + eta_i eta) / 4``.

    Node order (natural coordinates): (-1,-1), (1,-1), (1,1), (-1,1).

    Returns
    -------
    (4,) array
    """
    N = np.empty(4)
    for i in range(4):
        N[i] = 0.25 * (1.0 + XI_N[i] * xi) * (1.0 + ETA_N[i] * eta)
    return N


@njit(cache=True, error_model="numpy")
def _shape_derivs(xi: float, eta: float, dN: np.ndarray) -> None:
    for i in range(4):
        dN[0, i] = 0.25 * XI_N[i] * (1.0 + ETA_N[i] * eta)
        dN[1, i] = 0.25 * ETA_N[i] * (1.0 + XI_N[i] * xi)


@njit(cache=True, error_model="numpy")
def _mitc4_shear_tying(xy: np.ndarray) -> np.ndarray:
    """Covariant shear-strain rows at the four MITC4 tying points.

    Returns ``Bt (4, 12)`` over the bending freedoms ``(w, theta_x, theta_y)`` per node:
    rows 0, 1: ``gamma_xi`` at ``(0, -1)`` and ``(0, 1)``; rows 2, 3: ``gamma_eta`` at
    ``(-1, 0)`` and ``(1, 0)``.  Covariant ``gamma_r = w_,r + theta_y x_,r - theta_x y_,r``.
    """
    Bt = np.zeros((4, 12))
    dN = np.empty((2, 4))
    pts = ((0.0, -1.0, 0), (0.0, 1.0, 0), (-1.0, 0.0, 1), (1.0, 0.0, 1))
    for row in range(4):
        xi, eta, comp = pts[row]
        _shape_derivs(xi, eta, dN)
        N = bilinear_shape(xi, eta)
        xr = 0.0
        yr = 0.0
        for i in range(4):
            xr += dN[comp, i] * xy[i, 0]
            yr += dN[comp, i] * xy[i, 1]
        for i in range(4):
            Bt[row, 3 * i] = dN[comp, i]
            Bt[row, 3 * i + 1] = -N[i] * yr
            Bt[row, 3 * i + 2] = N[i] * xr
    return Bt


# --------------------------------------------------------------------------------------
# precomputed, allocation-free core (used by the element drivers)
# --------------------------------------------------------------------------------------

#: Shape functions at the 2x2 Gauss points, ``NG[g, i] = N_i(xi_g, eta_g)``.
NG = np.array(
    [
        [0.25 * (1 + XI_N[i] * GP * XI_N[g]) * (1 + ETA_N[i] * GP * ETA_N[g]) for i in range(4)]
        for g in range(4)
    ]
)


@njit(cache=True, error_model="numpy")
def core_precompute(xy: np.ndarray, dNx: np.ndarray, wdet: np.ndarray, Bs: np.ndarray) -> None:
    """Constant Gauss-point data of the flat core element (written in place).

    Parameters
    ----------
    xy : (4, 2) array [m]
        Nodal coordinates in the element's flat frame.
    dNx : (4, 2, 4) array [1/m], out
        Cartesian shape-function derivatives ``dN_i/dx, dN_i/dy`` at Gauss point ``g``.
    wdet : (4,) array [m^2], out
        Gauss weight (1) times the Jacobian determinant.
    Bs : (4, 2, 12) array, out
        MITC4 Cartesian transverse-shear rows over ``(w, theta_x, theta_y)`` per node
        (Dvorkin & Bathe 1984).
    """
    Bt = _mitc4_shear_tying(xy)
    dN = np.empty((2, 4))
    for g in range(4):
        xi = GP * XI_N[g]
        eta = GP * ETA_N[g]
        _shape_derivs(xi, eta, dN)
        j00 = 0.0
        j01 = 0.0
        j10 = 0.0
        j11 = 0.0
        for i in range(4):
            j00 += dN[0, i] * xy[i, 0]
            j01 += dN[0, i] * xy[i, 1]
            j10 += dN[1, i] * xy[i, 0]
            j11 += dN[1, i] * xy[i, 1]
        det = j00 * j11 - j01 * j10
        i00 = j11 / det
        i01 = -j01 / det
        i10 = -j10 / det
        i11 = j00 / det
        wdet[g] = det
        for i in range(4):
            dNx[g, 0, i] = i00 * dN[0, i] + i01 * dN[1, i]
            dNx[g, 1, i] = i10 * dN[0, i] + i11 * dN[1, i]
        cxi0 = 0.5 * (1.0 - eta)
        cxi1 = 0.5 * (1.0 + eta)
        ceta0 = 0.5 * (1.0 - xi)
        ceta1 = 0.5 * (1.0 + xi)
        for i in range(4):
            for k in range(3):
                gx = cxi0 * Bt[0, 3 * i + k] + cxi1 * Bt[1, 3 * i + k]
                ge = ceta0 * Bt[2, 3 * i + k] + ceta1 * Bt[3, 3 * i + k]
                Bs[g, 0, 3 * i + k] = i00 * gx + i01 * ge
                Bs[g, 1, 3 * i + k] = i10 * gx + i11 * ge


@njit(cache=True, error_model="numpy")
def core_force(
    y: np.ndarray,
    dNx: np.ndarray,
    wdet: np.ndarray,
    Bs: np.ndarray,
    C: np.ndarray,
    nonlinear: bool,
    f: np.ndarray,
    sg: np.ndarray,
) -> float:
    """Force and energy of the flat core element from precomputed data (no tangent).

    The element of the module docstring (membrane, drilling, MITC4, optional von
    Karman strain) with the strain-displacement products written out sparsely.

    Parameters
    ----------
    y : (24,) array [m, rad], local freedoms.
    dNx, wdet, Bs : from :func:`core_precompute`.
    C : (9, 9) section matrix.
    nonlinear : bool, von Karman membrane strain.
    f : (24,) array [N, N m], out, ``dV/dy``.
    sg : (4, 9) array, out, section resultants times ``wdet`` at each Gauss point.

    Returns
    -------
    V : float [J]
    """
    for c in range(24):
        f[c] = 0.0
    V = 0.0
    for g in range(4):
        e0 = 0.0
        e1 = 0.0
        e2 = 0.0
        e3 = 0.0
        e4 = 0.0
        e5 = 0.0
        e6 = 0.0
        e7 = 0.0
        e8 = 0.0
        wx = 0.0
        wy = 0.0
        for i in range(4):
            b = 6 * i
            nx = dNx[g, 0, i]
            ny = dNx[g, 1, i]
            u = y[b]
            v = y[b + 1]
            w = y[b + 2]
            tx = y[b + 3]
            ty = y[b + 4]
            e0 += nx * u
            e1 += ny * v
            e2 += ny * u + nx * v
            e3 += nx * ty
            e4 -= ny * tx
            e5 += ny * ty - nx * tx
            e6 += Bs[g, 0, 3 * i] * w + Bs[g, 0, 3 * i + 1] * tx + Bs[g, 0, 3 * i + 2] * ty
            e7 += Bs[g, 1, 3 * i] * w + Bs[g, 1, 3 * i + 1] * tx + Bs[g, 1, 3 * i + 2] * ty
            e8 += NG[g, i] * y[b + 5] - 0.5 * nx * v + 0.5 * ny * u
            wx += nx * w
            wy += ny * w
        if nonlinear:
            e0 += 0.5 * wx * wx
            e1 += 0.5 * wy * wy
            e2 += wx * wy
        wd = wdet[g]
        for r in range(9):
            acc = (
                C[r, 0] * e0
                + C[r, 1] * e1
                + C[r, 2] * e2
                + C[r, 3] * e3
                + C[r, 4] * e4
                + C[r, 5] * e5
                + C[r, 6] * e6
                + C[r, 7] * e7
                + C[r, 8] * e8
            )
            sg[g, r] = acc * wd
        en = (
            e0 * sg[g, 0]
            + e1 * sg[g, 1]
            + e2 * sg[g, 2]
            + e3 * sg[g, 3]
            + e4 * sg[g, 4]
            + e5 * sg[g, 5]
            + e6 * sg[g, 6]
            + e7 * sg[g, 7]
            + e8 * sg[g, 8]
        )
        V += 0.5 * en
        s0 = sg[g, 0]
        s1 = sg[g, 1]
        s2 = sg[g, 2]
        s3 = sg[g, 3]
        s4 = sg[g, 4]
        s5 = sg[g, 5]
        s6 = sg[g, 6]
        s7 = sg[g, 7]
        s8 = sg[g, 8]
        for i in range(4):
            b = 6 * i
            nx = dNx[g, 0, i]
            ny = dNx[g, 1, i]
            f[b] += nx * s0 + ny * s2 + 0.5 * ny * s8
            f[b + 1] += ny * s1 + nx * s2 - 0.5 * nx * s8
            fw = Bs[g, 0, 3 * i] * s6 + Bs[g, 1, 3 * i] * s7
            if nonlinear:
                fw += wx * nx * s0 + wy * ny * s1 + (wx * ny + wy * nx) * s2
            f[b + 2] += fw
            f[b + 3] += -ny * s4 - nx * s5 + Bs[g, 0, 3 * i + 1] * s6 + Bs[g, 1, 3 * i + 1] * s7
            f[b + 4] += nx * s3 + ny * s5 + Bs[g, 0, 3 * i + 2] * s6 + Bs[g, 1, 3 * i + 2] * s7
            f[b + 5] += NG[g, i] * s8
    return V


@njit(cache=True, error_model="numpy")
def _linear_b(g: int, dNx: np.ndarray, Bs: np.ndarray, Bg: np.ndarray) -> None:
    """Linear strain-displacement rows ``Bg`` (9, 24) at Gauss point ``g``: membrane
    (3), curvature (3), MITC4 shear (2) and the Hughes-Brezzi drilling row (1)."""
    for r in range(9):
        for c in range(24):
            Bg[r, c] = 0.0
    for i in range(4):
        b = 6 * i
        nx = dNx[g, 0, i]
        ny = dNx[g, 1, i]
        Bg[0, b] = nx
        Bg[1, b + 1] = ny
        Bg[2, b] = ny
        Bg[2, b + 1] = nx
        Bg[3, b + 4] = nx
        Bg[4, b + 3] = -ny
        Bg[5, b + 4] = ny
        Bg[5, b + 3] = -nx
        Bg[8, b + 5] = NG[g, i]
        Bg[8, b + 1] = -0.5 * nx
        Bg[8, b] = 0.5 * ny
        for k in range(3):
            Bg[6, b + 2 + k] = Bs[g, 0, 3 * i + k]
            Bg[7, b + 2 + k] = Bs[g, 1, 3 * i + k]


@njit(cache=True, error_model="numpy")
def core_tangent(
    y: np.ndarray,
    dNx: np.ndarray,
    wdet: np.ndarray,
    Bs: np.ndarray,
    C: np.ndarray,
    nonlinear: bool,
    sg: np.ndarray,
    K: np.ndarray,
    Bg: np.ndarray,
    CB: np.ndarray,
) -> None:
    """Tangent ``d2V/dy2`` (24, 24) of the flat core element, in place (``K`` out).

    ``sg`` are the resultants from :func:`core_force` at the same ``y``; ``Bg (9, 24)``
    and ``CB (9, 24)`` are work arrays.  (A dense reference written independently,
    ``core_element`` in tests/unit/_corot_reference.py, checks it.)
    """
    for a in range(24):
        for c in range(24):
            K[a, c] = 0.0
    for g in range(4):
        _linear_b(g, dNx, Bs, Bg)
        wx = 0.0
        wy = 0.0
        for i in range(4):
            wx += dNx[g, 0, i] * y[6 * i + 2]
            wy += dNx[g, 1, i] * y[6 * i + 2]
        if nonlinear:
            for i in range(4):
                col = 6 * i + 2
                Bg[0, col] += wx * dNx[g, 0, i]
                Bg[1, col] += wy * dNx[g, 1, i]
                Bg[2, col] += wx * dNx[g, 1, i] + wy * dNx[g, 0, i]
        wd = wdet[g]
        for r in range(9):
            for c in range(24):
                CB[r, c] = 0.0
        for r in range(9):
            for k in range(9):
                crk = C[r, k] * wd
                if crk != 0.0:
                    for c in range(24):
                        CB[r, c] += crk * Bg[k, c]
        for a in range(24):
            for r in range(9):
                bra = Bg[r, a]
                if bra != 0.0:
                    for c in range(a, 24):
                        K[a, c] += bra * CB[r, c]
        if nonlinear:
            nxx = sg[g, 0]
            nyy = sg[g, 1]
            nxy = sg[g, 2]
            for i in range(4):
                for j in range(i, 4):
                    kij = dNx[g, 0, i] * (nxx * dNx[g, 0, j] + nxy * dNx[g, 1, j]) + dNx[
                        g, 1, i
                    ] * (nxy * dNx[g, 0, j] + nyy * dNx[g, 1, j])
                    K[6 * i + 2, 6 * j + 2] += kij
                    if j != i:
                        K[6 * j + 2, 6 * i + 2] += kij
    for a in range(24):
        for c in range(a + 1, 24):
            K[c, a] = K[a, c]


@njit(cache=True, error_model="numpy")
def core_linear_tangent(
    dNx: np.ndarray,
    wdet: np.ndarray,
    Bs: np.ndarray,
    C: np.ndarray,
    K0: np.ndarray,
    CB0: np.ndarray,
) -> None:
    """Constant parts of the core tangent (built once per mesh), in place.

    ``K0 (24, 24)``: the linear tangent ``sum_g B0^T C B0 wdet`` (:func:`core_tangent`
    with ``nonlinear=False``); ``CB0 (4, 3, 24)``: the membrane rows of ``C B0 wdet`` at
    each Gauss point, for the von Karman increments of :func:`core_tangent_packed`.
    """
    Bg = np.empty((9, 24))
    CB = np.empty((9, 24))
    sg = np.zeros((4, 9))
    core_tangent(np.zeros(24), dNx, wdet, Bs, C, False, sg, K0, Bg, CB)
    for g in range(4):
        _linear_b(g, dNx, Bs, Bg)
        for r in range(3):
            for c in range(24):
                acc = 0.0
                for k in range(9):
                    acc += C[r, k] * wdet[g] * Bg[k, c]
                CB0[g, r, c] = acc


@njit(cache=True, error_model="numpy")
def pack_upper(K: np.ndarray, out: np.ndarray) -> None:
    """Pack the upper triangle of a symmetric ``K (24, 24)`` row by row into ``out (300,)``."""
    idx = 0
    for a in range(24):
        for c in range(a, 24):
            out[idx] = K[a, c]
            idx += 1


@njit(cache=True, error_model="numpy")
def core_tangent_packed(
    y: np.ndarray,
    dNx: np.ndarray,
    wdet: np.ndarray,
    C: np.ndarray,
    nonlinear: bool,
    sg: np.ndarray,
    K0u: np.ndarray,
    CB0: np.ndarray,
    K: np.ndarray,
    T4: np.ndarray,
) -> None:
    """:func:`core_tangent_packed` with the linear tangent packed (:func:`pack_upper`).

    The same matrix, bit for bit: ``K = K0`` unpacked, then the von Karman rows
    ``t_j = sum_g BN_j^T (C B0)_g`` (summed over the Gauss points in ``T4 (4, 24)``,
    work space) added to row and column ``w_j``, ``K[w_j, w_k] += t_j[w_k] + t_k[w_j]``,
    then ``BN^T C BN + G^T N G``.  Half the memory traffic of the full ``K0``.
    """
    idx = 0
    for a in range(24):
        for c in range(a, 24):
            v = K0u[idx]
            K[a, c] = v
            K[c, a] = v
            idx += 1
    if not nonlinear:
        return
    for j in range(4):
        for c in range(24):
            T4[j, c] = 0.0
    for g in range(4):
        wx = 0.0
        wy = 0.0
        for i in range(4):
            wx += dNx[g, 0, i] * y[6 * i + 2]
            wy += dNx[g, 1, i] * y[6 * i + 2]
        for j in range(4):
            b0 = wx * dNx[g, 0, j]
            b1 = wy * dNx[g, 1, j]
            b2 = wx * dNx[g, 1, j] + wy * dNx[g, 0, j]
            for c in range(24):
                T4[j, c] += b0 * CB0[g, 0, c] + b1 * CB0[g, 1, c] + b2 * CB0[g, 2, c]
    for j in range(4):
        rw = 6 * j + 2
        for c in range(24):
            if c % 6 != 2:
                t = T4[j, c]
                K[rw, c] += t
                K[c, rw] += t
    for j in range(4):
        rj = 6 * j + 2
        for k in range(j, 4):
            rk = 6 * k + 2
            v = K[rj, rk] + (T4[j, rk] + T4[k, rj])
            K[rj, rk] = v
            K[rk, rj] = v
    for g in range(4):
        wx = 0.0
        wy = 0.0
        for i in range(4):
            wx += dNx[g, 0, i] * y[6 * i + 2]
            wy += dNx[g, 1, i] * y[6 * i + 2]
        wd = wdet[g]
        nxx = sg[g, 0]
        nyy = sg[g, 1]
        nxy = sg[g, 2]
        for i in range(4):
            a0 = wx * dNx[g, 0, i]
            a1 = wy * dNx[g, 1, i]
            a2 = wx * dNx[g, 1, i] + wy * dNx[g, 0, i]
            for j in range(i, 4):
                b0 = wx * dNx[g, 0, j]
                b1 = wy * dNx[g, 1, j]
                b2 = wx * dNx[g, 1, j] + wy * dNx[g, 0, j]
                acc = (
                    a0 * (C[0, 0] * b0 + C[0, 1] * b1 + C[0, 2] * b2)
                    + a1 * (C[1, 0] * b0 + C[1, 1] * b1 + C[1, 2] * b2)
                    + a2 * (C[2, 0] * b0 + C[2, 1] * b1 + C[2, 2] * b2)
                )
                kij = (
                    acc * wd
                    + dNx[g, 0, i] * (nxx * dNx[g, 0, j] + nxy * dNx[g, 1, j])
                    + dNx[g, 1, i] * (nxy * dNx[g, 0, j] + nyy * dNx[g, 1, j])
                )
                K[6 * i + 2, 6 * j + 2] += kij
                if j != i:
                    K[6 * j + 2, 6 * i + 2] += kij
