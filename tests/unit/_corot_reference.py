"""Frozen reference of the corotational shell tangent (tests only).

A copy of ``wingstore.structure.shell_corot`` as of commit 881fd62 (before the kernel
speed-up of issue 3): the straightforward algorithm with the full second derivatives of
the element frame (``frame_derivs_into``), the dense products ``B0^T K_l B0``,
``Y^T K_l Y`` (``_material``), the geometric terms written per freedom (``_geometric``)
and a final symmetrisation (``_scatter``).  The core element is the dense reference
``core_element`` below (the library's first core, which recomputes the Gauss-point
geometry and forms ``B^T C B`` densely) instead of the precomputed one.  Used by
``test_kernel_speedup_equivalence.py`` to show that the optimised kernel computes the same
forces and tangents to round-off.
"""

# ruff: noqa: E741

from __future__ import annotations

import numpy as np
from numba import njit

from wingstore.structure.rotation import (
    dtangent_inv_transpose_contract_into,
    dtangent_transpose_contract_into,
    expm_so3_into,
    log_so3_into,
    tangent_into,
    tangent_inv_into,
)
from wingstore.structure.shell_core import (
    ETA_N,
    GP,
    XI_N,
    _mitc4_shear_tying,
    _shape_derivs,
    bilinear_shape,
)


@njit(cache=True, error_model="numpy")
def core_element(
    xy: np.ndarray, y: np.ndarray, C: np.ndarray, nonlinear: bool
) -> tuple[np.ndarray, np.ndarray, float]:
    """Internal force, tangent and strain energy of the flat core element.

    Parameters
    ----------
    xy : (4, 2) array [m]
        Nodal coordinates in the element's flat frame (counter-clockwise).
    y : (24,) array [m, rad]
        Local nodal freedoms ``(u, v, w, theta_x, theta_y, theta_z)`` per node.
    C : (9, 9) array
        Section matrix (module docstring), units N/m, N, N m.
    nonlinear : bool
        Include the von Karman membrane strain.

    Returns
    -------
    f : (24,) array [N, N m]
        ``dV/dy``.
    K : (24, 24) array
        ``d2V/dy2`` (symmetric).
    V : float [J]
        Strain energy.
    """
    f = np.zeros(24)
    K = np.zeros((24, 24))
    V = 0.0
    Bt = _mitc4_shear_tying(xy)
    dN = np.empty((2, 4))
    dNx = np.empty((2, 4))
    Bg = np.zeros((9, 24))
    e = np.empty(9)
    s = np.empty(9)
    CB = np.empty((9, 24))
    for g in range(4):
        xi = GP * XI_N[g]
        eta = GP * ETA_N[g]
        _shape_derivs(xi, eta, dN)
        N = bilinear_shape(xi, eta)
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
        for i in range(4):
            dNx[0, i] = i00 * dN[0, i] + i01 * dN[1, i]
            dNx[1, i] = i10 * dN[0, i] + i11 * dN[1, i]
        Bg[:, :] = 0.0
        wx = 0.0
        wy = 0.0
        for i in range(4):
            b = 6 * i
            nx = dNx[0, i]
            ny = dNx[1, i]
            Bg[0, b] = nx
            Bg[1, b + 1] = ny
            Bg[2, b] = ny
            Bg[2, b + 1] = nx
            Bg[3, b + 4] = nx
            Bg[4, b + 3] = -ny
            Bg[5, b + 4] = ny
            Bg[5, b + 3] = -nx
            Bg[8, b + 5] = N[i]
            Bg[8, b + 1] = -0.5 * nx
            Bg[8, b] = 0.5 * ny
            wx += nx * y[b + 2]
            wy += ny * y[b + 2]
        # MITC4: covariant shear interpolated from tying points, to Cartesian by J^{-1}
        cxi0 = 0.5 * (1.0 - eta)
        cxi1 = 0.5 * (1.0 + eta)
        ceta0 = 0.5 * (1.0 - xi)
        ceta1 = 0.5 * (1.0 + xi)
        for i in range(4):
            for k in range(3):
                col = 6 * i + 2 + k
                gx = cxi0 * Bt[0, 3 * i + k] + cxi1 * Bt[1, 3 * i + k]
                ge = ceta0 * Bt[2, 3 * i + k] + ceta1 * Bt[3, 3 * i + k]
                Bg[6, col] = i00 * gx + i01 * ge
                Bg[7, col] = i10 * gx + i11 * ge
        for r in range(9):
            acc = 0.0
            for c in range(24):
                acc += Bg[r, c] * y[c]
            e[r] = acc
        if nonlinear:
            e[0] += 0.5 * wx * wx
            e[1] += 0.5 * wy * wy
            e[2] += wx * wy
            for i in range(4):
                col = 6 * i + 2
                Bg[0, col] += wx * dNx[0, i]
                Bg[1, col] += wy * dNx[1, i]
                Bg[2, col] += wx * dNx[1, i] + wy * dNx[0, i]
        wdet = det  # Gauss weight 1
        en = 0.0
        for r in range(9):
            acc = 0.0
            for c in range(9):
                acc += C[r, c] * e[c]
            s[r] = acc * wdet
            en += e[r] * acc
        V += 0.5 * en * wdet
        for c in range(24):
            acc = 0.0
            for r in range(9):
                acc += Bg[r, c] * s[r]
            f[c] += acc
        CB[:, :] = 0.0
        for r in range(9):
            for k in range(9):
                crk = C[r, k] * wdet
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
            nxx = s[0]
            nyy = s[1]
            nxy = s[2]
            for i in range(4):
                for j in range(i, 4):
                    kij = dNx[0, i] * (nxx * dNx[0, j] + nxy * dNx[1, j]) + dNx[1, i] * (
                        nxy * dNx[0, j] + nyy * dNx[1, j]
                    )
                    K[6 * i + 2, 6 * j + 2] += kij
                    if j != i:
                        K[6 * j + 2, 6 * i + 2] += kij
    for a in range(24):
        for c in range(a + 1, 24):
            K[c, a] = K[a, c]
    return f, K, V


