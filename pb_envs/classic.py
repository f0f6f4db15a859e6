"""The machinery shared by the three classic domains: one batched dynamics, two envs.

Each domain (Corridor World, Mountain Car, Acrobot) is written once, as a
:class:`BatchedDynamics`: numpy functions over a batch of states, shape ``(n, d)``.
:class:`ClassicEnv` (a ``gymnasium.Env``) runs it on a batch of one and
:class:`ClassicVectorEnv` (a ``gymnasium.vector.VectorEnv``) on a batch of
``num_envs``, so the single env and every row of the vector env follow the same
equations by construction, and both draw from their generator in the same order:
the start state at a reset, then the transition noise of each step. With the same
seed, ``num_envs=1`` therefore reproduces the single env's trajectory exactly.

Speed. Each domain's transition is a loop over the rows compiled by numba (a runtime
dependency), and so are the vector env's action check and episode clocks: at the
batch sizes the learners use (tens of rows) a numpy operation costs about a
microsecond of call overhead whatever it computes, so a step written as numpy
operations costs its number of operations, while one compiled call does the whole
step. Random draws stay numpy draws from the env's generator, made before the
compiled call, so the random stream is the one numpy code would draw. The kernels
are compiled at their first call and cached next to the module (numba's
``cache=True``), so only the first process after an install or an edit compiles.

Start states. ``fixed_start=False`` (the default, the "paper" protocol of
``protocol.md``) draws a fresh start state at every reset. ``fixed_start=True`` (the
"authors" protocol: the authors' code drew one start state per run) draws one start
state at the first reset after seeding, and every later episode starts from it,
until ``reset(seed=...)`` is called again with a seed, which draws a new one. In the
vector env all rows share that one start state.
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numba
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from pb_envs.rendering import PygameCanvas, check_render_mode


class BatchedDynamics:
    """A domain written over a batch of states: what the two env classes run.

    Subclasses set the class attributes and implement :meth:`sample_starts`,
    :meth:`transition` and :meth:`draw`. States are float64 arrays of shape ``(n, d)``;
    actions are int64 arrays of shape ``(n,)``. :meth:`transition` is a thin call of
    a numba kernel that loops over the rows (see the module docstring).
    """

    observation_space: spaces.Box
    action_space: spaces.Discrete
    screen_size: ClassVar[tuple[int, int]]

    def sample_starts(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """Draw ``n`` start states from the start distribution."""
        raise NotImplementedError

    def transition(
        self, states: np.ndarray, actions: np.ndarray, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return ``(next_states, rewards, terminated)`` for a batch of transitions."""
        raise NotImplementedError

    def observe(self, states: np.ndarray) -> np.ndarray:
        """The observations of a batch of states (a fresh array)."""
        return states.copy()

    def draw(self, surface: Any, state: np.ndarray) -> None:
        """Paint one state on a pygame surface of size :attr:`screen_size`."""
        raise NotImplementedError


def invalid_action_error(action: Any, space: spaces.Space) -> ValueError:
    """The one-line error for an action outside its space."""
    return ValueError(f"invalid action {action!r}: expected an element of {space}")


class ClassicEnv(gym.Env[np.ndarray, np.int64]):
    """A single env running a :class:`BatchedDynamics` on a batch of one state."""

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"]}

    def __init__(
        self,
        dynamics: BatchedDynamics,
        render_mode: str | None = None,
        fixed_start: bool = False,
    ):
        check_render_mode(render_mode, self.metadata["render_modes"])
        self.dynamics = dynamics
        self.observation_space = dynamics.observation_space
        self.action_space = dynamics.action_space
        self.render_mode = render_mode
        self.fixed_start = bool(fixed_start)
        self.state: np.ndarray | None = None
        self._fixed_start_state: np.ndarray | None = None
        self._canvas: PygameCanvas | None = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if not self.fixed_start:
            self.state = self.dynamics.sample_starts(self.np_random, 1)[0]
        else:
            if seed is not None or self._fixed_start_state is None:
                self._fixed_start_state = self.dynamics.sample_starts(self.np_random, 1)[0]
            self.state = self._fixed_start_state.copy()
        if self.render_mode == "human":
            self.render()
        return self.dynamics.observe(self.state[None])[0], {}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self.state is None:
            raise RuntimeError("call reset() before step()")
        if not self.action_space.contains(action):
            raise invalid_action_error(action, self.action_space)
        next_states, rewards, terminated = self.dynamics.transition(
            self.state[None], np.array([action], dtype=np.int64), self.np_random
        )
        self.state = next_states[0]
        if self.render_mode == "human":
            self.render()
        observation = self.dynamics.observe(next_states)[0]
        return observation, float(rewards[0]), bool(terminated[0]), False, {}

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn(
                "render() called without a render_mode: pass render_mode='rgb_array' "
                "or 'human' to gymnasium.make"
            )
            return None
        if self.state is None:
            raise RuntimeError("call reset() before render()")
        if self._canvas is None:
            self._canvas = PygameCanvas(
                self.dynamics.screen_size, self.render_mode, self.metadata["render_fps"],
                caption=type(self).__name__,
            )
        return self._canvas.show(lambda surface: self.dynamics.draw(surface, self.state))

    def close(self) -> None:
        if self._canvas is not None:
            self._canvas.close()
            self._canvas = None


