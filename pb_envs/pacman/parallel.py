"""Ms. Pac-Man with the four ghosts as agents: a PettingZoo ``ParallelEnv``.

``parallel_env(**kwargs)`` returns :class:`PacManParallelEnv`; ``env(**kwargs)`` its
AEC version (``pettingzoo.utils.parallel_to_aec``), as PettingZoo's own envs offer.

## Agents
``pacman_0`` and ``ghost_0`` .. ``ghost_3`` (Blinky, Pinky, Inky, Sue), all acting on
every step; one step is one tick of the game of :class:`~pb_envs.pacman.env.PacManEnv`
(:func:`pb_envs.pacman.play.play`).

## Actions
``Discrete(5)`` for everyone: UP, RIGHT, DOWN, LEFT, NEUTRAL. Ms. Pac-Man's action is
her requested move, as in the Gymnasium env. A ghost's action is used only at its
decision points, the ticks where the simulator asks a ghost controller: outside the
lair, allowed to move this tick, and on a junction or on the lair's exit node before
its first move. There, a legal non-reversing move is taken; anything else (NEUTRAL, a
wall, a reversal) falls through to "keep going, else a random allowed move", the
engine's rule. Everywhere else ghost actions are ignored. ``infos[ghost]
["action_mask"]`` marks the moves that would be taken as asked on the next step (the
allowed moves at a decision point, none elsewhere) plus NEUTRAL, which is always
accepted. An agent missing from the actions dict plays NEUTRAL.

## Observations
``pacman_0``: the 25 features of ``PacManEnv`` (:mod:`pb_envs.pacman.observations`).
Each ghost: ``Box(0, 1, (15,), float32)``: for UP, RIGHT, DOWN, LEFT whether the move
is allowed (legal and not a reversal, 0 inside the lair), then for each the distance
to Ms. Pac-Man through that move (``1 + path length`` over 197, 1 when not allowed),
then its edible time / 200, its lair time / 100, whether it decides on the next step,
and its heading one-hot (all 0 before its first move). ``state()`` is the grid
observation ``(9, 31, 28)`` uint8.

## Rewards
Ms. Pac-Man: the change of score of the tick. Each ghost: its negative (the ghosts
share one zero-sum team reward).

## Episode end
Everyone is terminated when the level is cleared or the game is over, and truncated
when the level clock reaches 4,000 ticks or after ``max_cycles`` steps (default 4000).
Episodes are scored as the Gymnasium env's (``metadata["episode_scoring"]``,
:data:`pb_core.scoring.GAME_SCORE`): the game score, and every agent's
``infos[agent]["goal_reached"]`` says whether the level is cleared (a game over is a
termination, not a goal).
All randomness comes from the generator seeded by ``reset(seed=...)``.

PettingZoo's module convention, ``pb_envs.pacman_parallel_v0``, re-exports this module.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv
from pettingzoo.utils import parallel_to_aec

from pb_core.checks import check_positive_int
from pb_core.scoring import GAME_SCORE
from pb_envs.pacman.engine import ghosts_may_move
from pb_envs.pacman.maze import NEUTRAL, maze
from pb_envs.pacman.observations import features, grid, observation_space
from pb_envs.pacman.play import action_masks, play
from pb_envs.pacman.render import RENDER_FPS, RendersGameZero
from pb_envs.pacman.state import EDIBLE_TIME, INITIAL_LAIR_TIMES, LEVEL_TICKS, N_GHOSTS, GameState
from pb_envs.pacman.tables import tables
from pb_envs.rendering import check_render_mode

PACMAN = "pacman_0"
GHOSTS = tuple(f"ghost_{i}" for i in range(N_GHOSTS))
N_GHOST_FEATURES = 15
MAX_LAIR_TIME = max(INITIAL_LAIR_TIMES)
HEADINGS = np.eye(5, 4, dtype=np.float32)


def ghost_observations(s: GameState) -> np.ndarray:
    """``(4, 15)`` observations of the ghosts of game 0 (layout in the module docstring)."""
    m, t = maze(), tables()
    nodes, dirs = s.ghosts[0], s.ghost_dirs[0]
    allowed = t.allowed[nodes, dirs, :4] & (nodes != m.lair)[:, None]
    first = np.where(allowed, m.neighbour[nodes, :4], m.lair)
    to_pacman = m.distance[first, s.pacman[0]].astype(np.float32)
    out = np.empty((N_GHOSTS, N_GHOST_FEATURES), dtype=np.float32)
    out[:, :4] = allowed
    out[:, 4:8] = np.minimum((to_pacman + 1) / (m.max_distance + 1), 1.0)
    out[:, 8] = s.edible[0] / EDIBLE_TIME
    out[:, 9] = s.lair[0] / MAX_LAIR_TIME
    out[:, 10] = deciding_next(s)
    out[:, 11:] = HEADINGS[dirs]
    return out


def deciding_next(s: GameState) -> np.ndarray:
    """``(4,)`` which ghosts of game 0 will ask for a move on the next tick (unless a
    reversal decides for them): the engine's rule of who moves, at a decision point."""
    return ghosts_may_move(s)[0] & tables().decides[s.ghosts[0], s.ghost_dirs[0]]


