"""Parameter checks shared by the control laws.

Every law validates its parameters once, at construction, and raises ``ValueError`` naming the
parameter and the allowed range, so a mis-sized gain fails loudly before the first sample
instead of producing a silently wrong command.
"""

from __future__ import annotations

import numpy as np


def as_matrix(name: str, value, shape: tuple[int, int] | None = None) -> np.ndarray:
    """Return ``value`` as a finite float 2-D array, optionally of a required shape."""
    arr = np.array(value, dtype=float)
    if arr.ndim != 2:
        raise ValueError(f"{name} must be a 2-D matrix; got an array with {arr.ndim} dimensions")
    if shape is not None and arr.shape != tuple(shape):
        raise ValueError(f"{name} must have shape {tuple(shape)}; got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


def as_vector(name: str, value, size: int | None = None) -> np.ndarray:
    """Return ``value`` as a finite float 1-D array, optionally of a required length."""
    arr = np.array(value, dtype=float)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a 1-D vector; got an array with {arr.ndim} dimensions")
    if size is not None and arr.size != size:
        raise ValueError(f"{name} must have length {size}; got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


def positive_scalar(name: str, value) -> float:
    """A finite scalar > 0."""
    v = float(value)
    if not np.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} must be a finite number > 0; got {value!r}")
    return v


def scalar_in(name: str, value, low: float, high: float, *, low_open=True, high_open=False):
    """A finite scalar in the interval (low, high] (openness selectable)."""
    v = float(value)
    ok_low = v > low if low_open else v >= low
    ok_high = v < high if high_open else v <= high
    if not (np.isfinite(v) and ok_low and ok_high):
        lb = "(" if low_open else "["
        rb = ")" if high_open else "]"
        raise ValueError(f"{name} must lie in {lb}{low}, {high}{rb}; got {value!r}")
    return v


def symmetric_positive_definite(name: str, value, size: int) -> np.ndarray:
    """A symmetric positive definite ``size`` x ``size`` matrix (e.g. an adaptive gain Γ = Γᵀ > 0)."""
    arr = as_matrix(name, value, (size, size))
    if not np.allclose(arr, arr.T, rtol=1e-12, atol=1e-14):
        raise ValueError(f"{name} must be symmetric (Γ = Γᵀ)")
    if np.min(np.linalg.eigvalsh(arr)) <= 0.0:
        raise ValueError(f"{name} must be positive definite (all eigenvalues > 0)")
    return arr


def diagonal_positive(name: str, value, size: int) -> np.ndarray:
    """A diagonal matrix with strictly positive diagonal (the gains K, K1, K2 of chapters 2-3)."""
    arr = as_matrix(name, value, (size, size))
    if np.any(np.abs(arr - np.diag(np.diag(arr))) > 0.0):
        raise ValueError(f"{name} must be diagonal")
    if np.any(np.diag(arr) <= 0.0):
        raise ValueError(f"{name} must have a strictly positive diagonal")
    return arr


def hurwitz(name: str, value, size: int) -> np.ndarray:
    """A ``size`` x ``size`` matrix whose eigenvalues all have negative real part."""
    arr = as_matrix(name, value, (size, size))
    if np.max(np.linalg.eigvals(arr).real) >= 0.0:
        raise ValueError(f"{name} must be Hurwitz (all eigenvalues with real part < 0)")
    return arr


def full_row_rank(name: str, value, rows: int | None = None) -> np.ndarray:
    """A matrix of full row rank (the output matrix C)."""
    arr = as_matrix(name, value)
    if rows is not None and arr.shape[0] != rows:
        raise ValueError(f"{name} must have {rows} rows; got {arr.shape[0]}")
    if np.linalg.matrix_rank(arr) != arr.shape[0]:
        raise ValueError(f"{name} must have full row rank {arr.shape[0]}")
    return arr
