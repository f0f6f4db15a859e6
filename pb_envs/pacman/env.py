"""Ms. Pac-Man vs random ghosts, first level (``PacMan-PB-v0``).

## Description
A headless, seedable reimplementation of the first level (maze A) of the Ms. Pac-Man
vs Ghosts simulator (Essex, v6.2) with its random ghosts, the setting of the paper's
section 4.4 (spec: ``shared/specs/pacman.md``). Ms. Pac-Man moves on a graph of 1,292
nodes; four ghosts leave their lair after 40, 60, 80 and 100 ticks; a power pill
makes them edible for 200 ticks. The raw game is ``env.unwrapped.game``, a
:class:`~pb_envs.pacman.state.GameState` of one game (positions, pills, timers).

## Action space
``Discrete(5)`` in the simulator's order: 0 UP, 1 RIGHT, 2 DOWN, 3 LEFT, 4 NEUTRAL
(keep going). A move into a wall is replaced by her last direction if that is
possible, else she stands still (and, as in the simulator, forgets her direction:
NEUTRAL then keeps her still); reversing is always allowed.

## Observation space
``obs_type="features"`` (default): ``Box(0, 1, (25,), float32)``, per direction
UP/RIGHT/DOWN/LEFT whether it is legal and the scaled shortest-path distance through
that first move to the nearest pill, power pill, non-edible ghost and edible ghost,
then the remaining edible time and her heading (layout:
:mod:`pb_envs.pacman.observations`). ``metadata["action_features"]`` names each
action's columns (a direction's block and heading bit; none for NEUTRAL), for
learners that read a state per action. ``obs_type="grid"``: ``Box(0, 1, (9, 31, 28),
uint8)`` tile planes: walls, pills, power pills, Ms. Pac-Man, each ghost, edible
ghosts.

## Starting state
Always the same: Ms. Pac-Man 2 units right of tile (13, 23), facing LEFT, 3 lives,
all 224 pills, the ghosts in the lair. The randomness is in the ghosts.

## Transition
One tick, in the spec's order: she moves one node; eats the pill there (+10) or the
power pill (+50: the ghosts outside the lair turn edible and reverse, the ghost
multiplier returns to 1); the ghosts move (a global reversal with probability 0.0015,
else each ghost outside the lair steps on, edible ones at half speed, choosing only
at junctions); collisions in ghost order at distance <= 2: an edible ghost is eaten
(200, 400, 800, 1600), a non-edible one costs a life and sends everyone back to the
start (pills and the level clock carry on); timers count down; an extra life at
10,000 points. Engine details: :mod:`pb_envs.pacman.engine`.

``decision="tick"`` (default, as the simulator): one step is one tick.
``decision="junction"``: one step runs the requested move and then follows the
corridor until she reaches a junction, stands still or loses a life (or the episode
ends), summing the rewards, since corridors leave no real choice; ``info["ticks"]``
tells how many ticks the step took.

``ghosts``: ``"random"`` (default, the simulator's random ghosts: a uniform draw from
the five moves at each junction, illegal draws falling through to "straight on"),
``"uniform"`` (uniform over the legal non-reversing moves), or a callable, the hook
for your own controller (:mod:`pb_envs.pacman.ghosts`).

All randomness comes from the generator seeded by ``reset(seed=...)``: an episode
replays exactly from (seed, actions).

## Reward
The change of score: 10 per pill, 50 per power pill, 200 x multiplier per ghost eaten.
At most 14,400 on the level.

## Episode end
Terminated when all 224 pills are eaten or the last life is lost. Truncated by the
env itself when the level clock reaches 4,000 ticks (deaths do not reset it). The
registration's ``max_episode_steps=4000`` (``TimeLimit``) counts steps: with
``decision="tick"`` it ends the episode on the same step as the level clock, with
``decision="junction"`` (at least one tick per step) it never binds first.
A step after the episode ended (terminated, or truncated by the level clock) is
refused until ``reset``, in one line that changes nothing (:mod:`pb_envs.stepping`).

Clearing the level is the goal, a game over is not: ``info["goal_reached"]`` tells
them apart. The episodes are scored by the game score
(``metadata["episode_scoring"]`` is :data:`pb_core.scoring.GAME_SCORE`: the metric
is the score, the goal is read from ``info["goal_reached"]``).

## Info
``score``, ``lives``, ``level_tick``, ``pills_left``, ``ticks`` (ticks of this step)
and ``action_mask`` (int8, 5: the directions with a neighbour, NEUTRAL always 1).
Every step adds ``goal_reached``, a bool: the level was cleared on this step (every
pill eaten, even if her last life went on the same tick); True only on a
terminating step; and ``life_lost``, a bool: she lost a life on this step (which
ends a junction-mode step; ``lives`` alone cannot tell when the extra life came on
the same tick).

## Version history
- v0: first version, the simulator's rules of the spec (with step 4 as corrected:
  the lair timers count down on the tick of a lost life too); ``info["life_lost"]``;
  ``metadata["action_features"]``.
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from pb_core.checks import check_choice, check_positive_int
from pb_core.scoring import GAME_SCORE
from pb_envs.actions import check_action, validated_discrete_actions
from pb_envs.autoreset import checked_autoreset_mode, checked_reset_mask
from pb_envs.pacman.ghosts import GhostController, ghost_controller
from pb_envs.pacman.observations import (
    OBS_TYPES,
    OBSERVERS,
    observation_metadata,
    observation_space,
)
from pb_envs.pacman.play import DECISIONS, action_masks, play
from pb_envs.pacman.render import RENDER_FPS, PacManRenderer, RendersGameZero
from pb_envs.pacman.state import LEVEL_TICKS, GameState
from pb_envs.rendering import check_render_mode
from pb_envs.stepping import check_episode_running


class PacManEnv(RendersGameZero, gym.Env[np.ndarray, np.int64]):
    """Ms. Pac-Man (``PacMan-PB-v0``), an adapter over the game of
    :mod:`~pb_envs.pacman.play`; the manual is the module docstring."""

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["human", "rgb_array"],
        "render_fps": RENDER_FPS,
        "episode_scoring": GAME_SCORE,
    }

    def __init__(
        self,
        render_mode: str | None = None,
        obs_type: str = "features",
        decision: str = "tick",
        ghosts: str | GhostController = "random",
    ):
        check_render_mode(render_mode, self.metadata["render_modes"])
        self.obs_type = check_choice("obs_type", obs_type, OBS_TYPES)
        self.decision = check_choice("decision", decision, DECISIONS)
        self.ghosts = ghost_controller(ghosts)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, **observation_metadata(self.obs_type)}
        self.observation_space = observation_space(self.obs_type)
        self.action_space = spaces.Discrete(5)
        self._observe = OBSERVERS[self.obs_type]
        self.game: GameState | None = None
        self._over = False
        self._renderer = None

    def _info(self, ticks: int) -> dict[str, Any]:
        s = self.game
        return {
            "score": int(s.score[0]),
            "lives": int(s.lives[0]),
            "level_tick": int(s.level_tick[0]),
            "pills_left": int(s.pills_left[0]),
            "ticks": ticks,
            "action_mask": action_masks(s)[0],
        }

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.game = GameState(1)
        self._over = False
        if self.render_mode == "human":
            self.render()
        return self._observe(self.game)[0], self._info(0)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        check_episode_running(self.game is not None, self._over)
        # A plain int in range is the common case; anything else gets the space's test.
        if not (type(action) is int and 0 <= action < 5):
            check_action(action, self.action_space)
        s = self.game
        rewards, life_lost, ticks = play(
            s, np.array([action], dtype=np.int64), self.np_random, self.ghosts, self.decision
        )
        cleared = bool(s.pills_left[0] == 0)
        terminated = cleared or bool(s.game_over[0])
        truncated = not terminated and bool(s.level_tick[0] >= LEVEL_TICKS)
        self._over = terminated or truncated
        if self.render_mode == "human":
            self.render()
        info = self._info(int(ticks[0]))
        info["goal_reached"] = cleared
        info["life_lost"] = bool(life_lost[0])
        return self._observe(s)[0], float(rewards[0]), terminated, truncated, info


class PacManVectorEnv(VectorEnv):
    """``num_envs`` games stepped together in numpy (the manual is the module docstring).

    One engine runs the whole batch and draws from one generator; with the same seed,
    ``num_envs=1`` reproduces the single env exactly. ``max_episode_steps`` (passed by
    ``gymnasium.make_vec`` from the registration) also truncates a row after that many
    steps; the 4,000-tick level clock applies anyway. ``info`` holds the single env's
    keys as arrays, each with its ``_key`` mask (every row): on a step, ``goal_reached``
    is True in the rows that cleared the level on that step, ``life_lost`` in the rows
    that lost a life on it (False in rows that did not play). ``metadata`` carries the
    single env's ``episode_scoring`` and ``action_features`` and the instance's
    ``autoreset_mode``.

    ## Autoreset
    ``autoreset_mode``, a :class:`gymnasium.vector.AutoresetMode` or its value:

    - ``NEXT_STEP`` (default): a row whose episode ended is reset by the next ``step``,
      which ignores its action and returns the start observation with reward 0 and both
      flags False (a reset draws nothing).
    - ``DISABLED``: a row whose episode ended is frozen. Later steps ignore its action,
      neither play nor observe it and draw nothing for it; they return its last
      observation, reward 0, both flags False and ``goal_reached`` False, until
      ``reset(options={"reset_mask": mask})`` restarts the rows of ``mask`` (a bool numpy
      array of shape ``(num_envs,)`` with at least one True) and returns the
      observations of every row. So a sampler whose rows end at different times pays
      only for the rows still playing.

    ``reset(seed=s, options={"reset_mask": mask})`` reseeds the generator first;
    ``reset()`` without a mask restarts every row. A masked reset works in NEXT_STEP
    mode too: its rows restart at once instead of on the next step.

    Each tick, the rows that play take their draws from the generator in row order, so
    a row's game depends on which rows play with it (a batch of one plays the single
    env's game).
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "render_fps": RENDER_FPS,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
        "episode_scoring": GAME_SCORE,
    }

    def __init__(
        self,
        num_envs: int = 1,
        obs_type: str = "features",
        decision: str = "tick",
        ghosts: str | GhostController = "random",
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
    ):
        num_envs = check_positive_int("num_envs", num_envs)
        if max_episode_steps is not None and (
            isinstance(max_episode_steps, bool)
            or not isinstance(max_episode_steps, int | np.integer)
            or max_episode_steps < 1
        ):
            raise ValueError(
                f"invalid max_episode_steps {max_episode_steps!r}: expected an int >= 1 or None"
            )
        check_render_mode(render_mode, self.metadata["render_modes"])
        self.num_envs = num_envs
        self.obs_type = check_choice("obs_type", obs_type, OBS_TYPES)
        self.decision = check_choice("decision", decision, DECISIONS)
        self.ghosts = ghost_controller(ghosts)
        self.autoreset_mode = checked_autoreset_mode(autoreset_mode)
        self.metadata = {
            **self.metadata,
            "autoreset_mode": self.autoreset_mode,
            **observation_metadata(self.obs_type),
        }
        self._freezes = self.autoreset_mode is AutoresetMode.DISABLED
        self.max_episode_steps = max_episode_steps
        self.render_mode = render_mode
        self.single_observation_space = observation_space(self.obs_type)
        self.single_action_space = spaces.Discrete(5)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._observe = OBSERVERS[self.obs_type]
        self.game: GameState | None = None
        self.steps = np.zeros(self.num_envs, dtype=np.int64)
        self.prev_done = np.zeros(self.num_envs, dtype=np.bool_)
        # DISABLED mode only: the last observation of every row, so that a step observes
        # the rows that played and no others.
        self._observations: np.ndarray | None = None

    def _info(self, ticks: np.ndarray, **step_keys: np.ndarray) -> dict[str, Any]:
        s = self.game
        info = {
            "score": s.score.copy(),
            "lives": s.lives.copy(),
            "level_tick": s.level_tick.copy(),
            "pills_left": s.pills_left.copy(),
            "ticks": ticks,
            "action_mask": action_masks(s),
            **step_keys,
        }
        every_row = np.ones(self.num_envs, dtype=np.bool_)
        return {**info, **{f"_{key}": every_row.copy() for key in info}}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        mask = None
        if options is not None and "reset_mask" in options:
            mask = checked_reset_mask(options["reset_mask"], self.num_envs)
            if self.game is None:
                raise RuntimeError("call reset() without a reset_mask before a masked reset")
        super().reset(seed=seed)
        if mask is None:
            self.game = GameState(self.num_envs)
            self.steps = np.zeros(self.num_envs, dtype=np.int64)
            self.prev_done = np.zeros(self.num_envs, dtype=np.bool_)
            if self._freezes:
                self._observations = self._observe(self.game)
        else:
            fresh = GameState(int(np.count_nonzero(mask)))
            self.game.put(mask, fresh)
            self.steps = np.where(mask, 0, self.steps)
            self.prev_done = self.prev_done & ~mask
            if self._freezes:
                self._observations[mask] = self._observe(fresh)
        observations = self._observations.copy() if self._freezes else self._observe(self.game)
        return observations, self._info(np.zeros(self.num_envs, dtype=np.int64))

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if self.game is None:
            raise RuntimeError("call reset() before step()")
        actions = validated_discrete_actions(actions, self.single_action_space, self.num_envs)
        # The rows whose episode ended on an earlier step: NEXT_STEP resets them now,
        # DISABLED leaves them frozen; neither plays them.
        waiting = self.prev_done
        if not waiting.any():
            rewards, life_lost, ticks = play(
                self.game, actions, self.np_random, self.ghosts, self.decision
            )
            if self._freezes:
                self._observations = self._observe(self.game)
        else:
            rewards = np.zeros(self.num_envs, dtype=np.int64)
            ticks = np.zeros(self.num_envs, dtype=np.int64)
            life_lost = np.zeros(self.num_envs, dtype=np.bool_)
            live = np.flatnonzero(~waiting)
            if len(live):
                sub = self.game.take(live)
                rewards[live], life_lost[live], ticks[live] = play(
                    sub, actions[live], self.np_random, self.ghosts, self.decision
                )
                self.game.put(live, sub)
                if self._freezes:
                    self._observations[live] = self._observe(sub)
            if not self._freezes:
                self.game.put(waiting, GameState(int(waiting.sum())))
        self.steps = np.where(waiting, self.steps if self._freezes else 0, self.steps + 1)
        terminated = self.game.terminated & ~waiting
        truncated = self.game.truncated & ~waiting
        if self.max_episode_steps is not None:
            truncated |= (self.steps >= self.max_episode_steps) & ~terminated & ~waiting
        ended = terminated | truncated
        self.prev_done = (ended | waiting) if self._freezes else ended
        observations = self._observations.copy() if self._freezes else self._observe(self.game)
        return (
            observations,
            rewards.astype(np.float64),
            terminated,
            truncated,
            self._info(ticks, goal_reached=terminated & self.game.cleared, life_lost=life_lost),
        )

    def render(self) -> list[np.ndarray] | None:
        """One rgb frame per row (Gymnasium's convention for vector envs)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode: pass render_mode='rgb_array'")
            return None
        if self.game is None:
            raise RuntimeError("call reset() before render()")
        renderer = PacManRenderer("rgb_array", self.metadata["render_fps"])
        try:
            return [renderer.show(self.game, row) for row in range(self.num_envs)]
        finally:
            renderer.close()
