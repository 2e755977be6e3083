"""The strip's heights above a grid face along the face's axis, from its nodes: what law 4's
rim (``cell.air_field``) and the sealed fraction (``cell.judge``) read."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def heights_along_face(nodes: NDArray[np.complex128], x_T: NDArray[np.complex128],
                       z_T: NDArray[np.complex128], p_STc: NDArray[np.complex128],
                       s_query_m: FloatArray, *, half_thickness_m: float, cap_m: float,
                       ) -> FloatArray:
    """The strips' heights h above the grid face (K, M) at the positions ``s_query_m`` (M,)
    along each face's x_T, from their nodes (K, N + 1; the gripped edge last), clipped to
    [0, cap_m]; a position the strip does not reach (its gripped edge has slid past it) gets
    ``cap_m``. Read from the gripped edge towards A, the strip's s is made non-decreasing (a
    fold back over itself is ignored); a strip behind the face plane (wrapping the rim) is at
    h = 0 there."""
    rel = nodes - p_STc[:, None]
    s_n = np.maximum.accumulate((rel * x_T.conjugate()[:, None]).real[:, ::-1], axis=1)
    # np.minimum(np.maximum(.)) is np.clip without its Python wrapper (the same values here:
    # they differ only at -0.0, which x - half_thickness_m > 0 cannot give)
    h_n = np.minimum(np.maximum((rel * z_T.conjugate()[:, None]).real[:, ::-1]
                                - half_thickness_m, 0.0), cap_m)
    out = np.empty((s_n.shape[0], s_query_m.size))
    for k in range(s_n.shape[0]):
        out[k] = np.interp(s_query_m, s_n[k], h_n[k], left=cap_m, right=cap_m)
    return out