@njit(cache=True, error_model="numpy")
def _unit2(v, dv, d2v, nd, n, dn, d2n, na):
    """n = v/|v| and its first/second derivatives (in-place), given those of v."""
    L = np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    iL = 1.0 / L
    iL2 = iL * iL
    for c in range(3):
        n[c] = v[c] * iL
    for k in range(nd):
        na[k] = n[0] * dv[k, 0] + n[1] * dv[k, 1] + n[2] * dv[k, 2]
        for c in range(3):
            dn[k, c] = (dv[k, c] - n[c] * na[k]) * iL
    for k in range(nd):
        for m in range(k, nd):
            apb = dv[k, 0] * dv[m, 0] + dv[k, 1] * dv[m, 1] + dv[k, 2] * dv[m, 2] - na[k] * na[m]
            nd2 = n[0] * d2v[k, m, 0] + n[1] * d2v[k, m, 1] + n[2] * d2v[k, m, 2]
            for c in range(3):
                pa = dv[k, c] - n[c] * na[k]
                pb = dv[m, c] - n[c] * na[m]
                val = (d2v[k, m, c] - n[c] * nd2) * iL - (
                    na[k] * pb + na[m] * pa + apb * n[c]
                ) * iL2
                d2n[k, m, c] = val
                d2n[m, k, c] = val


@njit(cache=True, error_model="numpy")
def frame_workspace():
    """Work arrays of :func:`frame_derivs_into`."""
    return (
        np.zeros((3, 3)),  # eye
        np.zeros((3, 3, 3)),  # z3
        np.empty((6, 3)),  # vectors ph, qh, s, t, e1, e2
        np.empty((4, 3, 3)),  # dph, dqh, ...
        np.empty((2, 3, 3, 3)),  # d2ph, d2qh
        np.zeros((4, 6, 3)),  # ds, dt, de1, de2
        np.zeros((4, 6, 6, 3)),  # d2s, d2t, d2e1, d2e2
        np.empty(6),  # na
    )


