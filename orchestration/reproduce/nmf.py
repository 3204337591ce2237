"""Non-negative matrix factorization V ~ W H (Lee & Seung 2001, multiplicative updates for the Frobenius norm).

V (n_signals, n_samples) >= 0; W (n_signals, k) are the weights, H (k, n_samples) the k synergies. Deterministic:
the start is drawn from a seeded generator and the best of `restarts` starts (smallest residual) is kept.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

EPS = 1e-12


@dataclass(frozen=True)
class Factorization:
    weights: np.ndarray  # W (n_signals, k)
    synergies: np.ndarray  # H (k, n_samples)
    residual: float  # ||V - W H||_F / ||V||_F

    def reconstruct(self) -> np.ndarray:
        return self.weights @ self.synergies


def nmf(v: np.ndarray, k: int, *, iterations: int = 2000, restarts: int = 5, seed: int = 0,
        tol: float = 1e-7) -> Factorization:
    """Factorize the non-negative matrix v into k synergies."""
    v = np.asarray(v, dtype=float)
    if v.ndim != 2 or np.any(v < 0) or not np.all(np.isfinite(v)):
        raise ValueError("nmf: v must be a finite, non-negative 2-D array")
    if not 1 <= k <= min(v.shape):
        raise ValueError(f"nmf: k = {k} must be in 1..{min(v.shape)}")
    rng = np.random.default_rng(seed)
    scale = np.sqrt(max(float(v.mean()), EPS) / k)
    norm_v = max(float(np.linalg.norm(v)), EPS)
    best: Factorization | None = None
    for _ in range(restarts):
        w = rng.uniform(0.1, 1.0, (v.shape[0], k)) * scale
        h = rng.uniform(0.1, 1.0, (k, v.shape[1])) * scale
        previous = np.inf
        for i in range(iterations):
            h *= (w.T @ v) / (w.T @ w @ h + EPS)
            w *= (v @ h.T) / (w @ (h @ h.T) + EPS)
            if i % 50 == 49:
                err = float(np.linalg.norm(v - w @ h)) / norm_v
                if previous - err < tol:
                    break
                previous = err
        err = float(np.linalg.norm(v - w @ h)) / norm_v
        if best is None or err < best.residual:
            best = Factorization(w, h, err)
    assert best is not None
    return best


def row_correlations(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pearson r of each row of a with the same row of b (NaN for a constant row)."""
    a = a - a.mean(axis=1, keepdims=True)
    b = b - b.mean(axis=1, keepdims=True)
    denom = np.sqrt((a * a).sum(axis=1) * (b * b).sum(axis=1))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(denom > 0, (a * b).sum(axis=1) / denom, np.nan)
