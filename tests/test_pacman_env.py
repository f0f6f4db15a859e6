"""PacMan-PB-v0: the Gymnasium env and its native vector env."""

import re

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pb_envs  # noqa: F401  (registers PacMan-PB-v0)
from pb_core.scoring import GAME_SCORE, scoring_of
from pb_envs.pacman.controllers import GreedyPillController
from pb_envs.pacman.env import PacManEnv, PacManVectorEnv
from pb_envs.pacman.maze import LEFT, NEUTRAL, RIGHT, TILE_MAP, maze
from pb_envs.pacman.observations import N_FEATURES
from pb_envs.pacman.state import LEVEL_TICKS


def rollout(env, seed, actions):
    """Observations, rewards, flags and infos of a run of ``actions`` (resetting on done)."""
    obs, info = env.reset(seed=seed)
    trace = [(obs, info["score"])]
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(int(action))
        trace.append(
            (obs, reward, terminated, truncated, info["score"], info["level_tick"],
             info["life_lost"])
        )
        if terminated or truncated:
            obs, info = env.reset()
            trace.append((obs, info["score"]))
    return trace


def assert_traces_equal(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert len(x) == len(y)
        np.testing.assert_array_equal(x[0], y[0])
        assert x[1:] == y[1:]


@pytest.mark.parametrize(
    "kwargs",
    [{}, {"obs_type": "grid"}, {"decision": "junction"}, {"ghosts": "uniform"}],
)
def test_gymnasium_check_env(kwargs):
    check_env(gym.make("PacMan-PB-v0", render_mode="rgb_array", **kwargs).unwrapped)


def test_registered_id():
    env = gym.make("PacMan-PB-v0")
    assert isinstance(env.unwrapped, PacManEnv)
    assert env.spec.max_episode_steps == LEVEL_TICKS
    assert env.action_space == gym.spaces.Discrete(5)
    assert env.observation_space.shape == (N_FEATURES,)
    assert "PacMan-PB-v0" in gym.registry
    vector = gym.make_vec("PacMan-PB-v0", num_envs=3)
    assert isinstance(vector, PacManVectorEnv) and vector.max_episode_steps == LEVEL_TICKS


def test_start_features_are_the_documented_distances():
    obs, info = PacManEnv().reset(seed=0)
    scale = maze().max_distance + 1
    up, right, down, left = obs[:20].reshape(4, 5)
    assert scale == 197
    np.testing.assert_array_equal(up, [0, 1, 1, 1, 1])  # illegal: everything 1
    np.testing.assert_array_equal(down, [0, 1, 1, 1, 1])
    # LEFT: nearest pill on tile (12, 23), 5 units beyond her neighbour (1 + 5 in all);
    # nearest power pill on tile (1, 27): 49 units along row 23 and 16 down, 1 + 65.
    np.testing.assert_allclose(left, [1, 6 / scale, 66 / scale, 1, 1], rtol=1e-6)
    np.testing.assert_allclose(right[:2], [1, 6 / scale], rtol=1e-6)
    assert obs[20] == 0  # nobody edible
    np.testing.assert_array_equal(obs[21:], [0, 0, 0, 1])  # heading LEFT
    assert info == {
        "score": 0,
        "lives": 3,
        "level_tick": 0,
        "pills_left": 224,
        "ticks": 0,
        "action_mask": info["action_mask"],
    }
    np.testing.assert_array_equal(info["action_mask"], [0, 1, 0, 1, 1])


def test_grid_planes():
    env = PacManEnv(obs_type="grid")
    obs, _ = env.reset(seed=0)
    assert obs.shape == (9, 31, 28) and obs.dtype == np.uint8
    walls = np.array([[ch == "#" for ch in row] for row in TILE_MAP])
    np.testing.assert_array_equal(obs[0], walls)
    assert obs[1].sum() == 220 and obs[2].sum() == 4
    assert obs[3].sum() == 1 and obs[3, 23, 14] == 1  # 2 units right of (13, 23)
    assert obs[4:].sum() == 0  # every ghost in the lair
    for _ in range(41):
        obs, *_ = env.step(NEUTRAL)
    assert obs[4].sum() == 1 and obs[5:].sum() == 0  # Blinky is out
    assert obs[1].sum() == 220 - env.unwrapped.game.score[0] // 10


def test_reward_is_the_score_change_and_info_tracks_the_game():
    env = PacManEnv()
    env.reset(seed=5)
    rng = np.random.default_rng(5)
    score = 0
    for _ in range(500):
        _, reward, terminated, truncated, info = env.step(int(rng.integers(5)))
        score += reward
        assert info["score"] == score
        assert info["pills_left"] == int(env.game.pills_left[0])
        assert info["level_tick"] == int(env.game.level_tick[0])
        assert info["lives"] == int(env.game.lives[0])
        if terminated or truncated:
            break
    assert score > 0


def test_truncated_at_4000_level_ticks():
    env = gym.make("PacMan-PB-v0", decision="junction")
    env.reset(seed=0)
    env.unwrapped.game.level_tick[0] = LEVEL_TICKS - 1
    _, _, terminated, truncated, info = env.step(LEFT)
    assert truncated and not terminated and info["level_tick"] == LEVEL_TICKS
    with pytest.raises(RuntimeError, match="reset"):
        env.unwrapped.step(LEFT)


def test_junction_decisions_run_to_the_next_junction():
    env = PacManEnv(decision="junction")
    env.reset(seed=2)
    m = maze()
    total_ticks, total_reward = 0, 0.0
    for action in [LEFT, RIGHT, NEUTRAL, 0, 2, 3, 1] * 10:
        _, reward, terminated, truncated, info = env.step(action)
        total_ticks += info["ticks"]
        total_reward += reward
        s = env.game
        at_decision = m.is_junction[s.pacman[0]] or s.pacman_dir[0] == NEUTRAL
        assert at_decision or terminated or truncated or s.pacman[0] == m.pacman_start
        if terminated or truncated:
            break
    assert total_ticks == info["level_tick"] > 70
    assert total_reward == info["score"]


@pytest.mark.slow
def test_replay_from_seed_and_actions_is_exact():
    actions = np.random.default_rng(0).integers(0, 5, size=3000)
    first = rollout(PacManEnv(), 11, actions)
    assert_traces_equal(first, rollout(PacManEnv(), 11, actions))
    other = rollout(PacManEnv(), 12, actions)
    assert sum(t[6] for t in first if len(t) > 2) >= 2, "the replay loses lives on the way"
    assert any(not np.array_equal(a[0], b[0]) for a, b in zip(first, other, strict=False)), (
        "another seed moves the ghosts differently"
    )


def test_a_replay_after_a_death_releases_blinky_39_ticks_after_the_death_tick():
    """Spec step 4: the lair timers count down on the death tick too, so a replay from
    (seed, actions) has Blinky on the exit node on level tick D + 39 after a death on
    level tick D (D + 40 would be the engine that skipped the countdown)."""
    env = PacManEnv()
    env.reset(seed=5)
    moves = np.random.default_rng(5).integers(0, 5, size=LEVEL_TICKS)
    lives, death_tick, released_tick = 3, None, None
    for move in moves:
        _, _, terminated, truncated, info = env.step(int(move))
        assert info["life_lost"] == (death_tick is None and info["lives"] < lives)
        if info["life_lost"]:
            death_tick = info["level_tick"]
        elif death_tick is not None and env.game.ghosts[0, 0] != maze().lair:
            released_tick = info["level_tick"]
            break
        assert not (terminated or truncated)
    assert death_tick is not None and released_tick == death_tick + 39
    assert env.game.ghosts[0, 0] == maze().ghost_exit


@pytest.mark.slow
@pytest.mark.parametrize("decision", ["tick", "junction"])
def test_vector_env_with_one_row_equals_the_single_env(decision):
    actions = np.random.default_rng(1).integers(0, 5, size=2500 if decision == "tick" else 400)
    single = rollout(PacManEnv(decision=decision), 4, actions)
    vector = PacManVectorEnv(1, decision=decision)
    obs, info = vector.reset(seed=4)
    trace = [(obs[0], int(info["score"][0]))]
    episodes = 0
    for action in actions:
        obs, reward, terminated, truncated, info = vector.step(np.array([action]))
        trace.append(
            (
                obs[0],
                float(reward[0]),
                bool(terminated[0]),
                bool(truncated[0]),
                int(info["score"][0]),
                int(info["level_tick"][0]),
                bool(info["life_lost"][0]),
            )
        )
        if terminated[0] or truncated[0]:
            episodes += 1
            obs, _, _, _, info = vector.step(np.array([0]))  # the NEXT_STEP reset
            trace.append((obs[0], int(info["score"][0])))
    assert episodes >= 1
    assert_traces_equal(single, trace)


def one_pill_from_clearing(rows: int, row: int) -> PacManVectorEnv:
    """A vector env reset with seed 0 whose ``row`` stands one node right of the top-left
    pill, the only pill left: moving LEFT clears the level."""
    m = maze()
    vector = PacManVectorEnv(rows)
    vector.reset(seed=0)
    vector.game.pills[row, :-1] = False
    vector.game.pills[row, 0] = True
    vector.game.pills_left[row] = 1
    vector.game.pacman[row] = m.neighbour[m.pill_nodes[0], RIGHT]
    return vector


def test_vector_env_next_step_autoreset():
    vector = one_pill_from_clearing(3, row=1)
    obs, reward, terminated, truncated, info = vector.step(np.array([LEFT, LEFT, LEFT]))
    assert terminated.tolist() == [False, True, False] and reward[1] == 10
    obs, reward, terminated, truncated, info = vector.step(np.array([RIGHT, RIGHT, RIGHT]))
    assert reward[1] == 0 and not terminated[1] and not truncated[1]
    assert info["pills_left"][1] == 224 and info["level_tick"][1] == 0
    assert info["ticks"].tolist() == [1, 0, 1]
    assert info["level_tick"][0] == 2 and info["_score"].all()
    np.testing.assert_array_equal(obs[1], PacManEnv().reset(seed=0)[0])
    _, _, terminated, _, info = vector.step(np.array([RIGHT, RIGHT, RIGHT]))
    assert not terminated.any() and info["level_tick"].tolist() == [3, 1, 3]


def test_vector_env_batches_many_games():
    vector = gym.make_vec("PacMan-PB-v0", num_envs=8, obs_type="grid")
    obs, _ = vector.reset(seed=0)
    assert obs.shape == (8, 9, 31, 28) and vector.observation_space.contains(obs)
    rng = np.random.default_rng(0)
    for _ in range(200):
        obs, *_ = vector.step(rng.integers(0, 5, size=8))
    assert vector.observation_space.contains(obs)
    assert len(set(vector.game.score.tolist())) > 1


def raises_exactly(message):
    return pytest.raises(ValueError, match=f"^{re.escape(message)}$")


def test_bad_input_is_a_clear_error_and_changes_nothing():
    env = PacManEnv()
    env.reset(seed=0)
    before = env.game.copy()
    for action in (7, -1, 1.5, "UP"):
        with raises_exactly(f"invalid action {action!r}: expected an element of Discrete(5)"):
            env.step(action)
    for name in before.FIELDS:
        np.testing.assert_array_equal(getattr(before, name), getattr(env.game, name))
    with raises_exactly("invalid obs_type 'pixels': expected one of 'features', 'grid'"):
        PacManEnv(obs_type="pixels")
    with raises_exactly("invalid decision 'corner': expected one of 'tick', 'junction'"):
        PacManEnv(decision="corner")
    with raises_exactly(
        "invalid ghosts 'smart': expected one of 'random', 'uniform' or a callable"
    ):
        PacManEnv(ghosts="smart")
    with raises_exactly(
        "invalid render_mode 'ascii': expected one of 'human', 'rgb_array' or None"
    ):
        PacManEnv(render_mode="ascii")
    vector = PacManVectorEnv(2)
    vector.reset(seed=0)
    with raises_exactly("invalid action 5 in row 1: expected an element of Discrete(5)"):
        vector.step(np.array([0, 5]))
    with raises_exactly("invalid num_envs 0: expected an int >= 1"):
        PacManVectorEnv(0)
    with pytest.raises(ValueError, match=r"^invalid obs_type 'rgb'"):
        gym.make_vec("PacMan-PB-v0", num_envs=2, obs_type="rgb")


def test_user_ghost_controller_hook():
    asked = []

    def always_up(state, deciding, uniforms):
        asked.append(deciding.copy())
        return np.zeros(deciding.shape, dtype=np.int64)

    env = PacManEnv(ghosts=always_up)
    env.reset(seed=0)
    for _ in range(45):
        env.step(NEUTRAL)
    # Blinky left the lair after 40 ticks and was asked on the exit node: UP is not
    # legal there, so he fell through to a random side; every later ask is a junction.
    assert asked and all(d[0, 0] and not d[0, 1:].any() for d in asked[:1])
    assert env.game.lair[0, 0] == 0


def test_game_over_and_level_cleared_end_the_episode():
    m = maze()
    env = gym.make("PacMan-PB-v0")
    env.reset(seed=0)
    s = env.unwrapped.game
    s.lives[0] = 1
    s.lair[0, 0], s.ghosts[0, 0], s.ghost_dirs[0, 0] = 0, m.neighbour[m.pacman_start, LEFT], RIGHT
    _, _, terminated, truncated, info = env.step(LEFT)
    assert terminated and not truncated and info["lives"] == 0
    env.reset()
    s = env.unwrapped.game
    s.pills[0, :-1] = False
    s.pills[0, 0] = True
    s.pills_left[0] = 1
    s.pacman[0] = m.neighbour[m.pill_nodes[0], RIGHT]
    _, reward, terminated, truncated, info = env.step(LEFT)
    assert terminated and not truncated and reward == 10 and info["pills_left"] == 0


def test_bad_user_ghost_moves_are_a_clear_error():
    env = PacManEnv(ghosts=lambda state, deciding, uniforms: np.full((1, 4), 7))
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"^invalid ghost moves \[\[7, 7, 7, 7\]\] from "):
        for _ in range(41):
            env.step(NEUTRAL)