@njit(cache=True, error_model="numpy")
def frame_derivs_into(p, q, E, dE, d2E, W):
    """In-place :func:`frame_derivs` from the diagonals ``p, q`` (work space ``W``)."""
    eye, z3, vec, d3, d2q, d6, d26, na = W
    for c in range(3):
        eye[c, c] = 1.0
    ph = vec[0]
    qh = vec[1]
    s = vec[2]
    t = vec[3]
    e1 = vec[4]
    e2 = vec[5]
    dph = d3[0]
    dqh = d3[1]
    d2ph = d2q[0]
    d2qh = d2q[1]
    ds = d6[0]
    dt = d6[1]
    de1 = d6[2]
    de2 = d6[3]
    d2s = d26[0]
    d2t = d26[1]
    d2e1 = d26[2]
    d2e2 = d26[3]
    _unit2(p, eye, z3, 3, ph, dph, d2ph, na)
    _unit2(q, eye, z3, 3, qh, dqh, d2qh, na)
    for c in range(3):
        s[c] = ph[c] - qh[c]
        t[c] = ph[c] + qh[c]
    for k in range(3):
        for c in range(3):
            ds[k, c] = dph[k, c]
            dt[k, c] = dph[k, c]
            ds[3 + k, c] = -dqh[k, c]
            dt[3 + k, c] = dqh[k, c]
            for m in range(3):
                d2s[k, m, c] = d2ph[k, m, c]
                d2t[k, m, c] = d2ph[k, m, c]
                d2s[3 + k, 3 + m, c] = -d2qh[k, m, c]
                d2t[3 + k, 3 + m, c] = d2qh[k, m, c]
    _unit2(s, ds, d2s, 6, e1, de1, d2e1, na)
    _unit2(t, dt, d2t, 6, e2, de2, d2e2, na)
    for c in range(3):
        c1 = (c + 1) % 3
        c2 = (c + 2) % 3
        E[c, 0] = e1[c]
        E[c, 1] = e2[c]
        E[c, 2] = e1[c1] * e2[c2] - e1[c2] * e2[c1]
        for k in range(6):
            dE[k, c, 0] = de1[k, c]
            dE[k, c, 1] = de2[k, c]
            dE[k, c, 2] = (
                de1[k, c1] * e2[c2]
                - de1[k, c2] * e2[c1]
                + e1[c1] * de2[k, c2]
                - e1[c2] * de2[k, c1]
            )
        for k in range(6):
            for m in range(k, 6):
                v = (
                    d2e1[k, m, c1] * e2[c2]
                    - d2e1[k, m, c2] * e2[c1]
                    + de1[k, c1] * de2[m, c2]
                    - de1[k, c2] * de2[m, c1]
                    + de1[m, c1] * de2[k, c2]
                    - de1[m, c2] * de2[k, c1]
                    + e1[c1] * d2e2[k, m, c2]
                    - e1[c2] * d2e2[k, m, c1]
                )
                d2E[k, m, c, 0] = d2e1[k, m, c]
                d2E[k, m, c, 1] = d2e2[k, m, c]
                d2E[k, m, c, 2] = v
                d2E[m, k, c, 0] = d2e1[k, m, c]
                d2E[m, k, c, 1] = d2e2[k, m, c]
                d2E[m, k, c, 2] = v


@njit(cache=True, error_model="numpy")
def frame_derivs(x):
    """Frame ``E`` (columns e1, e2, e3) of the quad ``x (4, 3)`` and its derivatives with
    respect to ``z = (x_3 - x_1, x_4 - x_2)``: ``E (3, 3)``, ``dE (6, 3, 3)``,
    ``d2E (6, 6, 3, 3)``."""
    p = x[2] - x[0]
    q = x[3] - x[1]
    E = np.empty((3, 3))
    dE = np.empty((6, 3, 3))
    d2E = np.empty((6, 6, 3, 3))
    frame_derivs_into(p, q, E, dE, d2E, frame_workspace())
    return E, dE, d2E