class PacManParallelEnv(RendersGameZero, ParallelEnv):
    """Ms. Pac-Man against four ghost agents; the manual is the module docstring."""

    metadata: ClassVar[dict[str, Any]] = {
        "name": "pacman_parallel_v0",
        "render_modes": ["human", "rgb_array"],
        "render_fps": RENDER_FPS,
        "episode_scoring": GAME_SCORE,
        "is_parallelizable": True,
    }

    def __init__(self, max_cycles: int = LEVEL_TICKS, render_mode: str | None = None):
        max_cycles = check_positive_int("max_cycles", max_cycles)
        check_render_mode(render_mode, self.metadata["render_modes"])
        self.max_cycles = max_cycles
        self.render_mode = render_mode
        self.possible_agents = [PACMAN, *GHOSTS]
        self.agents: list[str] = []
        self._observation_spaces = {
            PACMAN: observation_space("features"),
            **{
                ghost: spaces.Box(0.0, 1.0, (N_GHOST_FEATURES,), dtype=np.float32)
                for ghost in GHOSTS
            },
        }
        self._action_spaces = {agent: spaces.Discrete(5) for agent in self.possible_agents}
        self.state_space = observation_space("grid")
        self.game: GameState | None = None
        self.cycles = 0
        self._rng: np.random.Generator | None = None
        self._ghost_moves = np.full((1, N_GHOSTS), NEUTRAL, dtype=np.int64)
        self._renderer = None

    def observation_space(self, agent: str) -> spaces.Box:
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Discrete:
        return self._action_spaces[agent]

    def _ghosts_as_asked(self, state: GameState, deciding: np.ndarray, uniforms: np.ndarray):
        return self._ghost_moves

    def _observe(self) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        s = self.game
        ghost_obs = ghost_observations(s)
        observations = {PACMAN: features(s)[0], **dict(zip(GHOSTS, ghost_obs, strict=True))}
        shared = {
            "score": int(s.score[0]),
            "lives": int(s.lives[0]),
            "level_tick": int(s.level_tick[0]),
            "pills_left": int(s.pills_left[0]),
            "goal_reached": bool(s.cleared[0]),
        }
        infos = {PACMAN: {**shared, "action_mask": action_masks(s)[0]}}
        deciding = deciding_next(s)
        allowed = tables().allowed[s.ghosts[0], s.ghost_dirs[0]].astype(np.int8)
        for i, ghost in enumerate(GHOSTS):
            mask = allowed[i] * np.int8(deciding[i])
            mask[NEUTRAL] = 1
            infos[ghost] = {**shared, "action_mask": mask}
        return observations, infos

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int | np.integer)):
            raise ValueError(f"invalid seed {seed!r}: expected an int or None")
        if seed is not None or self._rng is None:
            self._rng = np.random.default_rng(seed)
        self.game = GameState(1)
        self.cycles = 0
        self.agents = self.possible_agents[:]
        if self.render_mode == "human":
            self.render()
        return self._observe()

    def _moves(self, actions: dict[str, Any]) -> tuple[int, np.ndarray]:
        unknown = set(actions) - set(self.agents)
        if unknown:
            raise ValueError(
                f"invalid agent {sorted(unknown)[0]!r}: expected one of {self.agents}"
            )
        moves = {}
        for agent in self.agents:
            action = actions.get(agent, NEUTRAL)
            if not self._action_spaces[agent].contains(action):
                raise ValueError(
                    f"invalid action {action!r} for {agent}: expected an element of Discrete(5)"
                )
            moves[agent] = int(action)
        return moves[PACMAN], np.array([[moves[ghost] for ghost in GHOSTS]], dtype=np.int64)

    def step(self, actions: dict[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        if not self.agents:
            raise RuntimeError("the episode is over: call reset() before step()")
        pacman_move, self._ghost_moves = self._moves(actions)
        s = self.game
        rewards, _, _ = play(
            s, np.array([pacman_move]), self._rng, self._ghosts_as_asked, "tick"
        )
        self.cycles += 1
        reward = float(rewards[0])
        terminated = bool(s.terminated[0])
        truncated = not terminated and (bool(s.truncated[0]) or self.cycles >= self.max_cycles)
        observations, infos = self._observe()
        agents = self.agents
        self.agents = [] if terminated or truncated else agents
        if self.render_mode == "human":
            self.render()
        return (
            observations,
            {agent: reward if agent == PACMAN else -reward for agent in agents},
            dict.fromkeys(agents, terminated),
            dict.fromkeys(agents, truncated),
            infos,
        )

    def state(self) -> np.ndarray:
        """The grid observation of the game: walls, pills, characters, edible ghosts."""
        if self.game is None:
            raise RuntimeError("call reset() before state()")
        return grid(self.game)[0]


def parallel_env(**kwargs: Any) -> PacManParallelEnv:
    """The ``ParallelEnv`` (PettingZoo's ``parallel_env()`` convention)."""
    return PacManParallelEnv(**kwargs)


def env(**kwargs: Any):
    """The AEC version of :func:`parallel_env` (PettingZoo's ``env()`` convention)."""
    return parallel_to_aec(PacManParallelEnv(**kwargs))

