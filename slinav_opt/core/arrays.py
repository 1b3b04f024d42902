"""Arrays handed to the compiled (numba) kernels.

numba compiles a kernel once per argument type, and a read-only array (a
broadcast view, a cached record, a spline's table) is another type than a
writable one: every kernel argument goes through kernel_array, so each kernel
compiles once per install, whichever path reaches it first.
"""

from __future__ import annotations

import numpy as np


def kernel_array(x, dtype=float) -> np.ndarray:
    """x as a C-contiguous, writable array of dtype (copied only when it is not one already; such an x is returned
    as it is without np.require's ~2 us, which the truth's right-hand side would pay at every call)."""
    if type(x) is np.ndarray and x.dtype == dtype and x.flags.c_contiguous and x.flags.writeable:
        return x
    return np.require(x, dtype=dtype, requirements=["C", "W"])
