"""Left/right consistency: keep an edge only where both images saw the same 3-D edge move.

For a control point, a small 3-D displacement Δ moves its edge along the normal by a_L·Δ px in
the left image and a_R·Δ px in the right. Under a prior Δ ~ N(0, s² I) and edge noise σ per
image, the pair of measured offsets d = (d_L, d_R) is Gaussian with covariance
C = s² A Aᵀ + σ² I, A = [a_L; a_R]. A real edge found in both images passes the χ² test
dᵀ C⁻¹ d < χ²₂; an edge in one image only (a shadow, a texture, a reflection) does not, because
the two cameras, 12 cm apart, see hand edges move almost together and the test allows only the
disparity change a depth error makes. Among each image's few strongest peaks, the pair of equal
polarity with the lowest χ² is kept.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..._spatial import FloatArray

CHI2_2DOF_99 = 9.21


def consistent_pairs(
    a_left: FloatArray,
    a_right: FloatArray,
    off_left: FloatArray,
    str_left: FloatArray,
    off_right: FloatArray,
    str_right: FloatArray,
    prior_m: float,
    sigma_px: float,
    chi2_max: float = CHI2_2DOF_99,
) -> tuple[FloatArray, FloatArray, FloatArray, NDArray[np.bool_]]:
    """Per point, the most consistent (left, right) peak pair: offsets, χ² and acceptance.

    a_* are N×3 (px per metre of point displacement, in one common frame); off_*/str_* are
    N×k candidate offsets and signed strengths (NaN = none), as `search_normals` returns.
    """
    s2, v = prior_m**2, sigma_px**2
    c11 = s2 * np.einsum("ij,ij->i", a_left, a_left) + v
    c22 = s2 * np.einsum("ij,ij->i", a_right, a_right) + v
    c12 = s2 * np.einsum("ij,ij->i", a_left, a_right)
    det = c11 * c22 - c12**2
    i11, i22, i12 = c22 / det, c11 / det, -c12 / det
    dl = off_left[:, :, None]
    dr = off_right[:, None, :]
    chi2 = (
        i11[:, None, None] * dl**2 + 2 * i12[:, None, None] * dl * dr + i22[:, None, None] * dr**2
    )
    same = np.sign(str_left[:, :, None]) == np.sign(str_right[:, None, :])
    chi2 = np.where(same & np.isfinite(chi2), chi2, np.inf)
    n, _, k2 = chi2.shape
    flat = chi2.reshape(n, -1)
    best = np.argmin(flat, axis=1)
    rows = np.arange(n)
    best_chi2 = flat[rows, best]
    il, ir = best // k2, best % k2
    ok = best_chi2 < chi2_max
    return off_left[rows, il], off_right[rows, ir], best_chi2, ok