@njit(cache=True, error_model="numpy")
def _material(Kl, Blk, Y, K, Gm, Hz, PT, P, KYT):
    """Material part ``B^T K_l B`` with ``B = B0 + Y Lz`` (``K_l`` symmetric), in place:
    ``K = B0^T K_l B0 (24, 24)``, ``Gm = B0^T K_l Y (24, 6)``, ``Hz = Y^T K_l Y (6, 6)``."""
    for b in range(8):
        for bb in range(3):
            for col in range(24):
                PT[3 * b + bb, col] = (
                    Blk[b, 0, bb] * Kl[3 * b, col]
                    + Blk[b, 1, bb] * Kl[3 * b + 1, col]
                    + Blk[b, 2, bb] * Kl[3 * b + 2, col]
                )
    for row in range(24):  # K = (B0^T Kl) B0
        for d in range(8):
            p0 = PT[row, 3 * d]
            p1 = PT[row, 3 * d + 1]
            p2 = PT[row, 3 * d + 2]
            for bb in range(3):
                K[row, 3 * d + bb] = p0 * Blk[d, 0, bb] + p1 * Blk[d, 1, bb] + p2 * Blk[d, 2, bb]
    for k in range(6):
        for row in range(24):
            KYT[k, row] = 0.0
        for col in range(24):
            coef = Y[col, k]
            for row in range(24):
                KYT[k, row] += coef * Kl[col, row]
    for b in range(8):
        for aa in range(3):
            for k in range(6):
                Gm[3 * b + aa, k] = (
                    Blk[b, 0, aa] * KYT[k, 3 * b]
                    + Blk[b, 1, aa] * KYT[k, 3 * b + 1]
                    + Blk[b, 2, aa] * KYT[k, 3 * b + 2]
                )
    for k in range(6):
        for l in range(6):
            acc = 0.0
            for row in range(24):
                acc += Y[row, k] * KYT[l, row]
            Hz[k, l] = acc


