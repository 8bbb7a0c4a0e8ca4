"""Mode tracking across an airspeed sweep by eigenvector correlation.

Sorting eigenvalues by frequency swaps modes wherever two frequencies approach, coalesce
or veer; following each eigenvector from one speed to the next does not. The correlation
of mode i at one speed with mode j at the next is the modal assurance criterion
MAC_ij = |v_i^H w_j|^2 / (|v_i|^2 |w_j|^2). Conjugate partners are never matched across
the real axis, since a root in the upper half-plane stays there or becomes real: this
resolves the one case the MAC cannot, lightly damped conjugate pairs whose eigenvectors
differ only by conjugation.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

__all__ = ["mac", "track_modes"]


def _abs2(z: np.ndarray) -> np.ndarray:
    return z.real**2 + z.imag**2


def mac(previous: np.ndarray, current: np.ndarray, *, unit: bool = False) -> np.ndarray:
    """Batched MAC between the columns of ``previous`` and ``current``, shape (..., m, m).

    ``unit=True`` skips the normalisation for columns already of unit norm, as
    ``numpy.linalg.eig`` returns them.
    """
    cross = _abs2(np.conj(np.swapaxes(previous, -1, -2)) @ current)
    if unit:
        return cross
    norm_p = _abs2(previous).sum(axis=-2)[..., :, None]
    norm_c = _abs2(current).sum(axis=-2)[..., None, :]
    return cross / (norm_p * norm_c)


def track_modes(eigenvalues: np.ndarray, eigenvectors: np.ndarray) -> np.ndarray:
    """Order the eigenpairs of consecutive steps so that each column follows one mode.

    Parameters
    ----------
    eigenvalues
        Shape (n, m), as returned by a batched ``numpy.linalg.eig``.
    eigenvectors
        Shape (n, m_states, m), eigenvectors in columns of unit norm (as from
        ``numpy.linalg.eig``).

    Returns
    -------
    order
        Shape (n, m): ``eigenvalues[k, order[k, p]]`` is mode ``p`` at step ``k``;
        ``order[0]`` is the identity.
    """
    n, m = eigenvalues.shape
    if n == 1:
        return np.arange(m)[None, :]
    similarity = mac(eigenvectors[:-1], eigenvectors[1:], unit=True)
    half = np.sign(eigenvalues.imag)
    similarity[half[:-1, :, None] * half[1:, None, :] < 0] = -1.0
    best = similarity.argmax(axis=2)  # (n-1, m): column at step k+1 of column j at step k
    unique = (np.sort(best, axis=1) == np.arange(m)).all(axis=1)
    for k in np.flatnonzero(~unique):
        # Two modes claim the same successor: take the assignment of largest total MAC.
        _, best[k] = linear_sum_assignment(similarity[k], maximize=True)
    # Compose the step permutations; most steps are the identity, so only the others cost.
    order = np.empty((n, m), dtype=int)
    current = np.arange(m)
    start = 0
    for k in np.flatnonzero((best != np.arange(m)).any(axis=1)):
        order[start : k + 1] = current
        current = best[k][current]
        start = k + 1
    order[start:] = current
    return order
