"""The one episode runner: scheduling, both autoreset modes, and scoring by the env."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv

import pb_envs  # noqa: F401  (registers the env ids)
from agents.episodes import make_vector_env, run_episodes
from agents.reference import MountainCarVelocityPolicy
from pb_core.scoring import EpisodeScoring


class CountdownVectorEnv(VectorEnv):
    """Each row counts down from a start in 1..5 drawn at its reset, reward 1 per step, and
    terminates at 0; a start of 2 or 4 "reaches the goal" (reported in info)."""

    def __init__(self, num_envs: int, autoreset_mode: AutoresetMode):
        self.num_envs = num_envs
        self.metadata = {
            "autoreset_mode": autoreset_mode,
            "episode_scoring": EpisodeScoring("score", "info"),
        }
        self.max_episode_steps = 10
        self.single_observation_space = spaces.Box(0, 5, (1,), dtype=np.float64)
        self.single_action_space = spaces.Discrete(2)
        self.remaining = np.zeros(num_envs, dtype=np.int64)
        self.start = np.zeros(num_envs, dtype=np.int64)
        self.done = np.zeros(num_envs, dtype=np.bool_)
        self.stepped_rows = []

    def _restart(self, rows):
        self.start[rows] = self.np_random.integers(1, 6, size=rows.sum())
        self.remaining[rows] = self.start[rows]
        self.done[rows] = False

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        mask = (options or {}).get("reset_mask", np.ones(self.num_envs, dtype=np.bool_))
        self._restart(mask)
        return self.remaining[:, None].astype(np.float64), {}

    def step(self, actions):
        disabled = self.metadata["autoreset_mode"] == AutoresetMode.DISABLED
        moving = ~self.done
        rewards = np.where(moving, 1.0, 0.0)
        self.remaining[moving] -= 1
        terminated = moving & (self.remaining == 0)
        if not disabled and self.done.any():
            self._restart(self.done.copy())
            rewards[~moving] = 0.0
        self.stepped_rows.append(int(moving.sum()))
        self.done = terminated.copy()
        if disabled:
            self.done |= ~moving
        goal = terminated & (self.start % 2 == 0)
        observations = self.remaining[:, None].astype(np.float64)
        truncated = np.zeros(self.num_envs, dtype=np.bool_)
        return observations, rewards, terminated, truncated, {"goal_reached": goal}


def zeros(observations, rows):
    """Action 0 in every running row."""
    return np.zeros(len(observations), dtype=np.int64), None, None


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.DISABLED])
def test_every_episode_is_a_whole_countdown_in_episode_order(mode):
    env = CountdownVectorEnv(3, mode)
    seen = []

    def decide(observations, rows):
        seen.append(len(observations))
        return np.zeros(len(observations), dtype=np.int64), None, None

    trajectories = run_episodes(env, decide, 7, seed=4)
    assert len(trajectories) == 7
    for t in trajectories:
        start = int(t.states[0, 0])
        assert t.states[:, 0].tolist() == list(range(start, 0, -1))
        assert t.rewards.tolist() == [1.0] * start and t.length == start
        assert t.terminated and not t.truncated
        assert t.goal_reached == (start % 2 == 0)
        assert np.all(t.behaviour_probs == 1.0)
    # Row r runs episodes r, r + 3, r + 6: rows 0..2 each start with one episode.
    assert sum(seen) == sum(t.length for t in trajectories)


def test_a_disabled_env_is_stepped_only_while_some_row_runs():
    env = CountdownVectorEnv(4, AutoresetMode.DISABLED)
    trajectories = run_episodes(env, zeros, 4, seed=0)
    # No step beyond the longest episode, and finished rows are frozen in every step.
    assert len(env.stepped_rows) == max(t.length for t in trajectories)
    lengths = np.array([t.length for t in trajectories])
    assert env.stepped_rows == [int((lengths > k).sum()) for k in range(lengths.max())]


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.DISABLED])
def test_every_recorded_step_is_a_real_mountain_car_transition(mode):
    env = gym.make_vec("MountainCar-PB-v0", num_envs=3, autoreset_mode=mode)
    controller = MountainCarVelocityPolicy(env)
    trajectories = run_episodes(env, lambda o, rows: (controller.act(o), None, None), 8, seed=2)
    dynamics = env.unwrapped.dynamics
    for t in trajectories:
        assert t.goal_reached and t.terminated and t.length < 2000
        next_states, rewards, terminated = dynamics.transition(
            t.states, t.actions, np.random.default_rng(0)
        )
        assert np.array_equal(next_states[:-1], t.states[1:])
        assert np.array_equal(rewards, t.rewards)
        assert terminated[-1] and not terminated[:-1].any()
        assert t.headline == t.length


def test_both_autoreset_modes_start_from_the_same_first_resets():
    # The first episode of every row starts at the seeded reset in both modes; later
    # starts differ, since a NEXT_STEP env also restarts the rows it no longer needs.
    firsts = []
    for mode in (AutoresetMode.NEXT_STEP, AutoresetMode.DISABLED):
        env = gym.make_vec("MountainCar-PB-v0", num_envs=3, autoreset_mode=mode)
        act = MountainCarVelocityPolicy(env).act
        episodes = run_episodes(env, lambda o, rows, act=act: (act(o), None, None), 6, seed=2)
        firsts.append(episodes[:3])
    for a, b in zip(*firsts, strict=True):
        assert np.array_equal(a.states, b.states) and np.array_equal(a.actions, b.actions)


def test_the_learners_env_is_disabled_autoreset():
    env = make_vector_env("CorridorWorld-PB-v0", 5)
    assert env.metadata["autoreset_mode"] == AutoresetMode.DISABLED
    assert env.num_envs == 5


def test_the_factory_passes_the_env_keywords_and_the_bench_builds_its_envs_with_it():
    """make_vector_env builds the env with its constructor keywords, DISABLED, and the
    bench's training and evaluation envs are the same factory's (the same start states
    for the same seed)."""
    from pb_bench.running.envs import evaluation_env, training_env

    corridor = make_vector_env("CorridorWorld-PB-v0", 4, fixed_start=True)
    assert corridor.metadata["autoreset_mode"] == AutoresetMode.DISABLED
    assert corridor.unwrapped.fixed_start is True
    starts = corridor.reset(seed=5)[0]
    assert np.array_equal(starts, training_env("CorridorWorld-PB-v0", {}, "authors", 4).reset(
        seed=5)[0])
    assert np.all(starts == starts[0])
    assert np.array_equal(make_vector_env("CorridorWorld-PB-v0", 4).reset(seed=5)[0],
                          evaluation_env("CorridorWorld-PB-v0", {}, 4).reset(seed=5)[0])


def test_a_built_vector_env_takes_no_keywords_and_a_row_count_is_checked():
    env = make_vector_env("CorridorWorld-PB-v0", 2)
    assert make_vector_env(env, 2) is env
    with pytest.raises(ValueError, match=r"^invalid env keywords \['fixed_start'\] for an "
                                         "already built vector env"):
        make_vector_env(env, 2, fixed_start=True)
    with pytest.raises(ValueError, match=r"^invalid num_envs 0: expected an int >= 1$"):
        make_vector_env("CorridorWorld-PB-v0", 0)


@pytest.mark.parametrize(
    ("env", "message"),
    [
        ("Pong-v5", "unknown env id 'Pong-v5': expected a registered id"),
        (3, "invalid env 3: expected an env id or a gymnasium VectorEnv"),
    ],
)
def test_a_bad_env_is_a_clear_error(env, message):
    with pytest.raises(ValueError, match=message):
        make_vector_env(env, 2)


def test_a_bad_episode_count_is_a_clear_error():
    env = CountdownVectorEnv(2, AutoresetMode.DISABLED)
    with pytest.raises(ValueError, match=r"^invalid n_episodes 0: expected an int >= 1$"):
        run_episodes(env, zeros, 0)