@njit(cache=True, error_model="numpy")
def _geometric(fl, Ue, E, dE, d2E, r, Om, Ti, Gp, th, K, Gm, Hz, G3, V3):
    """Second-derivative (geometric) terms added to ``K, Gm, Hz`` in place (module doc)."""
    Rn_ = G3[0]  # sum_i r_i n_i^T
    CTs = G3[1]
    Ci = G3[2]
    CT = G3[3]
    CTG = G3[4]
    Hpp = G3[5]
    mub = V3[0]
    m = V3[1]
    mu = V3[2]
    Emu = V3[3]
    for aa in range(3):
        mub[aa] = 0.0
        for bb in range(3):
            Rn_[aa, bb] = 0.0
            CTs[aa, bb] = 0.0
    for i in range(4):
        for c in range(3):
            m[c] = fl[6 * i + 3 + c]
        Tinv = Ti[i]
        for aa in range(3):
            mu[aa] = Tinv[0, aa] * m[0] + Tinv[1, aa] * m[1] + Tinv[2, aa] * m[2]
            for bb in range(3):
                Rn_[aa, bb] += r[i, aa] * fl[6 * i + bb]
        for aa in range(3):
            mub[aa] += mu[aa]
        dtangent_inv_transpose_contract_into(th[i], m, Ci)
        for aa in range(3):
            for bb in range(3):
                CT[aa, bb] = (
                    Ci[aa, 0] * Tinv[0, bb] + Ci[aa, 1] * Tinv[1, bb] + Ci[aa, 2] * Tinv[2, bb]
                )
        for aa in range(3):
            for bb in range(3):
                CTs[aa, bb] += CT[aa, bb]
        # psi_i - z mixed: Om_k^T CT G
        for aa in range(3):
            for bb in range(3):
                CTG[aa, bb] = (
                    CT[aa, 0] * Gp[i, 0, bb] + CT[aa, 1] * Gp[i, 1, bb] + CT[aa, 2] * Gp[i, 2, bb]
                )
        for k in range(6):
            for bb in range(3):
                Gm[6 * i + 3 + bb, k] += (
                    Om[k, 0] * CTG[0, bb] + Om[k, 1] * CTG[1, bb] + Om[k, 2] * CTG[2, bb]
                )
        # psi_i psi_i
        for aa in range(3):
            Emu[aa] = E[aa, 0] * mu[0] + E[aa, 1] * mu[1] + E[aa, 2] * mu[2]
        dtangent_transpose_contract_into(Ue[i, 3:6], Emu, Hpp)
        for aa in range(3):
            for bb in range(3):
                acc = Hpp[aa, bb]
                for c in range(3):
                    acc += Gp[i, c, aa] * CTG[c, bb]
                K[6 * i + 3 + aa, 6 * i + 3 + bb] += acc
        # z - x_j: dE_k n_j
        for k in range(6):
            for c in range(3):
                Gm[6 * i + c, k] += (
                    dE[k, c, 0] * fl[6 * i]
                    + dE[k, c, 1] * fl[6 * i + 1]
                    + dE[k, c, 2] * fl[6 * i + 2]
                )
    for k in range(6):
        for l in range(k, 6):
            d2 = 0.0
            for aa in range(3):
                for bb in range(3):
                    d2 += d2E[k, l, aa, bb] * Rn_[aa, bb]
            # axial(d2E_kl^T E) (symmetric in k,l) and axial(dE_k^T dE_l) dotted with mub
            ax_a = 0.0
            ax_b = 0.0
            for w in range(3):
                aa = (w + 1) % 3
                bb = (w + 2) % 3
                s1 = 0.0
                s2 = 0.0
                for c in range(3):
                    s1 += d2E[k, l, c, bb] * E[c, aa] - d2E[k, l, c, aa] * E[c, bb]
                    s2 += dE[k, c, bb] * dE[l, c, aa] - dE[k, c, aa] * dE[l, c, bb]
                ax_a += 0.5 * mub[w] * s1
                ax_b += 0.5 * mub[w] * s2  # the (l, k) order has -ax_b
            Hz[k, l] += d2 + ax_a + ax_b
            if l != k:
                Hz[l, k] += d2 + ax_a - ax_b
    for k in range(6):
        o0 = Om[k, 0] * CTs[0, 0] + Om[k, 1] * CTs[1, 0] + Om[k, 2] * CTs[2, 0]
        o1 = Om[k, 0] * CTs[0, 1] + Om[k, 1] * CTs[1, 1] + Om[k, 2] * CTs[2, 1]
        o2 = Om[k, 0] * CTs[0, 2] + Om[k, 1] * CTs[1, 2] + Om[k, 2] * CTs[2, 2]
        for l in range(6):
            Hz[k, l] += o0 * Om[l, 0] + o1 * Om[l, 1] + o2 * Om[l, 2]


@njit(cache=True, error_model="numpy")
def _scatter(K, Gm, Hz):
    """Scatter the z-terms into ``K``: ``dz_k/dx_(j,c) = Lz[k, j] delta(c, k % 3)``
    (``p = x2 - x0`` for k = 0..2, ``q = x3 - x1`` for k = 3..5); then symmetrise."""
    for k in range(6):
        c = k % 3
        jp = 2 if k < 3 else 3
        jm = 0 if k < 3 else 1
        for row in range(24):
            g = Gm[row, k]
            K[row, 6 * jp + c] += g
            K[row, 6 * jm + c] -= g
            K[6 * jp + c, row] += g
            K[6 * jm + c, row] -= g
        for l in range(6):
            c2 = l % 3
            lp = 2 if l < 3 else 3
            lm = 0 if l < 3 else 1
            h = Hz[k, l]
            K[6 * jp + c, 6 * lp + c2] += h
            K[6 * jp + c, 6 * lm + c2] -= h
            K[6 * jm + c, 6 * lp + c2] -= h
            K[6 * jm + c, 6 * lm + c2] += h
    for p_ in range(24):
        for q_ in range(p_ + 1, 24):
            s_ = 0.5 * (K[p_, q_] + K[q_, p_])
            K[p_, q_] = s_
            K[q_, p_] = s_


