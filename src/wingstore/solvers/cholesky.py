"""Supernodal sparse Cholesky factorisation ``P A P^T = L L^T`` (numba, our own code).

For the symmetric positive definite effective matrices of the structural time
step (``c_a M + c_v C + K_t(q)``), whose pattern is fixed for a whole run
(:attr:`wingstore.structure.model.StructureModel.pattern`) while the values
change at every refresh. The work is split accordingly:

* :func:`analyse` (once per pattern): fill-reducing ordering, elimination tree
  and its postorder, column counts of ``L`` from the row subtrees, fundamental
  supernodes and their relaxed amalgamation, the row structure of every
  supernode, the scatter map from the input CSC ``data`` into the factor's
  storage, and the transpose permutation of the pattern (for a cheap exact
  symmetry test, :meth:`CholeskySymbolic.is_symmetric`).
* :func:`factor` (every refresh): the numeric left-looking supernodal
  factorisation, dense block updates through BLAS ``gemm`` (``np.dot``),
  dense Cholesky of the diagonal blocks through LAPACK ``potrf``
  (``np.linalg.cholesky``), triangular solves of the off-diagonal blocks in
  numba loops.
* :func:`solve`: supernodal forward and back substitution, one or several
  right-hand sides, permutations included.

Sources (algorithms read, no code copied):

- T. A. Davis, *Direct Methods for Sparse Linear Systems*, SIAM 2006: §4.1
  elimination tree (``cs_etree``, Liu's algorithm with path compression),
  §4.3 postorder, §4.2/4.4 row subtrees (``cs_ereach``) for the row
  structure and the column counts, §4.9/§9.1 supernodes.
- E. G. Ng and B. W. Peyton, "Block sparse Cholesky algorithms on advanced
  uniprocessor computers", SIAM J. Sci. Comput. 14 (1993) 1034-1056: the
  left-looking supernodal update with descendant linked lists and relative
  indices.
- Y. Chen, T. A. Davis, W. W. Hager, S. Rajamanickam, "CHOLMOD, supernodal
  sparse Cholesky factorization and update/downdate", ACM TOMS 35 (2008):
  relaxed supernode amalgamation (the ``nrelax``/``zrelax`` rule).

Storage: supernode ``s`` holds columns ``first[s] .. first[s+1]-1`` of ``L``
(in the permuted, postordered numbering) and the rows ``rows[rptr[s]:rptr[s+1]]``
(sorted, its own columns first); its values are a dense column-major block
``(n_rows, n_cols)`` at ``lx[xptr[s]:xptr[s+1]]`` (the strict upper triangle of
the leading square is unused), as in CHOLMOD.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numba import njit
from numba.extending import get_cython_function_address
from numpy.typing import NDArray

from wingstore.errors import SolverError

IntArray = NDArray[np.int64]
Array = NDArray[np.float64]


class NotPositiveDefinite(SolverError):
    """A pivot of the Cholesky factorisation is not positive (or not finite)."""


@dataclass(frozen=True)
class Relaxation:
    """Relaxed supernode amalgamation (Chen et al. 2008, CHOLMOD's defaults).

    A child supernode is merged into its parent (when it is the parent's last
    child, so the columns stay contiguous) if the merged supernode has at most
    ``n0`` columns, or at most ``n1`` columns and a fraction of explicit zeros
    below ``z0``, or at most ``n2`` columns and below ``z1``, or any size and
    below ``z2``.
    """

    n0: int = 4
    n1: int = 16
    n2: int = 48
    z0: float = 0.8
    z1: float = 0.1
    z2: float = 0.05


@dataclass(frozen=True, eq=False)
class CholeskySymbolic:
    """Symbolic analysis of a symmetric sparse pattern (see the module docstring).

    Attributes
    ----------
    n : int
        Size of the matrix.
    perm : ndarray (n,) of int64
        Ordering: ``A[perm][:, perm] = L L^T``.
    first : ndarray (n_super + 1,) of int64
        First column of each supernode (permuted numbering), then ``n``.
    rptr, rows : ndarray of int64
        Row structure of supernode ``s``: ``rows[rptr[s]:rptr[s+1]]``.
    xptr : ndarray (n_super + 1,) of int64
        Offsets of the supernodes' dense blocks in the factor's value array.
    col_super : ndarray (n,) of int64
        Supernode of each (permuted) column.
    amap_ptr, amap_src, amap_dst : ndarray of int64
        Scatter of the input ``data``: for supernode ``s``,
        ``lx[amap_dst[k]] += data[amap_src[k]]`` for ``k`` in
        ``amap_ptr[s]:amap_ptr[s+1]``.
    indptr, indices : ndarray
        The CSC pattern analysed (canonical: sorted, no duplicates).
    tperm : ndarray (nnz,) of int64
        ``data[tperm]`` is the data of ``A^T`` in the same pattern (``-1``
        where the transposed entry is not in the pattern).
    nnz_l : int
        Structural non-zeros of ``L`` (column counts of the elimination tree).
    nnz_stored : int
        Entries stored in the supernodal blocks (lower trapezoids, relaxed
        amalgamation zeros included).
    flops : float
        Floating-point operations of the factorisation, ``sum_j c_j^2`` over
        the column counts ``c_j`` of ``L`` (multiplies and adds).
    """

    n: int
    perm: IntArray
    first: IntArray
    rptr: IntArray
    rows: IntArray
    xptr: IntArray
    col_super: IntArray
    amap_ptr: IntArray
    amap_src: IntArray
    amap_dst: IntArray
    indptr: NDArray[np.int32]
    indices: NDArray[np.int32]
    tperm: IntArray
    nnz_l: int
    nnz_stored: int
    flops: float

    @property
    def n_super(self) -> int:
        """Number of supernodes."""
        return self.first.size - 1

    def matches(self, a: sp.spmatrix | sp.sparray) -> bool:
        """Whether ``a`` (CSC) has exactly the pattern analysed."""
        return (
            a.shape == (self.n, self.n)
            and a.nnz == self.indices.size
            and np.array_equal(a.indptr, self.indptr)
            and np.array_equal(a.indices, self.indices)
        )

    def is_symmetric(self, data: Array) -> bool:
        """Exact symmetry of the matrix with this pattern and ``data`` (every entry's
        transpose in the pattern and equal to it)."""
        return _is_symmetric(self.tperm, np.asarray(data, dtype=np.float64))


@dataclass(frozen=True, eq=False)
class CholeskyFactor:
    """Numeric factor ``A[perm][:, perm] = L L^T``.

    Attributes
    ----------
    symbolic : CholeskySymbolic
    lx : ndarray (nnz_stored,)
        Values of the supernodal blocks (layout in :class:`CholeskySymbolic`).
    """

    symbolic: CholeskySymbolic
    lx: Array

    @property
    def n(self) -> int:
        return self.symbolic.n

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``x`` with ``A x = b``, ``b`` (n,) or (n, k); see :func:`solve`."""
        return solve(self, b)

    def to_sparse(self) -> sp.csc_matrix:
        """``L`` (n, n) as a CSC matrix, in the permuted numbering (explicit zeros of
        the relaxed supernodes kept)."""
        s = self.symbolic
        r, c, v = _lower_triplets(s.first, s.rptr, s.rows, s.xptr, self.lx)
        return sp.csc_matrix((v, (r, c)), shape=(s.n, s.n))


# --------------------------------------------------------------------------- symbolic


@njit(cache=True)
def _etree(n: int, colptr: np.ndarray, rowind: np.ndarray) -> np.ndarray:
    """Elimination tree of a symmetric pattern given by its upper triangle
    (column ``k`` lists rows ``i < k``); Liu's algorithm with path compression
    (Davis 2006, §4.1)."""
    parent = np.full(n, -1, np.int64)
    ancestor = np.full(n, -1, np.int64)
    for k in range(n):
        for p in range(colptr[k], colptr[k + 1]):
            i = rowind[p]
            while i != -1 and i < k:
                nxt = ancestor[i]
                ancestor[i] = k
                if nxt == -1:
                    parent[i] = k
                i = nxt
    return parent


@njit(cache=True)
def _postorder(parent: np.ndarray) -> np.ndarray:
    """Depth-first postorder of a forest (children in increasing order; Davis 2006, §4.3)."""
    n = parent.size
    head = np.full(n, -1, np.int64)
    nxt = np.full(n, -1, np.int64)
    for j in range(n - 1, -1, -1):
        p = parent[j]
        if p != -1:
            nxt[j] = head[p]
            head[p] = j
    post = np.empty(n, np.int64)
    stack = np.empty(n, np.int64)
    k = 0
    for root in range(n):
        if parent[root] != -1:
            continue
        top = 0
        stack[0] = root
        while top >= 0:
            p = stack[top]
            c = head[p]
            if c == -1:
                top -= 1
                post[k] = p
                k += 1
            else:
                head[p] = nxt[c]
                top += 1
                stack[top] = c
    return post


@njit(cache=True)
def _col_counts(n: int, colptr: np.ndarray, rowind: np.ndarray, parent: np.ndarray) -> np.ndarray:
    """Column counts of ``L`` (diagonal included) by walking the row subtrees: row ``k``
    of ``L`` is the set of nodes on the tree paths from each ``i < k`` with
    ``A[i, k] != 0`` up to ``k`` (Davis 2006, §4.2, ``cs_ereach``). O(nnz(L))."""
    cc = np.ones(n, np.int64)
    mark = np.full(n, -1, np.int64)
    for k in range(n):
        mark[k] = k
        for p in range(colptr[k], colptr[k + 1]):
            i = rowind[p]
            while i < k and mark[i] != k:
                mark[i] = k
                cc[i] += 1
                i = parent[i]
    return cc


@njit(cache=True)
def _supernodes(
    parent: np.ndarray,
    cc: np.ndarray,
    n0: int,
    n1: int,
    n2: int,
    z0: float,
    z1: float,
    z2: float,
) -> np.ndarray:
    """First columns of the relaxed supernodes (then ``n``) of a postordered tree.

    Fundamental supernodes: ``j`` joins ``j + 1`` if ``j + 1`` is its parent, ``j`` is
    its only child and ``cc[j] == cc[j + 1] + 1``. Relaxed amalgamation (Chen et
    al. 2008): from the last supernode down, a supernode that is the last child of
    the next one is merged into it when the zeros added stay within the
    :class:`Relaxation` limits.
    """
    n = parent.size
    nchild = np.zeros(n, np.int64)
    for j in range(n):
        if parent[j] != -1:
            nchild[parent[j]] += 1
    fst = np.empty(n + 1, np.int64)
    ns = 0
    for j in range(n):
        if j > 0 and parent[j - 1] == j and nchild[j] == 1 and cc[j - 1] == cc[j] + 1:
            continue
        fst[ns] = j
        ns += 1
    fst[ns] = n
    # per fundamental supernode: columns, rows (of its first column), stored entries, zeros
    ncol = np.empty(ns, np.int64)
    nrow = np.empty(ns, np.int64)
    for s in range(ns):
        ncol[s] = fst[s + 1] - fst[s]
        nrow[s] = cc[fst[s]]
    total = np.empty(ns, np.float64)
    zeros = np.zeros(ns, np.float64)
    for s in range(ns):
        total[s] = ncol[s] * nrow[s] - ncol[s] * (ncol[s] - 1) / 2.0
    keep = np.ones(ns, np.bool_)  # keep[s]: s starts a relaxed supernode
    # group headed by s + 1 (processing downwards): its columns, rows, total, zeros
    g_ncol = ncol[ns - 1]
    g_nrow = nrow[ns - 1]
    g_tot = total[ns - 1]
    g_zero = zeros[ns - 1]
    for s in range(ns - 2, -1, -1):
        last = fst[s + 1] - 1
        merged = False
        if parent[last] == fst[s + 1]:
            # the parent's first column: s is a child of the group headed by s + 1,
            # and its last child since the columns are contiguous in postorder
            m_ncol = ncol[s] + g_ncol
            m_nrow = ncol[s] + g_nrow
            m_tot = m_ncol * m_nrow - m_ncol * (m_ncol - 1) / 2.0
            m_zero = zeros[s] + g_zero + (m_tot - total[s] - g_tot)
            frac = m_zero / m_tot
            if (
                m_ncol <= n0
                or (m_ncol <= n1 and frac < z0)
                or (m_ncol <= n2 and frac < z1)
                or frac < z2
            ):
                keep[s + 1] = False
                g_ncol, g_nrow, g_tot, g_zero = m_ncol, m_nrow, m_tot, m_zero
                merged = True
        if not merged:
            g_ncol, g_nrow, g_tot, g_zero = ncol[s], nrow[s], total[s], zeros[s]
    out = np.empty(ns + 1, np.int64)
    k = 0
    for s in range(ns):
        if keep[s]:
            out[k] = fst[s]
            k += 1
    out[k] = n
    return out[: k + 1]


@njit(cache=True)
def _super_rows(
    n: int, first: np.ndarray, parent: np.ndarray, colptr: np.ndarray, rowind: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Row structure of each supernode: its columns, the rows below of the matrix's
    (lower-triangle) columns, and the rows below of its child supernodes (Davis 2006,
    §4.9). Returns ``rptr, rows, col_super``."""
    nsup = first.size - 1
    col_super = np.empty(n, np.int64)
    for s in range(nsup):
        for j in range(first[s], first[s + 1]):
            col_super[j] = s
    # child lists of the supernodal tree
    head = np.full(nsup, -1, np.int64)
    nxt = np.full(nsup, -1, np.int64)
    for s in range(nsup - 1, -1, -1):
        p = parent[first[s + 1] - 1]
        if p != -1:
            ps = col_super[p]
            nxt[s] = head[ps]
            head[ps] = s
    mark = np.full(n, -1, np.int64)
    cap = 4 * n + colptr[n]
    rows = np.empty(cap, np.int64)
    rptr = np.zeros(nsup + 1, np.int64)
    for s in range(nsup):
        f, l = first[s], first[s + 1]
        start = rptr[s]
        # worst-case size of this supernode's list
        need = l - f + colptr[l] - colptr[f]
        c = head[s]
        while c != -1:
            need += rptr[c + 1] - rptr[c]
            c = nxt[c]
        if start + need > rows.size:
            bigger = np.empty(max(2 * rows.size, start + need), np.int64)
            bigger[:start] = rows[:start]
            rows = bigger
        k = start
        for j in range(f, l):
            mark[j] = s
            rows[k] = j
            k += 1
        for j in range(f, l):
            for p in range(colptr[j], colptr[j + 1]):
                i = rowind[p]
                if i >= l and mark[i] != s:
                    mark[i] = s
                    rows[k] = i
                    k += 1
        c = head[s]
        while c != -1:
            for p in range(rptr[c], rptr[c + 1]):
                i = rows[p]
                if i >= l and mark[i] != s:
                    mark[i] = s
                    rows[k] = i
                    k += 1
            c = nxt[c]
        rows[start + (l - f) : k].sort()
        rptr[s + 1] = k
    return rptr, rows[: rptr[nsup]].copy(), col_super


@njit(cache=True)
def _scatter_map(
    r: np.ndarray,
    c: np.ndarray,
    first: np.ndarray,
    rptr: np.ndarray,
    rows: np.ndarray,
    xptr: np.ndarray,
    col_super: np.ndarray,
) -> np.ndarray:
    """Position in the factor's value array of each lower-triangle entry ``(r, c)``."""
    n = col_super.size
    nsup = first.size - 1
    pos = np.full(n, -1, np.int64)
    order = np.argsort(c, kind="mergesort")
    dst = np.empty(r.size, np.int64)
    k = 0
    for s in range(nsup):
        m = rptr[s + 1] - rptr[s]
        for p in range(rptr[s], rptr[s + 1]):
            pos[rows[p]] = p - rptr[s]
        while k < order.size and col_super[c[order[k]]] == s:
            e = order[k]
            dst[e] = xptr[s] + (c[e] - first[s]) * m + pos[r[e]]
            k += 1
    return dst


@njit(cache=True)
def _is_symmetric(tperm: np.ndarray, data: np.ndarray) -> bool:
    for k in range(tperm.size):
        t = tperm[k]
        if t < 0 or data[t] != data[k]:
            return False
    return True


def _transpose_permutation(csc: sp.csc_matrix) -> IntArray:
    """``tperm`` with ``data[tperm]`` the data of the transpose in the same pattern
    (``-1`` for entries whose transpose is not in the pattern)."""
    n = csc.shape[0]
    nnz = csc.nnz
    cols = np.repeat(np.arange(n, dtype=np.int64), np.diff(csc.indptr))
    rows = csc.indices.astype(np.int64)
    key = cols * n + rows  # sorted (canonical CSC)
    tkey = rows * n + cols
    loc = np.searchsorted(key, tkey)
    loc = np.minimum(loc, nnz - 1) if nnz else loc
    ok = key[loc] == tkey if nnz else np.zeros(0, bool)
    return np.where(ok, loc, -1).astype(np.int64)


def default_ordering(a: sp.spmatrix | sp.sparray) -> IntArray:
    """Minimum-degree ordering of ``A^T + A`` computed by SuperLU (MMD_AT_PLUS_A in
    symmetric mode, diagonal pivots): ``A[p][:, p]`` is factorised with little fill.

    Raises
    ------
    NotPositiveDefinite
        If SuperLU finds a zero pivot (the ordering needs a factorisation).
    """
    csc = sp.csc_matrix(a, dtype=float)
    try:
        lu = spla.splu(
            csc, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True}
        )
    except RuntimeError as exc:
        raise NotPositiveDefinite(f"minimum-degree ordering failed: {exc}") from exc
    return np.argsort(lu.perm_c).astype(np.int64)


def analyse(
    a: sp.spmatrix | sp.sparray,
    ordering: np.ndarray | None = None,
    relaxation: Relaxation | None = None,
) -> CholeskySymbolic:
    """Symbolic analysis of the pattern of a symmetric sparse matrix.

    Parameters
    ----------
    a : (n, n) sparse matrix
        The pattern (and, without ``ordering``, the values for SuperLU's
        ordering pass) of a symmetric matrix, stored in full, or as one
        triangle (upper or lower): an entry ``(i, j)`` whose transpose is also
        stored is read from the lower triangle of ``A[p][:, p]`` only. Converted
        to canonical CSC; :func:`factor` takes the ``data`` of that CSC.
    ordering : ndarray (n,) of int, optional
        Fill-reducing ordering ``p`` (``A[p][:, p]`` is factorised); default
        :func:`default_ordering`. It is refined by the postorder of the
        elimination tree (same fill).
    relaxation : Relaxation, optional
        Supernode amalgamation limits (default :class:`Relaxation`).

    Returns
    -------
    CholeskySymbolic
    """
    csc = sp.csc_matrix(a, dtype=float)
    csc.sum_duplicates()
    csc.sort_indices()
    n = csc.shape[0]
    if csc.shape != (n, n):
        raise ValueError(f"matrix must be square, got shape {csc.shape}")
    rel = Relaxation() if relaxation is None else relaxation
    if ordering is None:
        ordering = default_ordering(csc) if n > 0 else np.zeros(0, np.int64)
    p0 = np.asarray(ordering, dtype=np.int64)
    if p0.shape != (n,) or not np.array_equal(np.sort(p0), np.arange(n)):
        raise ValueError("ordering must be a permutation of range(n)")
    # symmetric pattern of A + A^T
    pat = sp.csc_matrix((np.ones(csc.nnz), csc.indices, csc.indptr), shape=(n, n))
    pat = (pat + pat.T).tocsc()

    def upper(p: np.ndarray) -> sp.csc_matrix:
        s = sp.triu(pat[p][:, p], k=1, format="csc")
        s.sort_indices()
        return s

    up = upper(p0)
    parent0 = _etree(n, up.indptr.astype(np.int64), up.indices.astype(np.int64))
    post = _postorder(parent0)
    perm = p0[post]
    up = upper(perm)
    ucp, uri = up.indptr.astype(np.int64), up.indices.astype(np.int64)
    parent = _etree(n, ucp, uri)
    cc = _col_counts(n, ucp, uri, parent)
    first = (
        _supernodes(parent, cc, rel.n0, rel.n1, rel.n2, rel.z0, rel.z1, rel.z2)
        if n > 0
        else np.zeros(1, np.int64)
    )
    low = up.T.tocsc()  # strict lower triangle, column j lists rows i > j
    low.sort_indices()
    rptr, rows, col_super = _super_rows(
        n, first, parent, low.indptr.astype(np.int64), low.indices.astype(np.int64)
    )
    ncol = np.diff(first)
    nrow = np.diff(rptr)
    xptr = np.concatenate([[0], np.cumsum(ncol * nrow)]).astype(np.int64)
    # scatter map of the input entries
    pinv = np.empty(n, np.int64)
    pinv[perm] = np.arange(n)
    cols = np.repeat(np.arange(n, dtype=np.int64), np.diff(csc.indptr))
    pr, pc = pinv[csc.indices], pinv[cols]
    tperm = _transpose_permutation(csc)
    use = (pr >= pc) | (tperm < 0)  # the lower entry of a stored pair, or a lone entry
    src = np.flatnonzero(use).astype(np.int64)
    r_e, c_e = np.maximum(pr[src], pc[src]), np.minimum(pr[src], pc[src])
    dst = _scatter_map(r_e, c_e, first, rptr, rows, xptr, col_super)
    order = np.argsort(dst, kind="stable")
    src, dst = src[order], dst[order]
    sup_of = np.searchsorted(xptr, dst, side="right") - 1
    amap_ptr = np.searchsorted(sup_of, np.arange(first.size)).astype(np.int64)
    nnz_l = int(cc.sum())
    return CholeskySymbolic(
        n=n,
        perm=perm,
        first=first,
        rptr=rptr,
        rows=rows,
        xptr=xptr,
        col_super=col_super,
        amap_ptr=amap_ptr,
        amap_src=src,
        amap_dst=dst,
        indptr=csc.indptr.copy(),
        indices=csc.indices.copy(),
        tperm=tperm,
        nnz_l=nnz_l,
        nnz_stored=int(np.sum(ncol * nrow - ncol * (ncol - 1) // 2)),
        flops=float(np.sum(cc.astype(np.float64) ** 2)),
    )


# --------------------------------------------------------------------------- numeric
#
# BLAS/LAPACK (the Fortran routines scipy ships, scipy.linalg.cython_blas/cython_lapack)
# are called from numba through ctypes function pointers passed as arguments (so that the
# compiled code can be cached: no address is baked into it). All pointer arguments are
# ``void *``; the supernodal blocks are column-major (n_rows, n_cols) in ``lx``.

_V = ctypes.c_void_p
_GEMM = ctypes.CFUNCTYPE(None, *([_V] * 13))(
    get_cython_function_address("scipy.linalg.cython_blas", "dgemm")
)
_TRSM = ctypes.CFUNCTYPE(None, *([_V] * 11))(
    get_cython_function_address("scipy.linalg.cython_blas", "dtrsm")
)
_POTRF = ctypes.CFUNCTYPE(None, *([_V] * 5))(
    get_cython_function_address("scipy.linalg.cython_lapack", "dpotrf")
)


@njit(cache=True)
def _factor(
    gemm,
    trsm,
    potrf,
    first: np.ndarray,
    rptr: np.ndarray,
    rows: np.ndarray,
    xptr: np.ndarray,
    col_super: np.ndarray,
    amap_ptr: np.ndarray,
    amap_src: np.ndarray,
    amap_dst: np.ndarray,
    data: np.ndarray,
) -> tuple[np.ndarray, int]:
    """Left-looking supernodal Cholesky (Ng & Peyton 1993). Returns the values and the
    failing supernode (``-1`` on success).

    For each supernode ``s`` in (post)order: assemble its columns of ``A``; for each
    descendant ``d`` whose next row block lies in the columns of ``s`` (a linked list
    per supernode), ``C = L_d[p0:, :] L_d[p0:p1, :]^T`` by one ``dgemm`` and
    subtracted through relative indices; then ``dpotrf`` of the diagonal block and
    ``dtrsm`` of the rows below.
    """
    nsup = first.size - 1
    n = col_super.size
    lx = np.empty(xptr[nsup], np.float64)
    relpos = np.empty(n, np.int64)
    head = np.full(nsup, -1, np.int64)  # descendants waiting to update supernode s
    link = np.full(nsup, -1, np.int64)
    nextp = np.zeros(nsup, np.int64)  # next row (offset in the supernode's rows) to use
    maxr = 1
    for s in range(nsup):
        maxr = max(maxr, rptr[s + 1] - rptr[s])
    cbuf = np.empty(maxr * maxr, np.float64)
    relr = np.empty(maxr, np.int64)
    ch = np.array([ord("N"), ord("T"), ord("L"), ord("R")], np.uint8)
    iv = np.zeros(8, np.int32)  # BLAS integer arguments
    dv = np.array([1.0, 0.0])  # alpha / beta values
    for s in range(nsup):
        f = first[s]
        l = first[s + 1]
        ns = l - f
        r0 = rptr[s]
        m = rptr[s + 1] - r0
        x0 = xptr[s]
        lx[x0 : x0 + m * ns] = 0.0
        for k in range(amap_ptr[s], amap_ptr[s + 1]):
            lx[amap_dst[k]] += data[amap_src[k]]
        for i in range(m):
            relpos[rows[r0 + i]] = i
        # updates from the descendants whose next row block falls in s
        d = head[s]
        while d != -1:
            dnext = link[d]
            nd = first[d + 1] - first[d]
            rd0 = rptr[d]
            md = rptr[d + 1] - rd0
            p0 = nextp[d]
            p1 = p0
            while p1 < md and rows[rd0 + p1] < l:
                p1 += 1
            mm = md - p0
            kk = p1 - p0
            # C (mm, kk), column-major = X Y^T, X = L_d[p0:, :], Y = L_d[p0:p1, :]
            iv[0] = mm
            iv[1] = kk
            iv[2] = nd
            iv[3] = md
            xa = lx[xptr[d] + p0 :]
            gemm(
                ch[0:].ctypes,
                ch[1:].ctypes,
                iv[0:].ctypes,
                iv[1:].ctypes,
                iv[2:].ctypes,
                dv[0:].ctypes,
                xa.ctypes,
                iv[3:].ctypes,
                xa.ctypes,
                iv[3:].ctypes,
                dv[1:].ctypes,
                cbuf.ctypes,
                iv[0:].ctypes,
            )
            for i in range(mm):
                relr[i] = relpos[rows[rd0 + p0 + i]]
            for j in range(kk):
                base = x0 + relr[j] * m  # column rows[p0 + j] - f of s
                cb = j * mm
                for i in range(j, mm):
                    lx[base + relr[i]] -= cbuf[cb + i]
            # d moves on to the supernode of its next row
            nextp[d] = p1
            if p1 < md:
                t = col_super[rows[rd0 + p1]]
                link[d] = head[t]
                head[t] = d
            d = dnext
        # dense Cholesky of the diagonal block (lower, leading dimension m)
        for j in range(ns):
            v = lx[x0 + j * m + j]
            if not (v > 0.0):
                return lx, s
        iv[0] = ns
        iv[1] = m
        iv[2] = 0
        blk = lx[x0:]
        potrf(ch[2:].ctypes, iv[0:].ctypes, blk.ctypes, iv[1:].ctypes, iv[2:].ctypes)
        if iv[2] != 0:
            return lx, s
        # L21 := A21 L11^{-T}: (m - ns, ns), leading dimension m
        if m > ns:
            iv[3] = m - ns
            off = lx[x0 + ns :]
            trsm(
                ch[3:].ctypes,
                ch[2:].ctypes,
                ch[1:].ctypes,
                ch[0:].ctypes,
                iv[3:].ctypes,
                iv[0:].ctypes,
                dv[0:].ctypes,
                blk.ctypes,
                iv[1:].ctypes,
                off.ctypes,
                iv[1:].ctypes,
            )
            t = col_super[rows[r0 + ns]]
            nextp[s] = ns
            link[s] = head[t]
            head[t] = s
    return lx, -1


def factor(sym: CholeskySymbolic, data: Array) -> CholeskyFactor:
    """Numeric Cholesky factorisation ``A[perm][:, perm] = L L^T``.

    Parameters
    ----------
    sym : CholeskySymbolic
        From :func:`analyse` of the pattern.
    data : ndarray (nnz,)
        ``data`` of the canonical CSC matrix with exactly the analysed pattern.

    Returns
    -------
    CholeskyFactor

    Raises
    ------
    NotPositiveDefinite
        If a pivot is not positive (or not finite).
    """
    data = np.ascontiguousarray(data, dtype=np.float64)
    if data.shape != (sym.indices.size,):
        raise ValueError(f"data must have shape ({sym.indices.size},), got {data.shape}")
    lx, bad = _factor(
        _GEMM,
        _TRSM,
        _POTRF,
        sym.first,
        sym.rptr,
        sym.rows,
        sym.xptr,
        sym.col_super,
        sym.amap_ptr,
        sym.amap_src,
        sym.amap_dst,
        data,
    )
    if bad >= 0:
        cols = sym.perm[sym.first[bad] : sym.first[bad + 1]]
        raise NotPositiveDefinite(
            "Cholesky factorisation: matrix is not positive definite "
            f"(non-positive pivot in the block of original columns {cols.min()}..{cols.max()})"
        )
    return CholeskyFactor(sym, lx)


def cholesky(a: sp.spmatrix | sp.sparray, ordering: np.ndarray | None = None) -> CholeskyFactor:
    """:func:`analyse` then :func:`factor` of a sparse symmetric positive definite matrix."""
    sym = analyse(a, ordering)
    csc = sp.csc_matrix(a, dtype=float)
    csc.sum_duplicates()
    csc.sort_indices()
    return factor(sym, csc.data)


# --------------------------------------------------------------------------- solve


@njit(cache=True, fastmath={"reassoc", "contract"})
def _solve1(
    first: np.ndarray,
    rptr: np.ndarray,
    rows: np.ndarray,
    xptr: np.ndarray,
    lx: np.ndarray,
    y: np.ndarray,
) -> None:
    """In place: ``y <- L^{-T} L^{-1} y`` (permuted numbering), one right-hand side.

    The inner loops run over views indexed from 0 (no negative-index wraparound
    test, so that LLVM vectorises them)."""
    nsup = first.size - 1
    maxr = 1
    for s in range(nsup):
        maxr = max(maxr, rptr[s + 1] - rptr[s])
    w = np.empty(maxr, np.float64)
    for s in range(nsup):
        f = first[s]
        ns = first[s + 1] - f
        r0 = rptr[s]
        m = rptr[s + 1] - r0
        r = m - ns
        blk = lx[xptr[s] : xptr[s + 1]]
        ys = y[f : f + ns]
        for j in range(ns):
            col = blk[j * m : j * m + ns]
            t = ys[j] / col[j]
            ys[j] = t
            for i in range(j + 1, ns):
                ys[i] -= col[i] * t
        if r > 0:
            wv = w[:r]
            wv[:] = 0.0
            j = 0
            while j + 4 <= ns:  # four columns at a time: one pass over w
                c0 = blk[j * m + ns : (j + 1) * m]
                c1 = blk[(j + 1) * m + ns : (j + 2) * m]
                c2 = blk[(j + 2) * m + ns : (j + 3) * m]
                c3 = blk[(j + 3) * m + ns : (j + 4) * m]
                t0, t1, t2, t3 = ys[j], ys[j + 1], ys[j + 2], ys[j + 3]
                for i in range(r):
                    wv[i] += c0[i] * t0 + c1[i] * t1 + c2[i] * t2 + c3[i] * t3
                j += 4
            while j < ns:
                col = blk[j * m + ns : (j + 1) * m]
                t = ys[j]
                for i in range(r):
                    wv[i] += col[i] * t
                j += 1
            rw = rows[r0 + ns : r0 + m]
            for i in range(r):
                y[rw[i]] -= wv[i]
    for s in range(nsup - 1, -1, -1):
        f = first[s]
        ns = first[s + 1] - f
        r0 = rptr[s]
        m = rptr[s + 1] - r0
        r = m - ns
        blk = lx[xptr[s] : xptr[s + 1]]
        ys = y[f : f + ns]
        wv = w[:r]
        rw = rows[r0 + ns : r0 + m]
        for i in range(r):
            wv[i] = y[rw[i]]
        if r > 0:
            j = 0
            while j + 4 <= ns:  # ys[j] -= L21[:, j] . w, four columns at a time
                c0 = blk[j * m + ns : (j + 1) * m]
                c1 = blk[(j + 1) * m + ns : (j + 2) * m]
                c2 = blk[(j + 2) * m + ns : (j + 3) * m]
                c3 = blk[(j + 3) * m + ns : (j + 4) * m]
                t0 = 0.0
                t1 = 0.0
                t2 = 0.0
                t3 = 0.0
                for i in range(r):
                    wi = wv[i]
                    t0 += c0[i] * wi
                    t1 += c1[i] * wi
                    t2 += c2[i] * wi
                    t3 += c3[i] * wi
                ys[j] -= t0
                ys[j + 1] -= t1
                ys[j + 2] -= t2
                ys[j + 3] -= t3
                j += 4
            while j < ns:
                col = blk[j * m + ns : (j + 1) * m]
                t = 0.0
                for i in range(r):
                    t += col[i] * wv[i]
                ys[j] -= t
                j += 1
        for j in range(ns - 1, -1, -1):
            col = blk[j * m : j * m + ns]
            t = ys[j]
            for i in range(j + 1, ns):
                t -= col[i] * ys[i]
            ys[j] = t / col[j]


@njit(cache=True)
def _solve2(
    gemm,
    trsm,
    first: np.ndarray,
    rptr: np.ndarray,
    rows: np.ndarray,
    xptr: np.ndarray,
    lx: np.ndarray,
    y: np.ndarray,
) -> None:
    """In place: ``y <- L^{-T} L^{-1} y`` for ``y`` (n, k) C-contiguous: the rows of
    ``y`` of a supernode, ``Y_s`` (ns, k) row-major, are ``Y_s^T`` (k, ns) column-major
    for BLAS (``dtrsm`` on the right, ``dgemm``)."""
    nsup = first.size - 1
    nr = y.shape[1]
    maxr = 1
    for s in range(nsup):
        maxr = max(maxr, rptr[s + 1] - rptr[s])
    wbuf = np.empty(maxr * nr, np.float64)
    yf = y.reshape(-1)
    ch = np.array([ord("N"), ord("T"), ord("L"), ord("R")], np.uint8)
    iv = np.zeros(8, np.int32)
    dv = np.array([1.0, 0.0, -1.0])
    iv[0] = nr
    for s in range(nsup):
        f = first[s]
        ns = first[s + 1] - f
        r0 = rptr[s]
        m = rptr[s + 1] - r0
        iv[1] = ns
        iv[2] = m
        iv[3] = m - ns
        blk = lx[xptr[s] :]
        ys = yf[f * nr :]
        # Y_s^T := Y_s^T L11^{-T}
        trsm(
            ch[3:].ctypes,
            ch[2:].ctypes,
            ch[1:].ctypes,
            ch[0:].ctypes,
            iv[0:].ctypes,
            iv[1:].ctypes,
            dv[0:].ctypes,
            blk.ctypes,
            iv[2:].ctypes,
            ys.ctypes,
            iv[0:].ctypes,
        )
        if m > ns:
            # W^T (k, m - ns) = Y_s^T L21^T
            l21 = lx[xptr[s] + ns :]
            gemm(
                ch[0:].ctypes,
                ch[1:].ctypes,
                iv[0:].ctypes,
                iv[3:].ctypes,
                iv[1:].ctypes,
                dv[0:].ctypes,
                ys.ctypes,
                iv[0:].ctypes,
                l21.ctypes,
                iv[2:].ctypes,
                dv[1:].ctypes,
                wbuf.ctypes,
                iv[0:].ctypes,
            )
            for i in range(m - ns):
                yi = y[rows[r0 + ns + i]]
                for q in range(nr):
                    yi[q] -= wbuf[i * nr + q]
    for s in range(nsup - 1, -1, -1):
        f = first[s]
        ns = first[s + 1] - f
        r0 = rptr[s]
        m = rptr[s + 1] - r0
        iv[1] = ns
        iv[2] = m
        iv[3] = m - ns
        blk = lx[xptr[s] :]
        ys = yf[f * nr :]
        if m > ns:
            for i in range(m - ns):
                yi = y[rows[r0 + ns + i]]
                for q in range(nr):
                    wbuf[i * nr + q] = yi[q]
            # Y_s^T -= G^T L21, G^T (k, m - ns) the gathered rows
            l21 = lx[xptr[s] + ns :]
            gemm(
                ch[0:].ctypes,
                ch[0:].ctypes,
                iv[0:].ctypes,
                iv[1:].ctypes,
                iv[3:].ctypes,
                dv[2:].ctypes,
                wbuf.ctypes,
                iv[0:].ctypes,
                l21.ctypes,
                iv[2:].ctypes,
                dv[0:].ctypes,
                ys.ctypes,
                iv[0:].ctypes,
            )
        # Y_s^T := Y_s^T L11^{-1}
        trsm(
            ch[3:].ctypes,
            ch[2:].ctypes,
            ch[0:].ctypes,
            ch[0:].ctypes,
            iv[0:].ctypes,
            iv[1:].ctypes,
            dv[0:].ctypes,
            blk.ctypes,
            iv[2:].ctypes,
            ys.ctypes,
            iv[0:].ctypes,
        )


def solve(f: CholeskyFactor, b: np.ndarray) -> np.ndarray:
    """Solve ``A x = b`` with the factor ``A[perm][:, perm] = L L^T``.

    Parameters
    ----------
    f : CholeskyFactor
    b : ndarray (n,) or (n, k)

    Returns
    -------
    x : ndarray, the shape of ``b``
    """
    s = f.symbolic
    b = np.asarray(b, dtype=np.float64)
    if b.shape[0] != s.n or b.ndim not in (1, 2):
        raise ValueError(f"right-hand side must have shape ({s.n},) or ({s.n}, k), got {b.shape}")
    y = np.ascontiguousarray(b[s.perm])
    if b.ndim == 1:
        _solve1(s.first, s.rptr, s.rows, s.xptr, f.lx, y)
    else:
        _solve2(_GEMM, _TRSM, s.first, s.rptr, s.rows, s.xptr, f.lx, y)
    x = np.empty_like(y)
    x[s.perm] = y
    return x


@njit(cache=True)
def _lower_triplets(
    first: np.ndarray, rptr: np.ndarray, rows: np.ndarray, xptr: np.ndarray, lx: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    nsup = first.size - 1
    cnt = 0
    for s in range(nsup):
        ns = first[s + 1] - first[s]
        m = rptr[s + 1] - rptr[s]
        cnt += m * ns - ns * (ns - 1) // 2
    r = np.empty(cnt, np.int64)
    c = np.empty(cnt, np.int64)
    v = np.empty(cnt, np.float64)
    k = 0
    for s in range(nsup):
        f = first[s]
        ns = first[s + 1] - f
        m = rptr[s + 1] - rptr[s]
        for i in range(m):
            for j in range(min(i + 1, ns)):
                r[k] = rows[rptr[s] + i]
                c[k] = f + j
                v[k] = lx[xptr[s] + j * m + i]
                k += 1
    return r, c, v
