"""Lemma 1 of the paper: Omega = S D U for a real matrix with non-zero leading minors.

S is symmetric positive definite, D diagonal with entries +-1, U unit upper triangular.
Construction: the LDU factorisation Omega = L D0 U0 (L unit lower, D0 diagonal, U0 unit
upper; it exists exactly when the leading principal minors are non-zero) gives

    S = L |D0| L^T,   D = sign(D0),   U = D L^-T D U0,

and then S D U = L |D0| D D L^-T D U0 = L |D0| D U0 = L D0 U0 = Omega, since D L^-T D is
unit upper triangular (D = D^-1 only flips signs of off-diagonal entries).
"""

from __future__ import annotations

import numpy as np

__all__ = ["sdu_factorize", "ldu_factorize"]


def ldu_factorize(Omega, *, rtol: float = 1e-12):
    """Doolittle LDU without pivoting: Omega = L diag(d) U0.

    Raises ValueError naming the first vanishing leading principal minor (pivot d_k =
    minor_k / minor_{k-1}); a pivot below ``rtol * max|Omega|`` counts as vanishing.
    """
    Omega = np.asarray(Omega, dtype=float)
    if Omega.ndim != 2 or Omega.shape[0] != Omega.shape[1] or Omega.shape[0] == 0:
        raise ValueError(f"Omega: must be a non-empty square matrix, got shape {Omega.shape}")
    if not np.all(np.isfinite(Omega)):
        raise ValueError("Omega: must be finite")
    m = Omega.shape[0]
    scale = max(float(np.max(np.abs(Omega))), np.finfo(float).tiny)
    work = Omega.copy()
    L = np.eye(m)
    d = np.zeros(m)
    for k in range(m):
        pivot = work[k, k]
        if abs(pivot) <= rtol * scale:
            raise ValueError(
                f"leading principal minor {k + 1} (of the top-left {k + 1}x{k + 1} block) "
                f"vanishes (pivot {pivot:.3g}); Lemma 1 needs all leading minors non-zero"
            )
        d[k] = pivot
        L[k + 1 :, k] = work[k + 1 :, k] / pivot
        work[k + 1 :, k:] -= np.outer(L[k + 1 :, k], work[k, k:])
    U0 = np.triu(work) / d[:, None]
    return L, d, U0


def sdu_factorize(Omega, *, rtol: float = 1e-12):
    """Lemma 1: returns (S, D, U) with S D U = Omega (see module docstring)."""
    L, d, U0 = ldu_factorize(Omega, rtol=rtol)
    D = np.diag(np.sign(d))
    S = L @ np.diag(np.abs(d)) @ L.T
    S = 0.5 * (S + S.T)
    Linv_T = np.linalg.solve(L, np.eye(len(d))).T
    U = D @ Linv_T @ D @ U0
    U = np.triu(U)
    np.fill_diagonal(U, 1.0)
    return S, D, U