# --------------------------------------------------------------------------------------
# allocation-free kernels on precomputed element data (used by the shell drivers)
# --------------------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def frame1(p, q, E, dE, Fw):
    """Frame ``E`` of the diagonals ``p = x_3 - x_1``, ``q = x_4 - x_2`` and ``dE/dz``.

    Same construction as :func:`frame_derivs` (``e1 = N(p^ - q^)``, ``e2 = N(p^ + q^)``,
    ``e3 = e1 x e2``) without the second derivatives, in place: ``E (3, 3)``,
    ``dE (6, 3, 3)``; ``Fw (6, 6, 3)`` is work space.
    """
    ds = Fw[0]
    dt = Fw[1]
    de1 = Fw[2]
    de2 = Fw[3]
    v = Fw[4]
    ph = v[0]
    qh = v[1]
    s = v[2]
    t = v[3]
    e1 = v[4]
    e2 = v[5]
    Lp = np.sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2])
    Lq = np.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2])
    for c in range(3):
        ph[c] = p[c] / Lp
        qh[c] = q[c] / Lq
    for k in range(3):
        for c in range(3):
            dk = 1.0 if k == c else 0.0
            dp = (dk - ph[c] * ph[k]) / Lp
            dq = (dk - qh[c] * qh[k]) / Lq
            ds[k, c] = dp
            dt[k, c] = dp
            ds[3 + k, c] = -dq
            dt[3 + k, c] = dq
    for c in range(3):
        s[c] = ph[c] - qh[c]
        t[c] = ph[c] + qh[c]
    Ls = np.sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2])
    Lt = np.sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2])
    for c in range(3):
        e1[c] = s[c] / Ls
        e2[c] = t[c] / Lt
    for k in range(6):
        n1 = e1[0] * ds[k, 0] + e1[1] * ds[k, 1] + e1[2] * ds[k, 2]
        n2 = e2[0] * dt[k, 0] + e2[1] * dt[k, 1] + e2[2] * dt[k, 2]
        for c in range(3):
            de1[k, c] = (ds[k, c] - e1[c] * n1) / Ls
            de2[k, c] = (dt[k, c] - e2[c] * n2) / Lt
    for c in range(3):
        c1 = (c + 1) % 3
        c2 = (c + 2) % 3
        E[c, 0] = e1[c]
        E[c, 1] = e2[c]
        E[c, 2] = e1[c1] * e2[c2] - e1[c2] * e2[c1]
        for k in range(6):
            dE[k, c, 0] = de1[k, c]
            dE[k, c, 1] = de2[k, c]
            dE[k, c, 2] = (
                de1[k, c1] * e2[c2]
                - de1[k, c2] * e2[c1]
                + e1[c1] * de2[k, c2]
                - e1[c2] * de2[k, c1]
            )