class ClassicVectorEnv(VectorEnv):
    """A native numpy vector env over a :class:`BatchedDynamics`, NEXT_STEP autoreset.

    A row whose episode ended (terminated, or truncated at ``max_episode_steps``) is
    reset by the next ``step``: that call ignores the row's action and returns the
    new start observation with reward 0 and both flags False, as Gymnasium's
    NEXT_STEP autoreset mode specifies.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        dynamics: BatchedDynamics,
        num_envs: int,
        max_episode_steps: int,
        render_mode: str | None = None,
        fixed_start: bool = False,
    ):
        if isinstance(num_envs, bool) or not isinstance(num_envs, int | np.integer) or num_envs < 1:
            raise ValueError(f"invalid num_envs {num_envs!r}: expected an int >= 1")
        if (
            isinstance(max_episode_steps, bool)
            or not isinstance(max_episode_steps, int | np.integer)
            or max_episode_steps < 1
        ):
            raise ValueError(
                f"invalid max_episode_steps {max_episode_steps!r}: expected an int >= 1"
            )
        check_render_mode(render_mode, self.metadata["render_modes"])
        self.dynamics = dynamics
        self.num_envs = int(num_envs)
        self.max_episode_steps = int(max_episode_steps)
        self.render_mode = render_mode
        self.fixed_start = bool(fixed_start)
        self.single_observation_space = dynamics.observation_space
        self.single_action_space = dynamics.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.states: np.ndarray | None = None
        self.steps = np.zeros(self.num_envs, dtype=np.int64)
        self.prev_done = np.zeros(self.num_envs, dtype=np.bool_)
        self._num_prev_done = 0
        self._fixed_start_state: np.ndarray | None = None

    def _starts(self, n: int, reseeded: bool) -> np.ndarray:
        if not self.fixed_start:
            return self.dynamics.sample_starts(self.np_random, n)
        if reseeded or self._fixed_start_state is None:
            self._fixed_start_state = self.dynamics.sample_starts(self.np_random, 1)[0]
        return np.repeat(self._fixed_start_state[None], n, axis=0)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.states = self._starts(self.num_envs, reseeded=seed is not None)
        self.steps = np.zeros(self.num_envs, dtype=np.int64)
        self.prev_done = np.zeros(self.num_envs, dtype=np.bool_)
        self._num_prev_done = 0
        return self.dynamics.observe(self.states), {}

    def _validated_actions(self, actions: Any) -> np.ndarray:
        array = np.asarray(actions)
        if array.shape != (self.num_envs,) or array.dtype.kind not in "iu":
            # The shape and dtype, not the array: a repr of many rows spans many lines.
            raise ValueError(
                f"invalid actions of shape {array.shape} and dtype {array.dtype}: expected "
                f"an integer array of shape ({self.num_envs},) with elements of "
                f"{self.single_action_space}"
            )
        row = first_invalid_row(array, self.single_action_space.n)
        if row >= 0:
            raise ValueError(
                f"invalid action {int(array[row])} in row {row}: "
                f"expected an element of {self.single_action_space}"
            )
        return array.astype(np.int64, copy=False)

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if self.states is None:
            raise RuntimeError("call reset() before step()")
        actions = self._validated_actions(actions)
        resetting = self.prev_done
        if self._num_prev_done:
            # Only the live rows draw transition noise, and the rows that restart draw
            # a start state, in the single env's order (see the module docstring).
            live = ~resetting
            next_states = self.states.copy()
            rewards = np.zeros(self.num_envs)
            terminated = np.zeros(self.num_envs, dtype=np.bool_)
            if self._num_prev_done < self.num_envs:
                next_states[live], rewards[live], terminated[live] = self.dynamics.transition(
                    self.states[live], actions[live], self.np_random
                )
            next_states[resetting] = self._starts(self._num_prev_done, reseeded=False)
        else:
            next_states, rewards, terminated = self.dynamics.transition(
                self.states, actions, self.np_random
            )
        truncated, self._num_prev_done = advance_clocks(
            self.steps, self.prev_done, terminated, self.max_episode_steps
        )
        self.states = next_states
        return self.dynamics.observe(next_states), rewards, terminated, truncated, {}

    def render(self) -> list[np.ndarray] | None:
        """One rgb frame per row (Gymnasium's convention for vector envs)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode: pass render_mode='rgb_array'")
            return None
        if self.states is None:
            raise RuntimeError("call reset() before render()")
        canvas = PygameCanvas(
            self.dynamics.screen_size, "rgb_array", self.metadata["render_fps"], caption=""
        )
        try:
            return [
                canvas.show(lambda surface, s=state: self.dynamics.draw(surface, s))
                for state in self.states
            ]
        finally:
            canvas.close()


@numba.njit(cache=True)
def first_invalid_row(actions: np.ndarray, num_actions: int) -> int:
    """The first row whose action is outside ``range(num_actions)``, or -1 if none is."""
    for row in range(len(actions)):
        if actions[row] < 0 or actions[row] >= num_actions:
            return row
    return -1


@numba.njit(cache=True)
def advance_clocks(
    steps: np.ndarray, done: np.ndarray, terminated: np.ndarray, max_episode_steps: int
) -> tuple[np.ndarray, int]:
    """The episode clocks of one vector step, in place; returns ``(truncated, number done)``.

    ``done`` holds on entry which rows ended at the previous step (they restart now:
    clock 0, never truncated) and on return which rows end at this one.
    """
    truncated = np.empty(len(steps), dtype=np.bool_)
    num_done = 0
    for row in range(len(steps)):
        if done[row]:
            steps[row] = 0
            truncated[row] = False
        else:
            steps[row] += 1
            truncated[row] = steps[row] >= max_episode_steps
        done[row] = terminated[row] or truncated[row]
        num_done += done[row]
    return truncated, num_done
