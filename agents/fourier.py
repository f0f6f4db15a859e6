"""The Fourier basis of Konidaris, Osentoski & Thomas (2011), order n.

Each state variable is scaled to [0, 1] by its bounds (the observation space's, which
the env docstrings state: Corridor [-1, 11], Mountain Car [-1.2, 0.6] × [-0.07, 0.07],
Acrobot [-π, π]² × [-4π, 4π] × [-9π, 9π]); a scaled value outside [0, 1] is clipped
to it. The features are

    φ_i(s) = cos(π c_i · s),   c_i ∈ {0, ..., n}^d,

(n + 1)^d of them (order 3: 4, 16 and 256 for Corridor, Mountain Car and Acrobot),
c_0 = 0 first (the constant feature), then in lexicographic order. The value-based
learners keep one weight vector per action over these features.

Per-basis learning rates (Konidaris et al., section 4): α_i = α/‖c_i‖₂, and α for
c_i = 0; :meth:`FourierBasis.learning_rate_scales` returns the factors 1/‖c_i‖ (1 for
c_0).
"""

from __future__ import annotations

import itertools

import numpy as np

from pb_core.checks import check_positive_int

MAX_FEATURES = 1_000_000
"""The largest basis built: (order + 1)^d features (order 2 on the helicopter's 12
dimensions is 531,441; order 3 on Ms. Pac-Man's 25 would be 4^25 ≈ 1.1e15)."""


def basis_size(order: int, dimension: int) -> int:
    """The number of features, (order + 1)^dimension, or the one-line error past
    :data:`MAX_FEATURES` (checked before anything is built)."""
    n_features = (order + 1) ** dimension  # a Python int: no overflow
    if n_features > MAX_FEATURES:
        raise ValueError(
            f"invalid Fourier basis: order {order} over {dimension} dimensions makes "
            f"{n_features:.3g} features, expected at most {MAX_FEATURES:,}"
        )
    return n_features


class FourierBasis:
    """cos(π c·s) for every c in {0..order}^d, on states scaled by ``low`` and ``high``."""

    def __init__(self, low: np.ndarray, high: np.ndarray, order: int = 3):
        self.order = check_positive_int("order", order, minimum=0)
        self.low = np.asarray(low, dtype=np.float64).reshape(-1)
        self.high = np.asarray(high, dtype=np.float64).reshape(-1)
        if self.low.shape != self.high.shape:
            raise ValueError(
                f"invalid bounds: low has shape {self.low.shape}, high {self.high.shape}"
            )
        if not (np.isfinite(self.low).all() and np.isfinite(self.high).all()):
            raise ValueError(
                f"invalid bounds [{self.low}, {self.high}]: the Fourier basis needs finite bounds"
            )
        if not (self.high > self.low).all():
            raise ValueError(f"invalid bounds [{self.low}, {self.high}]: expected high > low")
        self.dimension = len(self.low)
        basis_size(self.order, self.dimension)
        self.coefficients = np.array(
            list(itertools.product(range(self.order + 1), repeat=self.dimension)),
            dtype=np.float64,
        )
        self._frequencies = np.pi * self.coefficients.T  # (d, K), so φ = cos(s @ this)

    @property
    def n_features(self) -> int:
        return len(self.coefficients)

    def scale(self, states: np.ndarray) -> np.ndarray:
        """States mapped to [0, 1]^d by the bounds (clipped)."""
        states = np.asarray(states, dtype=np.float64)
        return np.clip((states - self.low) / (self.high - self.low), 0.0, 1.0)

    def features(self, states: np.ndarray) -> np.ndarray:
        """φ(s) for a batch ``(n, d)`` → ``(n, K)``, or one state ``(d,)`` → ``(K,)``."""
        return np.cos(self.scale(states) @ self._frequencies)

    def learning_rate_scales(self) -> np.ndarray:
        """1/‖c_i‖₂ per feature, 1 for c = 0: α_i = α·scale_i (Konidaris et al. 2011)."""
        norms = np.linalg.norm(self.coefficients, axis=1)
        return np.where(norms > 0, 1.0 / np.where(norms > 0, norms, 1.0), 1.0)
