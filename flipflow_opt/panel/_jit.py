"""The numba decorator of the panel's compiled loops (plain Python if numba is missing)."""

from __future__ import annotations

try:
    import numba

    njit = numba.njit(cache=True, fastmath=False, nogil=True)
    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - numba is a declared dependency
    HAVE_NUMBA = False

    def njit(f):
        return f
