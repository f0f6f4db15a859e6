"""Ms. Pac-Man vs random ghosts, first level (``PacMan-PB-v0``); the manual is
:class:`PacManEnv`'s docstring."""

from __future__ import annotations

import functools
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from pb_envs.classic import ClassicVectorEnv, invalid_action_error
from pb_envs.pacman.engine import LEVEL_TICKS, GameState, advance, draw_uniforms
from pb_envs.pacman.ghosts import GhostController, ghost_controller
from pb_envs.pacman.maze import NEUTRAL, maze
from pb_envs.pacman.observations import OBS_TYPES, OBSERVERS, observation_space
from pb_envs.pacman.tables import tables
from pb_envs.pacman.validation import check_one_of
from pb_envs.rendering import check_render_mode

DECISIONS = ("tick", "junction")
RENDER_FPS = 30


def _step_over(s: GameState, life_lost: np.ndarray) -> np.ndarray:
    """Games whose junction-mode step is over: a decision point, or nothing left to run."""
    return (
        life_lost
        | s.terminated
        | s.truncated
        | maze().is_junction[s.pacman]
        | (s.pacman_dir == NEUTRAL)
    )


def play(
    s: GameState,
    actions: np.ndarray,
    rng: np.random.Generator,
    ghosts: GhostController,
    decision: str,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One env step of every game in ``s``: ``(rewards, life_lost, ticks)``.

    ``decision="tick"`` runs one tick. ``decision="junction"`` runs the first tick with
    the requested move, then follows the corridor (the only non-reversing legal move)
    until she reaches a junction, stands still, loses a life or the episode ends; the
    rewards of those ticks are summed. Games that finish early wait (and draw nothing)
    while the others run on.
    """
    rewards, life_lost = advance(s, actions, draw_uniforms(rng, len(s)), ghosts)
    ticks = np.ones(len(s), dtype=np.int64)
    if decision == "tick":
        return rewards, life_lost, ticks
    t = tables()
    running = np.flatnonzero(~_step_over(s, life_lost))
    while len(running):
        sub = s if len(running) == len(s) else s.take(running)
        corridor = t.options[sub.pacman, sub.pacman_dir, 0]
        sub_rewards, sub_lost = advance(sub, corridor, draw_uniforms(rng, len(sub)), ghosts)
        if sub is not s:
            s.put(running, sub)
        rewards[running] += sub_rewards
        life_lost[running] |= sub_lost
        ticks[running] += 1
        running = running[~_step_over(sub, sub_lost)]
    return rewards, life_lost, ticks


@functools.cache
def _action_mask_of_node() -> np.ndarray:
    masks = np.ones((maze().n_nodes + 1, 5), dtype=np.int8)
    masks[:, :4] = maze().neighbour[:, :4] >= 0
    masks.flags.writeable = False
    return masks


def action_masks(s: GameState) -> np.ndarray:
    """``(n, 5)`` int8: which of UP, RIGHT, DOWN, LEFT lead somewhere; NEUTRAL always 1."""
    return _action_mask_of_node()[s.pacman]


class RendersGameZero:
    """``render()`` and ``close()`` for an env that shows game 0 of its ``self.game``.

    The renderer (a pygame canvas) is created on the first ``render()``.
    """

    render_mode: str | None
    metadata: ClassVar[dict[str, Any]]
    game: GameState | None
    _renderer: Any = None

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn(
                "render() called without a render_mode: pass render_mode='rgb_array' "
                "or 'human' when making the env"
            )
            return None
        if self.game is None:
            raise RuntimeError("call reset() before render()")
        from pb_envs.pacman.render import PacManRenderer

        if self._renderer is None:
            self._renderer = PacManRenderer(self.render_mode, self.metadata["render_fps"])
        return self._renderer.show(self.game, 0)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class PacManEnv(RendersGameZero, gym.Env[np.ndarray, np.int64]):
    """Ms. Pac-Man vs random ghosts, first level (``PacMan-PB-v0``).

    ## Description
    A headless, seedable reimplementation of the first level (maze A) of the Ms. Pac-Man
    vs Ghosts simulator (Essex, v6.2) with its random ghosts, the setting of the paper's
    section 4.4 (spec: ``shared/specs/pacman.md``). Ms. Pac-Man moves on a graph of 1,292
    nodes; four ghosts leave their lair after 40, 60, 80 and 100 ticks; a power pill
    makes them edible for 200 ticks. The raw game is ``env.unwrapped.game``, a
    :class:`~pb_envs.pacman.engine.GameState` of one game (positions, pills, timers).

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
    :mod:`pb_envs.pacman.observations`). ``obs_type="grid"``: ``Box(0, 1, (9, 31, 28),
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

    ## Info
    ``score``, ``lives``, ``level_tick``, ``pills_left``, ``ticks`` (ticks of this step)
    and ``action_mask`` (int8, 5: the directions with a neighbour, NEUTRAL always 1).

    ## Version history
    - v0: first version, the simulator's rules of the spec.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["human", "rgb_array"],
        "render_fps": RENDER_FPS,
    }

    def __init__(
        self,
        render_mode: str | None = None,
        obs_type: str = "features",
        decision: str = "tick",
        ghosts: str | GhostController = "random",
    ):
        check_render_mode(render_mode, self.metadata["render_modes"])
        self.obs_type = check_one_of("obs_type", obs_type, OBS_TYPES)
        self.decision = check_one_of("decision", decision, DECISIONS)
        self.ghosts = ghost_controller(ghosts)
        self.render_mode = render_mode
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
        if self.game is None:
            raise RuntimeError("call reset() before step()")
        # A plain int in range is the common case; anything else gets the space's test.
        if not (type(action) is int and 0 <= action < 5) and not self.action_space.contains(action):
            raise invalid_action_error(action, self.action_space)
        if self._over:
            raise RuntimeError("the episode is over: call reset() before step()")
        s = self.game
        rewards, _, ticks = play(
            s, np.array([action], dtype=np.int64), self.np_random, self.ghosts, self.decision
        )
        terminated = bool(s.pills_left[0] == 0 or s.game_over[0])
        truncated = not terminated and bool(s.level_tick[0] >= LEVEL_TICKS)
        self._over = terminated or truncated
        if self.render_mode == "human":
            self.render()
        return (
            self._observe(s)[0],
            float(rewards[0]),
            terminated,
            truncated,
            self._info(int(ticks[0])),
        )


