"""Anderson mixing of fixed-point updates (used by the modified-Newton solves)."""

from __future__ import annotations

import numpy as np


class Anderson:
    """Anderson mixing of fixed-point updates, type II (Walker & Ni 2011, eq. 2.1 / Alg. AA).

    For the modified-Newton map ``x -> x + f(x)``, ``f = -A^{-1} r(x)`` with the
    frozen matrix ``A``, the next iterate is ``x + f - (dX + dF) gamma`` with
    ``gamma`` the least-squares minimiser of ``|f - dF gamma|`` over the last
    ``depth`` differences of iterates ``dX`` and updates ``dF``. When the
    frozen matrix differs from the true Jacobian in a few directions (here:
    the membrane-bending coupling of the shells, which turns with the plate),
    this removes them in a few iterations, where plain modified Newton contracts
    by a constant factor per iteration. Mutable, and meant to live for one
    nonlinear solve only (nothing is carried across time steps, so checkpoints
    stay bit-identical unless the history is saved with the state: see
    :attr:`history`).

    The least-squares problem is solved through its ``(m, m)`` normal equations,
    ``m <= depth``, with the pseudo-inverse of the Gram matrix (eigenvalues below
    ``1e-12`` of the largest dropped, for a rank-deficient history); the
    differences are kept in ``(m, n)`` arrays updated in place.
    """

    def __init__(self, depth: int, history: np.ndarray | None = None) -> None:
        self.depth = depth
        self.x_prev: np.ndarray | None = None
        self.f_prev: np.ndarray | None = None
        self._dx: np.ndarray | None = None  # (depth, n) ring of iterate differences
        self._df: np.ndarray | None = None  # (depth, n) ring of update differences
        self._m = 0  # stored pairs
        self._next = 0  # ring slot of the next pair
        if history is not None and depth > 0 and history.size:
            m = min(history.shape[1], depth)
            self._dx = np.empty((depth, history.shape[2]))
            self._df = np.empty((depth, history.shape[2]))
            self._dx[:m] = history[0, -m:]
            self._df[:m] = history[1, -m:]
            self._m, self._next = m, m % depth

    @property
    def history(self) -> np.ndarray:
        """The stored difference pairs, oldest first: (2, m, n) with ``[0]`` the
        iterate differences and ``[1]`` the update differences (m = 0: none).

        ``Anderson(depth, history)`` starts a new solve with them: for a sequence of
        fixed-point maps that differ by constants (the modified-Newton maps of
        successive time steps with the same frozen matrix), the differences stay
        secant information of the map's Jacobian, so the first update of the next
        solve is already mixed.
        """
        if self._m == 0 or self._dx is None:
            return np.zeros((2, 0, 0))
        order = (np.arange(self._m) + (self._next - self._m)) % self.depth
        return np.stack([self._dx[order], self._df[order]])

    def update(self, x: np.ndarray, f: np.ndarray) -> np.ndarray:
        """The step to take from ``x`` given the plain update ``f``."""
        if self.depth <= 0:
            return f
        if self.x_prev is not None:
            if self._dx is None:
                self._dx = np.empty((self.depth, x.size))
                self._df = np.empty((self.depth, x.size))
            k = self._next
            np.subtract(x, self.x_prev, out=self._dx[k])
            np.subtract(f, self.f_prev, out=self._df[k])
            self._next = (k + 1) % self.depth
            self._m = min(self._m + 1, self.depth)
        self.x_prev, self.f_prev = x, f
        if self._m == 0:
            return f
        dF = self._df[: self._m]
        dX = self._dx[: self._m]
        w, V = np.linalg.eigh(dF @ dF.T)
        keep = w > 1e-12 * max(float(w[-1]), 0.0)
        if not np.any(keep):
            return f
        gamma = V[:, keep] @ ((V[:, keep].T @ (dF @ f)) / w[keep])
        return f - gamma @ (dX + dF)