@njit(cache=True, error_model="numpy")
def corot_force(e, conn, Xrel, Xpq, E0s, a, C, U, nonlinear, ws, f):
    """EICR internal force (24,) and strain energy of element ``e`` (no tangent).

    Element geometry from displacement *differences* (round-off ~ eps times the element
    size, zero at rest): ``r_i = (X_i - X_c) + (u_i - u_c)``,
    ``p = (X_3 - X_1) + (u_3 - u_1)``, ``q = (X_4 - X_2) + (u_4 - u_2)``.  The work
    space ``ws`` (:func:`corot_workspace`) holds the kinematics on return (used by
    :func:`corot_tangent`).  ``f = B^T f_l`` with ``B = dy/dU`` (module docstring).
    """
    (E, dE, r, Om, y, Ti, Gp, Blk, th, Y, fl, sg, fz, Ue, pq, R, Tn, tmp, Rd, Fw) = ws[:20]
    for i in range(4):
        n = conn[e, i]
        for c in range(6):
            Ue[i, c] = U[n, c]
    for c in range(3):
        uc = 0.25 * (Ue[0, c] + Ue[1, c] + Ue[2, c] + Ue[3, c])
        for i in range(4):
            r[i, c] = Xrel[e, i, c] + (Ue[i, c] - uc)
        pq[0, c] = Xpq[e, 0, c] + (Ue[2, c] - Ue[0, c])
        pq[1, c] = Xpq[e, 1, c] + (Ue[3, c] - Ue[1, c])
    frame1(pq[0], pq[1], E, dE, Fw)
    for k in range(6):
        for w in range(3):
            aa = (w + 1) % 3
            bb = (w + 2) % 3
            acc = 0.0
            for c in range(3):
                acc += dE[k, c, bb] * E[c, aa] - dE[k, c, aa] * E[c, bb]
            Om[k, w] = 0.5 * acc
    E0 = E0s[e]
    for i in range(4):
        psi = Ue[i, 3:6]
        expm_so3_into(psi, R)
        tangent_into(psi, Tn)
        for aa in range(3):
            for bb in range(3):
                tmp[aa, bb] = R[aa, 0] * E0[0, bb] + R[aa, 1] * E0[1, bb] + R[aa, 2] * E0[2, bb]
        for aa in range(3):
            for bb in range(3):
                Rd[aa, bb] = E[0, aa] * tmp[0, bb] + E[1, aa] * tmp[1, bb] + E[2, aa] * tmp[2, bb]
                Gp[i, aa, bb] = E[0, aa] * Tn[0, bb] + E[1, aa] * Tn[1, bb] + E[2, aa] * Tn[2, bb]
        log_so3_into(Rd, th[i])
        Tinv = Ti[i]
        tangent_inv_into(th[i], Tinv)
        for c in range(3):
            y[6 * i + 3 + c] = th[i, c]
            y[6 * i + c] = E[0, c] * r[i, 0] + E[1, c] * r[i, 1] + E[2, c] * r[i, 2] - a[e, i, c]
        for aa in range(3):
            for bb in range(3):
                Blk[2 * i, aa, bb] = E[bb, aa]
                Blk[2 * i + 1, aa, bb] = (
                    Tinv[aa, 0] * Gp[i, 0, bb]
                    + Tinv[aa, 1] * Gp[i, 1, bb]
                    + Tinv[aa, 2] * Gp[i, 2, bb]
                )
        for k in range(6):
            for aa in range(3):
                Y[6 * i + aa, k] = (
                    dE[k, 0, aa] * r[i, 0] + dE[k, 1, aa] * r[i, 1] + dE[k, 2, aa] * r[i, 2]
                )
                Y[6 * i + 3 + aa, k] = (
                    Tinv[aa, 0] * Om[k, 0] + Tinv[aa, 1] * Om[k, 1] + Tinv[aa, 2] * Om[k, 2]
                )
    xy = np.empty((4, 2))
    for i in range(4):
        xy[i, 0] = a[e, i, 0]
        xy[i, 1] = a[e, i, 1]
    fl_d, Kl_d, V = core_element(xy, y, C[e], nonlinear)  # the dense reference core
    for i in range(24):
        fl[i] = fl_d[i]
        for j in range(24):
            ws[20][i, j] = Kl_d[i, j]
    for b in range(8):
        for aa in range(3):
            f[3 * b + aa] = (
                Blk[b, 0, aa] * fl[3 * b]
                + Blk[b, 1, aa] * fl[3 * b + 1]
                + Blk[b, 2, aa] * fl[3 * b + 2]
            )
    for k in range(6):
        acc = 0.0
        for row in range(24):
            acc += Y[row, k] * fl[row]
        fz[k] = acc
    for k in range(6):
        c = k % 3
        jp = 2 if k < 3 else 3
        jm = 0 if k < 3 else 1
        f[6 * jp + c] += fz[k]
        f[6 * jm + c] -= fz[k]
    return V


