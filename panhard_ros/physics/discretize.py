"""
Exact discretisation of the linear model: x[k+1] = Ad x[k] + B0 u[k] + B1 u[k+1] + c.

First-order hold (inputs linear between samples) by the block matrix exponential of Van Loan, or
zero-order hold. The constant load b0 (payload offset) is carried as an input that is always one.
"""

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

HOLDS = ('foh', 'zoh')


@dataclass(frozen=True)
class DiscreteModel:
    """Discrete transition for step `dt_s`; `step_matrix` acts on [x, u_k, u_k+1]."""

    dt_s: float
    hold: str
    ad: np.ndarray
    b_current: np.ndarray
    b_next: np.ndarray
    constant: np.ndarray

    @property
    def step_matrix(self) -> np.ndarray:
        """[Ad | B0 | B1], so one step is a single matrix-vector product."""
        return np.hstack([self.ad, self.b_current, self.b_next])


def discretize(a, b, b0, dt_s, hold='foh') -> DiscreteModel:
    """Exact discretisation of x' = a x + b u + b0 for step dt_s (s) and the given input hold."""
    if hold not in HOLDS:
        raise ValueError(f'hold = {hold!r}: must be one of {HOLDS}')
    if not (np.isfinite(dt_s) and dt_s > 0):
        raise ValueError(f'dt_s = {dt_s!r}: must be positive and finite')
    a = np.asarray(a, float)
    b_ext = np.hstack([np.asarray(b, float), np.asarray(b0, float).reshape(-1, 1)])
    n, m = b_ext.shape
    block = np.zeros((n + 2 * m, n + 2 * m))
    block[:n, :n] = a * dt_s
    block[:n, n:n + m] = b_ext * dt_s
    block[n:n + m, n + m:] = np.eye(m)
    e = expm(block)
    ad = e[:n, :n]
    gamma1 = e[:n, n:n + m]  # int_0^T e^{A tau} d tau B
    gamma2 = e[:n, n + m:]  # int_0^T e^{A (T - s)} (s / T) ds B
    constant = gamma1[:, -1]
    if hold == 'zoh':
        return DiscreteModel(
            dt_s, hold, ad, gamma1[:, :-1], np.zeros_like(gamma1[:, :-1]), constant
        )
    return DiscreteModel(dt_s, hold, ad, (gamma1 - gamma2)[:, :-1], gamma2[:, :-1], constant)