def test_episodes_are_scored_by_the_game_score():
    assert scoring_of(gym.make("PacMan-PB-v0")) is GAME_SCORE
    assert scoring_of(gym.make_vec("PacMan-PB-v0", num_envs=2)) is GAME_SCORE
    assert GAME_SCORE.metric == "score" and GAME_SCORE.goal == "info"


def test_a_cleared_level_reaches_the_goal_and_a_game_over_does_not():
    """The greedy pill eater clears the level of seed 0 (1,240 steps, 2,400 points)."""
    env = gym.make("PacMan-PB-v0")
    greedy = GreedyPillController(env)
    obs, _ = env.reset(seed=0)
    reached = []
    terminated = truncated = False
    while not (terminated or truncated):
        obs, _, terminated, truncated, info = env.step(int(greedy.act(obs[None])[0]))
        reached.append(info["goal_reached"])
    assert terminated and not truncated and info["pills_left"] == 0 and info["score"] == 2400
    assert len(reached) == 1240 and reached[-1] is True and not any(reached[:-1])
    assert all(type(flag) is bool for flag in reached)
    m = maze()
    env.reset(seed=0)
    s = env.unwrapped.game
    s.lives[0] = 1
    s.lair[0, 0], s.ghosts[0, 0], s.ghost_dirs[0, 0] = 0, m.neighbour[m.pacman_start, LEFT], RIGHT
    _, _, terminated, truncated, info = env.step(LEFT)
    assert terminated and not truncated and info["lives"] == 0 and info["pills_left"] > 0
    assert info["goal_reached"] is False


