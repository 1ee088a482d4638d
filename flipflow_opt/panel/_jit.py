"""The numba decorator of the panel's compiled loops (plain Python if numba is missing).

numba's on-disk cache is checked against each function's own file only: a compiled caller keeps the code of
a callee in another module. After editing a kernel module in a working copy, delete
``flipflow_opt/panel/__pycache__/*.nb[ic]`` (an installed copy is unaffected: installing rewrites every file).

``error_model="numpy"``: a division by zero gives inf or NaN (which the kernels' non-finite checks catch)
instead of raising, so the compiled loops carry no zero-division branches and can vectorise.
"""

from __future__ import annotations

try:
    import numba

    njit = numba.njit(cache=True, fastmath=False, nogil=True, error_model="numpy")
    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - numba is a declared dependency
    HAVE_NUMBA = False

    def njit(f):
        return f
