"""The machinery shared by the classic domains and the helicopter: one batched dynamics,
two envs.

Each domain (Corridor World, Mountain Car, Acrobot, Helicopter Hover) is written once, as a
:class:`BatchedDynamics`: numpy functions over a batch of states, shape ``(n, d)``.
:class:`ClassicEnv` (a ``gymnasium.Env``) runs it on a batch of one and
:class:`ClassicVectorEnv` (a ``gymnasium.vector.VectorEnv``) on a batch of
``num_envs``, so the single env and every row of the vector env follow the same
equations by construction, and both draw from their generator in the same order:
the start state at a reset, then the transition noise of each step. With the same
seed, ``num_envs=1`` therefore reproduces the single env's trajectory exactly.

Speed. Each domain's transition is a loop over the rows compiled by numba (a runtime
dependency), and so are the vector env's episode clocks and the action checks of
:mod:`pb_envs.actions`: at the batch sizes the learners use (tens of rows) a numpy
operation costs about a microsecond of call overhead whatever it computes, so a step
written as numpy operations costs its number of operations, while one compiled call
does the whole step. For the same reason the rows a vector step does not simulate
(ended episodes) are skipped inside the transition's loop, not picked out with numpy.
Random draws stay numpy draws from the env's generator, made before the compiled
call, so the random stream is the one numpy code would draw. The kernels are compiled
at their first call and cached next to the module (numba's ``cache=True``), so only
the first process after an install or an edit compiles.

Start states. ``fixed_start=False`` (the default, the "paper" protocol of
``protocol.md``) draws a fresh start state at every reset. ``fixed_start=True`` (the
"authors" protocol: the authors' code drew one start state per run) draws one start
state at the first reset after seeding, and every later episode starts from it,
until ``reset(seed=...)`` is called again with a seed, which draws a new one. In the
vector env all rows share that one start state.

Actions. A dynamics declares its action space, ``Discrete`` or a floating ``Box`` (the
helicopter's), and whether it clips out-of-bound ``Box`` actions itself
(:attr:`BatchedDynamics.clips_actions`). Both envs check every action with
:mod:`pb_envs.actions` before anything changes and pass the dynamics the actions in the
space's dtype, so a float action reaches a continuous domain untruncated.

Scoring. Both envs' instance metadata carry the dynamics'
:attr:`BatchedDynamics.episode_scoring` as ``metadata["episode_scoring"]``
(:mod:`pb_core.scoring`): steps to goal for the three classic domains, hovering steps
for the helicopter. Each domain's env classes declare it in their class metadata too,
so that :func:`pb_envs.episode_scoring` reads it without building an env.

Info. A dynamics may report per-row facts of the states it reached
(:meth:`BatchedDynamics.infos`: the helicopter's hovering steps and crash cause); the
classic goal domains report none, so their ``info`` is ``{}``. The single env's
``info`` holds its row's values as Python scalars; the vector env's holds the arrays,
each ``key`` with its Gymnasium mask ``_key`` (which rows have a value), as
Gymnasium's own vector envs batch the infos of their sub-envs.
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numba
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from pb_core.scoring import STEPS_TO_GOAL, EpisodeScoring
from pb_envs.actions import check_action, validated_actions
from pb_envs.autoreset import checked_autoreset_mode, checked_reset_mask
from pb_envs.rendering import PygameCanvas, check_render_mode
from pb_envs.stepping import check_episode_running


class BatchedDynamics:
    """A domain written over a batch of states: what the two env classes run.

    Subclasses set the class attributes and implement :meth:`sample_starts`,
    :meth:`transition` and :meth:`draw`. States are float64 arrays of shape ``(n, d)``;
    actions are arrays of shape ``(n, *action_space.shape)`` in ``action_space.dtype``:
    int64 of shape ``(n,)`` for a ``Discrete`` space, floats of shape ``(n, k)`` for a
    ``Box``. :meth:`transition` is a thin call of a numba kernel that loops over the
    rows (see the module docstring).

    Attributes:
        action_space: ``Discrete``, or a ``Box`` of a floating dtype.
        clips_actions: for a ``Box`` space, whether :meth:`transition` clips actions
            outside the bounds into them itself (the helicopter does, as its original
            simulator did). If so, the envs accept any finite action of the space's
            shape and pass it on as given; if not (the default), an action outside the
            bounds is an error. A ``Discrete`` space ignores it.
        episode_scoring: how the domain's episodes are scored (:mod:`pb_core.scoring`),
            carried by both envs' ``metadata["episode_scoring"]``; by default
            :data:`~pb_core.scoring.STEPS_TO_GOAL`, the classic goal tasks' scoring.
    """

    observation_space: spaces.Box
    action_space: spaces.Discrete | spaces.Box
    clips_actions: ClassVar[bool] = False
    episode_scoring: ClassVar[EpisodeScoring] = STEPS_TO_GOAL
    screen_size: ClassVar[tuple[int, int]]

    def sample_starts(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """Draw ``n`` start states from the start distribution."""
        raise NotImplementedError

    def transition(
        self,
        states: np.ndarray,
        actions: np.ndarray,
        rng: np.random.Generator,
        skipped: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return ``(next_states, rewards, terminated)`` for a batch of transitions.

        ``skipped``, a bool array of shape ``(n,)`` (None: no row), marks the rows not
        to simulate: each keeps its state, with reward 0 and not terminated, and draws
        no random numbers. The other rows draw theirs in row order, exactly what a
        batch of only them would draw. The vector env skips the rows whose episode has
        ended (module docstring, "Speed").
        """
        raise NotImplementedError

    def observe(self, states: np.ndarray) -> np.ndarray:
        """The observations of a batch of states (a fresh array)."""
        return states.copy()

    def infos(
        self, states: np.ndarray, terminated: np.ndarray
    ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """The info of a batch of states the envs return, after a reset or a step.

        ``{key: (values, mask)}``: ``values`` an array of shape ``(n,)`` (an object array
        for strings), ``mask`` a bool array of shape ``(n,)`` saying which rows have a
        value. ``terminated`` is the step's (all False after a reset). By default, none.
        """
        return {}

    def draw(self, surface: Any, state: np.ndarray) -> None:
        """Paint one state on a pygame surface of size :attr:`screen_size`."""
        raise NotImplementedError


class ClassicEnv(gym.Env[np.ndarray, Any]):
    """A single env running a :class:`BatchedDynamics` on a batch of one state.

    Its instance's metadata is the class's plus the dynamics' ``"episode_scoring"``.

    A step after a termination is refused until ``reset`` (:mod:`pb_envs.stepping`); the
    truncation at the horizon is the registration's ``TimeLimit``, which this env does
    not see.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"]}

    def __init__(
        self,
        dynamics: BatchedDynamics,
        render_mode: str | None = None,
        fixed_start: bool = False,
    ):
        check_render_mode(render_mode, self.metadata["render_modes"])
        self.dynamics = dynamics
        self.metadata = {**self.metadata, "episode_scoring": dynamics.episode_scoring}
        self.observation_space = dynamics.observation_space
        self.action_space = dynamics.action_space
        self.render_mode = render_mode
        self.fixed_start = bool(fixed_start)
        self._state: np.ndarray | None = None
        self._over = False
        self._fixed_start_state: np.ndarray | None = None
        self._canvas: PygameCanvas | None = None

    @property
    def state(self) -> np.ndarray | None:
        """The current state, shape ``(d,)`` (None before the first reset).

        Assigning a state places the env in it with its episode running, even after a
        termination (tests and searches start from chosen states).
        """
        return self._state

    @state.setter
    def state(self, state: np.ndarray) -> None:
        self._state = state
        self._over = False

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
        states = self.state[None]
        info = row_info(self.dynamics.infos(states, np.zeros(1, dtype=np.bool_)))
        return self.dynamics.observe(states)[0], info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        check_episode_running(self._state is not None, self._over)
        action = check_action(action, self.action_space, self.dynamics.clips_actions)
        next_states, rewards, terminated = self.dynamics.transition(
            self._state[None], np.array([action], dtype=self.action_space.dtype), self.np_random
        )
        self._state = next_states[0]
        self._over = bool(terminated[0])
        if self.render_mode == "human":
            self.render()
        observation = self.dynamics.observe(next_states)[0]
        info = row_info(self.dynamics.infos(next_states, terminated))
        return observation, float(rewards[0]), bool(terminated[0]), False, info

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
    """A native numpy vector env over a :class:`BatchedDynamics`.

    Autoreset, ``autoreset_mode`` (a Gymnasium ``AutoresetMode`` or its string value):

    - ``NEXT_STEP`` (the default): a row whose episode ended (terminated, or truncated
      at ``max_episode_steps``) is reset by the next ``step``: that call ignores the
      row's action and returns the new start observation with reward 0 and both flags
      False, as Gymnasium's NEXT_STEP autoreset mode specifies.
    - ``DISABLED``: a row whose episode ended is frozen. Later steps ignore its action,
      do not simulate it and draw no random numbers for it; they return its last
      observation with reward 0 and both flags False, and its clock (``steps``) stays
      at the episode's length, until a masked reset restarts it. A sampler that runs a
      batch of episodes to their ends uses it, so that rows that ended early cost
      nothing.

    Resets. ``reset()`` restarts every row. ``reset(options={"reset_mask": mask})``,
    ``mask`` a bool numpy array of shape ``(num_envs,)`` with at least one True (in
    either mode), restarts exactly the masked rows, drawing their start states in row
    order (with ``fixed_start``, the fixed start), and returns every row's observation;
    with a ``seed`` too, the generator is reseeded first (and with ``fixed_start`` a new
    fixed start drawn, as in a full reset).

    The instance's metadata is the class's plus the chosen ``"autoreset_mode"`` and the
    dynamics' ``"episode_scoring"``.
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
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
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
        mode = checked_autoreset_mode(autoreset_mode)
        self.metadata = {
            **self.metadata,
            "autoreset_mode": mode,
            "episode_scoring": dynamics.episode_scoring,
        }
        self._freezes_ended_rows = mode == AutoresetMode.DISABLED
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
        # The rows whose episode has ended and not restarted yet: at the previous step
        # (NEXT_STEP), at any step since their reset (DISABLED).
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
        if options is not None and "reset_mask" in options:
            return self._reset_rows(checked_reset_mask(options["reset_mask"], self.num_envs), seed)
        super().reset(seed=seed)
        self.states = self._starts(self.num_envs, reseeded=seed is not None)
        self.steps = np.zeros(self.num_envs, dtype=np.int64)
        self.prev_done = np.zeros(self.num_envs, dtype=np.bool_)
        self._num_prev_done = 0
        return self.dynamics.observe(self.states), self._reset_info()

    def _reset_rows(
        self, mask: np.ndarray, seed: int | None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        if self.states is None:
            raise RuntimeError("call reset() without a reset_mask before a masked reset")
        super().reset(seed=seed)
        states = self.states.copy()
        states[mask] = self._starts(int(mask.sum()), reseeded=seed is not None)
        self.states = states
        self.steps[mask] = 0
        self.prev_done[mask] = False
        self._num_prev_done = int(self.prev_done.sum())
        return self.dynamics.observe(self.states), self._reset_info()

    def _reset_info(self) -> dict[str, Any]:
        return vector_info(self.dynamics.infos(self.states, np.zeros(self.num_envs, np.bool_)))

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if self.states is None:
            raise RuntimeError("call reset() before step()")
        actions = validated_actions(
            actions, self.single_action_space, self.num_envs, self.dynamics.clips_actions
        )
        ended = self.prev_done
        if self._num_prev_done:
            # The rows that ended are not simulated and draw no noise; the others draw
            # theirs in row order, then (NEXT_STEP) the ended rows draw their start
            # states: the single env's order (module docstring). Frozen rows (DISABLED)
            # keep their state.
            next_states, rewards, terminated = self.dynamics.transition(
                self.states, actions, self.np_random, skipped=ended
            )
            if not self._freezes_ended_rows:
                next_states[ended] = self._starts(self._num_prev_done, reseeded=False)
        else:
            next_states, rewards, terminated = self.dynamics.transition(
                self.states, actions, self.np_random
            )
        truncated, self._num_prev_done = advance_clocks(
            self.steps, self.prev_done, terminated, self.max_episode_steps,
            self._freezes_ended_rows,
        )
        self.states = next_states
        info = vector_info(self.dynamics.infos(next_states, terminated))
        return self.dynamics.observe(next_states), rewards, terminated, truncated, info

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


def row_info(infos: dict[str, tuple[np.ndarray, np.ndarray]]) -> dict[str, Any]:
    """The single env's info: the values of its one row as Python scalars (module docstring)."""
    return {key: values[:1].tolist()[0] for key, (values, mask) in infos.items() if mask[0]}


def vector_info(infos: dict[str, tuple[np.ndarray, np.ndarray]]) -> dict[str, Any]:
    """The vector env's info: each key's array and its mask ``_key`` (module docstring)."""
    info: dict[str, Any] = {}
    for key, (values, mask) in infos.items():
        info[key] = values
        info[f"_{key}"] = mask
    return info


@numba.njit(cache=True)
def advance_clocks(
    steps: np.ndarray,
    done: np.ndarray,
    terminated: np.ndarray,
    max_episode_steps: int,
    freeze_ended: bool,
) -> tuple[np.ndarray, int]:
    """The episode clocks of one vector step, in place; returns ``(truncated, number done)``.

    ``done`` holds on entry which rows had ended before this step and on return which
    rows have ended by its end. A row that had ended either restarts now (clock 0,
    never truncated: NEXT_STEP) or, with ``freeze_ended``, stays ended with its clock
    stopped and its flags False (DISABLED).
    """
    truncated = np.empty(len(steps), dtype=np.bool_)
    num_done = 0
    for row in range(len(steps)):
        if done[row]:
            truncated[row] = False
            if freeze_ended:
                num_done += 1
                continue
            steps[row] = 0
        else:
            steps[row] += 1
            truncated[row] = steps[row] >= max_episode_steps
        done[row] = terminated[row] or truncated[row]
        num_done += done[row]
    return truncated, num_done
