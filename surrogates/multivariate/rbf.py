"""Cubic radial-basis-function surrogate with a linear polynomial tail."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy import linalg
from scipy.spatial.distance import cdist

from surrogates.errors import SurrogateError
from surrogates.multivariate.base import _Surrogate

__all__ = ["RBFSurrogate"]


class RBFSurrogate(_Surrogate):
    """Cubic radial-basis-function surrogate with a linear polynomial tail.

    On scaled inputs ``u`` and standardised outputs,
    ``s(u) = Σ_j c_j·‖u − u_j‖³ + b_0 + Σ_i b_i·u_i`` with ``(Φ + λI) c + P b = y``, ``Pᵀ c = 0``
    (``Φ_jk = ‖u_j − u_k‖³``, ``P = [1, U]``). The cubic kernel is conditionally positive definite
    of order 2, so the saddle-point system is non-singular for distinct points not all on one
    hyperplane. ``λ = 0`` interpolates; ``λ > 0`` smooths noisy data. There is nothing random:
    ``seed`` is accepted (and validated) only for the common contract.

    Options of :meth:`fit`
    ----------------------
    smoothing : float, default 0.0
        ``λ >= 0`` added to the kernel diagonal, in standardised-output units.
    """

    _PARAMS = ("smoothing",)

    @property
    def hyperparameters(self) -> dict[str, Any]:
        """``{"kernel": "cubic", "smoothing": λ}``."""
        return {"kernel": "cubic", "smoothing": float(self._params["smoothing"])}

    @classmethod
    def _optimise(cls, U, ys, seed, smoothing=0.0, **unknown):
        if unknown:
            raise SurrogateError(f"unknown RBFSurrogate option(s): {sorted(unknown)}")
        number = isinstance(smoothing, (int, float, np.floating)) and not isinstance(smoothing, bool)
        if not number or not 0 <= smoothing < math.inf:
            raise SurrogateError(f"smoothing = {smoothing!r} is invalid: must be a finite number >= 0")
        if smoothing == 0 and np.unique(U, axis=0).shape[0] < U.shape[0]:
            raise SurrogateError("X has duplicate points: the RBF cannot interpolate them; use smoothing > 0")
        return {"smoothing": np.array(float(smoothing))}

    @staticmethod
    def _n_weights(n: int, d: int) -> int:
        return n + d + 1

    def _setup(self, ys, weights):
        self._params["smoothing"] = np.asarray(self._params["smoothing"], dtype=float).reshape(())
        n, d = self._U.shape
        if weights is not None:
            self._weights = weights
            return
        P = np.hstack([np.ones((n, 1)), self._U])
        if np.linalg.matrix_rank(P) < d + 1:
            raise SurrogateError("X lies on a hyperplane: the linear tail of the RBF is not determined")
        A = np.zeros((n + d + 1, n + d + 1))
        A[:n, :n] = cdist(self._U, self._U) ** 3
        A[np.arange(n), np.arange(n)] += self._params["smoothing"]
        A[:n, n:] = P
        A[n:, :n] = P.T
        rhs = np.r_[ys, np.zeros(d + 1)]
        try:
            self._weights = linalg.solve(A, rhs, assume_a="sym", check_finite=False)
        except linalg.LinAlgError:
            raise SurrogateError("RBF system is singular (duplicate or degenerate points)") from None

    def _mean_std(self, U):
        n = self.n_train
        c, b = self._weights[:n], self._weights[n:]
        # row-wise sums (not a BLAS product) make a point's prediction independent of its batch
        return np.sum(cdist(U, self._U) ** 3 * c, axis=1) + b[0] + np.sum(U * b[1:], axis=1)

    def _casadi_std(self, ca, u):
        n = self.n_train
        c, b = self._weights[:n], self._weights[n:]
        diff = ca.repmat(u.T, n, 1) - ca.DM(self._U)
        r2 = ca.sum2(diff * diff)
        # r³ = (r²)^1.5 keeps the derivative finite (zero) at the nodes, unlike sqrt(r²)³
        return ca.dot(ca.DM(c), r2**1.5) + float(b[0]) + ca.dot(ca.DM(b[1:]), u)