class PacManVectorEnv(VectorEnv):
    """``num_envs`` games stepped together in numpy; see :class:`PacManEnv`.

    One engine runs the whole batch and draws from one generator; with the same seed,
    ``num_envs=1`` reproduces the single env exactly. Autoreset is NEXT_STEP: a row whose
    episode ended is reset by the next ``step``, which ignores its action and returns
    the start observation with reward 0 and both flags False (a reset draws nothing).
    ``max_episode_steps`` (passed by ``gymnasium.make_vec`` from the registration) also
    truncates a row after that many steps; the 4,000-tick level clock applies anyway.
    ``info`` holds the single env's keys as arrays, each with its ``_key`` mask.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "render_fps": RENDER_FPS,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        obs_type: str = "features",
        decision: str = "tick",
        ghosts: str | GhostController = "random",
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
    ):
        if isinstance(num_envs, bool) or not isinstance(num_envs, int | np.integer) or num_envs < 1:
            raise ValueError(f"invalid num_envs {num_envs!r}: expected an int >= 1")
        if max_episode_steps is not None and (
            isinstance(max_episode_steps, bool)
            or not isinstance(max_episode_steps, int | np.integer)
            or max_episode_steps < 1
        ):
            raise ValueError(
                f"invalid max_episode_steps {max_episode_steps!r}: expected an int >= 1 or None"
            )
        check_render_mode(render_mode, self.metadata["render_modes"])
        self.num_envs = int(num_envs)
        self.obs_type = check_one_of("obs_type", obs_type, OBS_TYPES)
        self.decision = check_one_of("decision", decision, DECISIONS)
        self.ghosts = ghost_controller(ghosts)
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

    def _info(self, ticks: np.ndarray) -> dict[str, Any]:
        s = self.game
        info = {
            "score": s.score.copy(),
            "lives": s.lives.copy(),
            "level_tick": s.level_tick.copy(),
            "pills_left": s.pills_left.copy(),
            "ticks": ticks,
            "action_mask": action_masks(s),
        }
        every_row = np.ones(self.num_envs, dtype=np.bool_)
        return {**info, **{f"_{key}": every_row.copy() for key in info}}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.game = GameState(self.num_envs)
        self.steps = np.zeros(self.num_envs, dtype=np.int64)
        self.prev_done = np.zeros(self.num_envs, dtype=np.bool_)
        return self._observe(self.game), self._info(np.zeros(self.num_envs, dtype=np.int64))

    # The classic vector envs' checks and one-line messages (they read only num_envs
    # and single_action_space).
    _validated_actions = ClassicVectorEnv._validated_actions

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if self.game is None:
            raise RuntimeError("call reset() before step()")
        actions = self._validated_actions(actions)
        resetting = self.prev_done
        rewards = np.zeros(self.num_envs, dtype=np.int64)
        ticks = np.zeros(self.num_envs, dtype=np.int64)
        if not resetting.any():
            rewards, _, ticks = play(self.game, actions, self.np_random, self.ghosts, self.decision)
        else:
            live = np.flatnonzero(~resetting)
            if len(live):
                sub = self.game.take(live)
                rewards[live], _, ticks[live] = play(
                    sub, actions[live], self.np_random, self.ghosts, self.decision
                )
                self.game.put(live, sub)
            self.game.put(resetting, GameState(int(resetting.sum())))
        self.steps = np.where(resetting, 0, self.steps + 1)
        terminated = self.game.terminated & ~resetting
        truncated = self.game.truncated & ~resetting
        if self.max_episode_steps is not None:
            truncated |= (self.steps >= self.max_episode_steps) & ~terminated & ~resetting
        self.prev_done = terminated | truncated
        return (
            self._observe(self.game),
            rewards.astype(np.float64),
            terminated,
            truncated,
            self._info(ticks),
        )

    def render(self) -> list[np.ndarray] | None:
        """One rgb frame per row (Gymnasium's convention for vector envs)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode: pass render_mode='rgb_array'")
            return None
        if self.game is None:
            raise RuntimeError("call reset() before render()")
        from pb_envs.pacman.render import PacManRenderer

        renderer = PacManRenderer("rgb_array", self.metadata["render_fps"])
        try:
            return [renderer.show(self.game, row) for row in range(self.num_envs)]
        finally:
            renderer.close()