def test_vector_goal_reached_marks_the_rows_that_cleared_the_level():
    """Eight greedy games of seed 1: row 0 ends in a game over, the others clear."""
    vector = gym.make_vec("PacMan-PB-v0", num_envs=8, autoreset_mode="Disabled")
    greedy = GreedyPillController(vector)
    obs, _ = vector.reset(seed=1)
    ended, reached = np.zeros(8, dtype=bool), np.zeros(8, dtype=bool)
    while not ended.all():
        obs, _, terminated, truncated, info = vector.step(greedy.act(obs))
        goal = info["goal_reached"]
        assert goal.dtype == np.bool_ and info["_goal_reached"].all()
        np.testing.assert_array_equal(goal, terminated & (info["pills_left"] == 0))
        reached |= goal
        ended |= terminated | truncated
    assert reached.tolist() == [False] + [True] * 7
    assert info["lives"][0] == 0 and info["pills_left"][0] > 0
    np.testing.assert_array_equal(GAME_SCORE.goal_reached(terminated, info), goal)


def test_vector_goal_reached_with_next_step_autoreset():
    vector = one_pill_from_clearing(3, row=1)
    *_, info = vector.step(np.array([LEFT, LEFT, LEFT]))
    assert info["goal_reached"].tolist() == [False, True, False]
    *_, info = vector.step(np.array([LEFT, LEFT, LEFT]))  # row 1 restarts: no goal
    assert info["goal_reached"].tolist() == [False, False, False]