@njit(cache=True, error_model="numpy")
def corot_workspace():
    """Work arrays of :func:`corot_force` / :func:`corot_tangent` (one set per thread)."""
    return (
        np.empty((3, 3)),  # E
        np.empty((6, 3, 3)),  # dE
        np.empty((4, 3)),  # r
        np.empty((6, 3)),  # Om
        np.empty(24),  # y
        np.empty((4, 3, 3)),  # Ti
        np.empty((4, 3, 3)),  # Gp
        np.empty((8, 3, 3)),  # Blk
        np.empty((4, 3)),  # th
        np.empty((24, 6)),  # Y
        np.empty(24),  # fl
        np.empty((4, 9)),  # sg
        np.empty(6),  # fz
        np.empty((4, 6)),  # Ue
        np.empty((2, 3)),  # pq
        np.empty((3, 3)),  # R
        np.empty((3, 3)),  # Tn
        np.empty((3, 3)),  # tmp
        np.empty((3, 3)),  # Rd
        np.empty((6, 6, 3)),  # Fw
        np.empty((24, 24)),  # Kl
        np.empty((9, 24)),  # Bg
        np.empty((9, 24)),  # CB
        np.empty((4, 3)),  # xw (unused)
        np.empty((6, 6, 3, 3)),  # d2E
        frame_workspace(),
        np.empty((24, 24)),  # PT
        np.empty((24, 24)),  # P
        np.empty((6, 24)),  # KYT
        np.empty((24, 6)),  # Gm
        np.empty((6, 6)),  # Hz
        np.empty((8, 3, 3)),  # G3
        np.empty((6, 3)),  # V3
        np.empty((3, 3)),  # E (scratch)
        np.empty((6, 3, 3)),  # dE (scratch)
    )


@njit(cache=True, error_model="numpy")
def corot_tangent(ws, K):
    """Exact Hessian (24, 24) after :func:`corot_force` filled ``ws`` (and K_l in ws[20])."""
    (E, dE, r, Om, y, Ti, Gp, Blk, th, Y, fl, sg, fz, Ue, pq, R, Tn, tmp, Rd, Fw) = ws[:20]
    Kl = ws[20]
    d2E = ws[24]
    FW = ws[25]
    PT = ws[26]
    P = ws[27]
    KYT = ws[28]
    Gm = ws[29]
    Hz = ws[30]
    G3 = ws[31]
    V3 = ws[32]
    frame_derivs_into(pq[0], pq[1], ws[33], ws[34], d2E, FW)
    _material(Kl, Blk, Y, K, Gm, Hz, PT, P, KYT)
    _geometric(fl, Ue, E, dE, d2E, r, Om, Ti, Gp, th, K, Gm, Hz, G3, V3)
    _scatter(K, Gm, Hz)


@njit(cache=True, error_model="numpy")
def reference_forces_tangent(conn, Xrel, Xpq, E0, a, C, U, nonlinear):
    """Forces (n_el, 24), exact Hessians (n_el, 24, 24) and energies (n_el,) of the EICR
    shells by the pre-optimisation algorithm (dense frame second derivatives ``d2E``,
    dense ``B^T K_l B`` products, full symmetrisation) on the dense core ``core_element``.
    Arguments as the fields of ``shell.ShellPrecomputed`` and the nodal state ``U``."""
    n_el = conn.shape[0]
    fe = np.empty((n_el, 24))
    Ke = np.empty((n_el, 24, 24))
    en = np.empty(n_el)
    ws = corot_workspace()
    for e in range(n_el):
        en[e] = corot_force(e, conn, Xrel, Xpq, E0, a, C, U, nonlinear, ws, fe[e])
        corot_tangent(ws, Ke[e])
    return fe, Ke, en
