"""Figure 5's normalised expected reward: on the m trajectories S sampled at an
iteration, Σ_{τ∈S} R(τ)·p(τ) / Σ_{τ'∈S} p(τ') (section 4.2), with R(τ) the paper's
T-step average reward (``Trajectory.trajectory_reward``) and p(τ) = Π_t p_t the product
of the probabilities stored with the steps (``behaviour_probs``: the probability, or
density, with which the sampler chose each action; see the learner's policy family).

p(τ) of a 2000-step episode underflows any float, so the weights are computed in log
space: log p(τ) = Σ_t log p_t, and the ratio is taken after subtracting the largest
log p(τ), which it does not change.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pb_core.trajectory import Trajectory


def normalised_expected_reward(trajectories: Sequence[Trajectory]) -> float:
    """Σ R(τ)p(τ) / Σ p(τ) over ``trajectories`` (module docstring)."""
    with np.errstate(divide="ignore"):
        log_p = np.array([np.log(t.behaviour_probs).sum() for t in trajectories])
    top = log_p.max()
    if not np.isfinite(top):
        raise ValueError(
            "invalid trajectories for the normalised expected reward: every one has "
            "probability 0 (expected a stored probability > 0 at every step of some trajectory)"
        )
    weights = np.exp(log_p - top)
    rewards = np.array([t.trajectory_reward for t in trajectories])
    return float(np.sum(weights * rewards) / np.sum(weights))

