"""Bad input to the learners, each refused in one line before anything changes: non-finite
observations, env spaces a learner cannot represent, demonstrations of another env, and
edited learner files. And Gymnasium's own envs, whose spaces fit, are learned."""

from __future__ import annotations

import json
import re

import gymnasium as gym
import numpy as np
import pytest
from file_edits import REMOVE, with_edit
from gymnasium import spaces
from gymnasium.vector import AutoresetMode

import agents
import pb_envs  # noqa: F401  (registers the env ids)
from agents.episodes import make_vector_env, run_episodes
from pb_bench.commands.cli import main as pb_bench
from pb_core.scoring import RETURN
from pb_core.trajectory import Trajectory

CORRIDOR = "CorridorWorld-PB-v0"
HELICOPTER = "HelicopterHover-PB-v0"
LEARNERS = ("policyboost", "nppg", "reinforce", "sarsa", "lspi")


def one_line(error: pytest.ExceptionInfo) -> str:
    message = str(error.value)
    assert "\n" not in message, message
    return message


# ----- non-finite observations -------------------------------------------------------


@pytest.fixture(scope="module")
def corridor_learners():
    """Every learner after one iteration on Corridor World."""
    trained = {}
    for name in LEARNERS:
        learner = agents.make(name, n_trajectories=1 if name == "sarsa" else 3)
        learner.learn(CORRIDOR, 1, seed=0)
        trained[name] = learner
    return trained


@pytest.mark.parametrize("name", LEARNERS)
@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_a_non_finite_observation_is_refused(corridor_learners, name, value):
    learner = corridor_learners[name]
    observations = np.array([[1.0], [2.0], [value]])
    for call in (learner.act, lambda o: learner.act(o, deterministic=True),
                 learner.behaviour_probabilities):
        with pytest.raises(ValueError) as caught:
            call(observations)
        assert one_line(caught) == f"invalid observation {value} in row 2: expected finite numbers"


@pytest.mark.parametrize(
    ("observations", "shown"),
    [([["left"]], "[['left']]"), (np.array([[1 + 2j]]), "array([[1.+2.j]])"),
     ([[None]], "[[None]]"), ({"x": 1.0}, "{'x': 1.0}"), ([[1.0], [2.0, 3.0]], None)],
)
def test_an_observation_that_is_not_a_real_number_is_refused(
    corridor_learners, observations, shown
):
    with pytest.raises(ValueError) as caught:
        corridor_learners["policyboost"].act(observations)
    assert re.fullmatch(
        rf"invalid observations {re.escape(shown or repr(observations))}: expected an array "
        r"of real numbers of shape \(n, 1\)", one_line(caught),
    ), str(caught.value)


@pytest.mark.parametrize("name", LEARNERS)
def test_an_empty_batch_of_observations_is_refused(corridor_learners, name):
    with pytest.raises(ValueError) as caught:
        corridor_learners[name].act(np.zeros((0, 1)))
    assert one_line(caught) == "invalid observations of shape (0, 1): expected at least one"


def test_a_refused_observation_leaves_the_evaluation_stream_untouched():
    learner = agents.make("policyboost", n_trajectories=3, epsilon=0.5)
    learner.learn(CORRIDOR, 1, seed=4)
    twin = agents.make("policyboost", n_trajectories=3, epsilon=0.5)
    twin.learn(CORRIDOR, 1, seed=4)
    with pytest.raises(ValueError):
        learner.act(np.array([[np.nan]]))
    probe = np.linspace(0, 10, 50)[:, None]
    assert np.array_equal(learner.act(probe), twin.act(probe))


# ----- env spaces --------------------------------------------------------------------


class SpacesEnv(gym.Env):
    """An env of the given spaces that counts its resets: a learner that cannot represent
    its spaces must say so before it resets (samples) anything."""

    resets = 0

    def __init__(self, observation_space: spaces.Space, action_space: spaces.Space):
        self.observation_space = observation_space
        self.action_space = action_space

    def reset(self, *, seed=None, options=None):
        type(self).resets += 1
        super().reset(seed=seed)
        return self.observation_space.sample(), {}

    def step(self, action):
        reward = float(self.np_random.normal())  # rewards that differ: labels, trees
        return self.observation_space.sample(), reward, bool(self.np_random.random() < 0.3), \
            False, {}


def spaces_env(observation_space, action_space, rows):
    return gym.vector.SyncVectorEnv(
        [lambda: SpacesEnv(observation_space, action_space)] * rows
    )


BOX = spaces.Box(-1.0, 1.0, (2,))
OBSERVATION_SPACES = {
    "Dict": spaces.Dict({"position": BOX}),
    "Tuple": spaces.Tuple((spaces.Discrete(3), spaces.Discrete(2))),
    "Discrete": spaces.Discrete(16),
    "MultiDiscrete": spaces.MultiDiscrete([3, 3]),
    "MultiBinary": spaces.MultiBinary(4),
}
ACTION_SPACES = {
    "MultiDiscrete": spaces.MultiDiscrete([2, 2]),
    "Tuple": spaces.Tuple((spaces.Discrete(2), spaces.Discrete(2))),
    "Dict": spaces.Dict({"move": spaces.Discrete(2)}),
    "MultiBinary": spaces.MultiBinary(3),
    "Discrete from 1": spaces.Discrete(3, start=1),
    "unbounded Box": spaces.Box(-np.inf, np.inf, (4,)),
    "matrix Box": spaces.Box(-1.0, 1.0, (2, 2)),
}
EXPECTED_ACTIONS = {
    "policyboost": r"expected Discrete\(n\) from 0 or a bounded one-dimensional Box",
    "nppg": r"expected Discrete\(n\) from 0 or a bounded one-dimensional Box",
    "reinforce": r"expected Discrete\(n\) from 0 \(tabular REINFORCE\) or a bounded "
                 r"one-dimensional Box \(linear Gaussian REINFORCE\)",
    "sarsa": r"expected Discrete\(n\) from 0, or a Box with action_set",
    "lspi": r"expected Discrete\(n\) from 0",
}


def refused(name, env, pattern):
    """``learn`` on ``env`` raises one line matching ``pattern``, before any reset, and
    leaves the learner untrained."""
    SpacesEnv.resets = 0
    learner = agents.make(name, n_trajectories=env.num_envs)
    with pytest.raises(ValueError) as caught:
        learner.learn(env, 1, seed=0)
    assert re.fullmatch(pattern, one_line(caught)), str(caught.value)
    assert SpacesEnv.resets == 0
    assert learner.observation_shape is None
    return str(caught.value)


@pytest.mark.parametrize("name", LEARNERS)
@pytest.mark.parametrize("kind", OBSERVATION_SPACES)
def test_an_observation_space_that_is_not_a_box_is_refused(name, kind):
    space = OBSERVATION_SPACES[kind]
    env = spaces_env(space, spaces.Discrete(2), 1)
    refused(name, env, rf"invalid env observation space {re.escape(str(space))} for {name}: "
                       r"expected a Box \(an array of numbers\)")


@pytest.mark.parametrize("name", LEARNERS)
@pytest.mark.parametrize("kind", ACTION_SPACES)
def test_an_action_space_the_learner_cannot_represent_is_refused(name, kind):
    space = ACTION_SPACES[kind]
    expected = EXPECTED_ACTIONS[name]
    if name == "sarsa" and isinstance(space, spaces.Box):
        expected += r" \(pass action_set, a list of action vectors inside the box\)"
    env = spaces_env(BOX, space, 1)
    refused(name, env, rf"invalid env action space {re.escape(str(space))} for {name}: {expected}")


@pytest.mark.parametrize("name", ["reinforce", "sarsa", "lspi"])
def test_an_image_or_an_unbounded_observation_is_refused_by_the_grid_and_fourier_learners(
    name,
):
    image = spaces.Box(0, 255, (8, 8, 3), np.uint8)
    what = "its grid" if name == "reinforce" else "its Fourier basis"
    refused(name, spaces_env(image, spaces.Discrete(2), 1),
            rf"invalid env observation space {re.escape(str(image))} for {name}: expected a "
            rf"one-dimensional Box \({what} is over a vector of state variables\)")
    cartpole = gym.make("CartPole-v1").observation_space
    refused(name, make_vector_env("CartPole-v1", 1),
            rf"invalid env observation space {re.escape(str(cartpole))} for {name}: expected "
            rf"finite bounds, high > low \({what} spans them\)")


gym.register(
    "BadInput/Images-v0", entry_point=SpacesEnv, max_episode_steps=10,
    kwargs={"observation_space": spaces.Box(0, 255, (4, 4, 3), np.uint8),
            "action_space": spaces.Discrete(3)},
)


@pytest.mark.parametrize("name", ["policyboost", "nppg"])
def test_the_tree_learners_take_an_image_observation(name):
    learner = agents.make(name, n_trajectories=4)
    learner.learn("BadInput/Images-v0", 2, seed=0)
    assert learner.potential.n_trees >= 1
    assert learner.observation_shape == (4, 4, 3)
    images = np.random.default_rng(0).integers(0, 256, (5, 4, 4, 3))
    assert set(learner.act(images).tolist()) <= {0, 1, 2}


def test_gymnasiums_cartpole_runs_on_a_next_step_sync_vector_env_of_its_single_env():
    env = make_vector_env("CartPole-v1", 3)
    assert isinstance(env, gym.vector.SyncVectorEnv) and env.num_envs == 3
    assert env.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    episodes = run_episodes(env, lambda o, rows: (np.zeros(len(o), dtype=np.int64), None, None),
                            5, seed=0)
    # Pushing left only: CartPole falls within a few dozen steps, every episode.
    assert all(e.terminated and 5 <= e.length <= 60 for e in episodes)


@pytest.mark.parametrize(
    ("name", "env_id"),
    [("policyboost", "CartPole-v1"), ("nppg", "CartPole-v1"),
     ("reinforce", "MountainCar-v0"), ("sarsa", "MountainCar-v0"), ("lspi", "MountainCar-v0")],
)
def test_a_gymnasium_env_whose_spaces_fit_is_learned(name, env_id):
    learner = agents.make(name, n_trajectories=1 if name == "sarsa" else 3)
    history = learner.learn(env_id, 2, seed=0)
    assert [r.iteration for r in history] == [1, 2]
    assert history[0].metric == "return" and history[-1].env_steps > 0
    observations = gym.make(env_id).observation_space.sample()[None].repeat(4, axis=0)
    assert set(learner.act(observations).tolist()) <= set(range(gym.make(env_id).action_space.n))


@pytest.mark.parametrize("name", ["policyboost", "nppg", "reinforce", "sarsa"])
def test_a_gymnasium_env_with_bounded_box_actions_is_learned(name):
    params = {"n_trajectories": 2}
    if name == "sarsa":
        params = {"n_trajectories": 1, "order": 1, "action_set": [[-2.0], [0.0], [2.0]]}
    learner = agents.make(name, **params)
    history = learner.learn("Pendulum-v1", 1, seed=0)
    assert history[0].env_steps == params["n_trajectories"] * 200  # Pendulum's time limit
    actions = learner.act(np.zeros((3, 3)))
    assert actions.shape == (3, 1) and np.all(np.abs(actions) <= 2.0)


@pytest.mark.slow
def test_policyboost_balances_cartpole_longer_within_a_few_iterations():
    history = agents.make("policyboost").learn("CartPole-v1", 8, seed=0)
    # Random play keeps the pole up about 22 steps; eight iterations more than double that.
    assert history[0].mean_steps < 30
    assert history[-1].mean_steps > 2 * history[0].mean_steps


# ----- demonstrations ----------------------------------------------------------------


class CountingResets(gym.vector.VectorWrapper):
    """A vector env that counts its resets."""

    def __init__(self, env):
        super().__init__(env)
        self.resets = 0

    def reset(self, **kwargs):
        self.resets += 1
        return super().reset(**kwargs)


@pytest.fixture(scope="module")
def corridor_demonstrations():
    env = make_vector_env(CORRIDOR, 2)
    return run_episodes(
        env, lambda o, rows: (np.zeros(len(o), dtype=np.int64), None, None), 2, seed=0
    )


def edited(trajectory: Trajectory, **fields) -> Trajectory:
    values = {name: getattr(trajectory, name) for name in trajectory.__dataclass_fields__}
    return Trajectory(**{**values, **fields})


def demonstrations_refused(demonstrations, env_id, pattern):
    env = CountingResets(make_vector_env(env_id, 2))
    learner = agents.make("policyboost", n_trajectories=2, demonstrations=demonstrations)
    with pytest.raises(ValueError) as caught:
        learner.learn(env, 1, seed=0)
    assert re.fullmatch(pattern, one_line(caught)), str(caught.value)
    assert env.resets == 0 and learner.observation_shape is None


def test_corridor_demonstrations_are_refused_by_a_mountain_car_learner(
    corridor_demonstrations,
):
    length = corridor_demonstrations[0].length
    demonstrations_refused(
        corridor_demonstrations, "MountainCar-PB-v0",
        rf"invalid demonstrations\[0\]: states of shape \({length}, 1\): expected "
        rf"\({length}, 2\), observations of the env's Box\(\[-1.2  -0.07\], \[0.6  0.07\], "
        r"\(2,\), float64\)",
    )


@pytest.mark.parametrize(
    ("change", "pattern"),
    [
        (lambda t: {"actions": np.where(np.arange(t.length) == 3, 2, t.actions)},
         r"invalid demonstrations\[1\]: action 2 at step 3 is not in the env's Discrete\(2\)"),
        (lambda t: {"actions": t.actions.astype(np.float64) + 0.5},
         r"invalid demonstrations\[1\]: actions of dtype float64: expected integers, "
         r"actions of the env's Discrete\(2\)"),
        (lambda t: {"actions": t.actions[:, None]},
         r"invalid demonstrations\[1\]: actions of shape \(\d+, 1\): expected \(\d+,\), "
         r"actions of the env's Discrete\(2\)"),
        (lambda t: {"states": np.where(np.arange(t.length)[:, None] == 2, np.nan, t.states)},
         r"invalid demonstrations\[1\]: state nan at step 2: expected finite numbers"),
        (lambda t: {"states": t.states.astype(str)},
         r"invalid demonstrations\[1\]: states of dtype <U\d+: expected numbers"),
        (lambda t: {"rewards": np.where(np.arange(t.length) == 4, np.inf, t.rewards)},
         r"invalid demonstrations\[1\]: reward inf at step 4: expected finite numbers"),
        (lambda t: {"rewards": t.rewards[:-1]},
         r"invalid demonstrations\[1\]: rewards of shape \(\d+,\): expected \(\d+,\), one "
         r"per action"),
        (lambda t: {"behaviour_probs": t.behaviour_probs[:-1]},
         r"invalid demonstrations\[1\]: behaviour_probs of shape \(\d+,\): expected \(\d+,\), "
         r"one per action"),
        (lambda t: {"horizon": 50},
         r"invalid demonstrations\[1\]: horizon 50: expected 200, the env's"),
        (lambda t: {"scoring": RETURN},
         r"invalid demonstrations\[1\]: scored by EpisodeScoring\(metric='return', "
         r"goal='none'\): expected the env's EpisodeScoring\(metric='steps_to_goal', "
         r"goal='terminated'\)"),
        (lambda t: {"actions": t.actions[:0], "states": t.states[:0], "rewards": t.rewards[:0],
                    "behaviour_probs": t.behaviour_probs[:0]},
         r"invalid demonstrations\[1\]: an episode of 0 steps: expected at least 1"),
    ],
)
def test_a_demonstration_that_does_not_fit_the_env_is_refused(
    corridor_demonstrations, change, pattern
):
    first, second = corridor_demonstrations
    demonstrations_refused([first, edited(second, **change(second))], CORRIDOR, pattern)


@pytest.mark.parametrize(
    ("value", "message"),
    [("corridor", "invalid demonstrations of type Trajectory: expected a list of "
                  "pb_core.trajectory.Trajectory"),
     ("abc", "invalid demonstrations of type str: expected a list of "
             "pb_core.trajectory.Trajectory"),
     ([1], "invalid demonstrations[0] of type int: expected a pb_core.trajectory.Trajectory")],
)
def test_demonstrations_that_are_not_a_list_of_trajectories_are_refused(
    corridor_demonstrations, value, message
):
    if value == "corridor":
        value = corridor_demonstrations[0]
    with pytest.raises(ValueError) as caught:
        agents.make("policyboost", demonstrations=value)
    assert one_line(caught) == message


def test_continuous_demonstrations_must_be_actions_in_the_box():
    env = make_vector_env(HELICOPTER, 1)
    rng = np.random.default_rng(0)
    (demonstration,) = run_episodes(
        env, lambda o, rows: (rng.uniform(-1, 1, (len(o), 4)), None, None), 1, seed=0
    )
    actions = demonstration.actions.copy()
    actions[1, 2] = 1.5
    demonstrations_refused(
        [edited(demonstration, actions=actions)], HELICOPTER,
        r"invalid demonstrations\[0\]: action \[.*1\.5.*\] at step 1 is not in the env's "
        r"Box\(-1.0, 1.0, \(4,\), float64\)",
    )
    learner = agents.make("policyboost", n_trajectories=2, demonstrations=[demonstration])
    assert len(learner.learn(HELICOPTER, 1, seed=0)) == 1
# ----- learner files -----------------------------------------------------------------


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """One saved file of every kind of learner state: name → (path, document)."""
    folder = tmp_path_factory.mktemp("learners")
    runs = {
        "policyboost": ("policyboost", {"n_trajectories": 3}, CORRIDOR),
        "policyboost-continuous": ("policyboost", {"n_trajectories": 2}, HELICOPTER),
        "nppg": ("nppg", {"n_trajectories": 3}, CORRIDOR),
        "reinforce": ("reinforce", {"n_trajectories": 3}, CORRIDOR),
        "reinforce-continuous": ("reinforce", {"n_trajectories": 2}, HELICOPTER),
        "sarsa": ("sarsa", {"n_trajectories": 1}, CORRIDOR),
        "lspi": ("lspi", {"n_trajectories": 3}, CORRIDOR),
    }
    files = {}
    for kind, (name, params, env_id) in runs.items():
        learner = agents.make(name, **params)
        learner.learn(env_id, 2, seed=0)
        path = folder / f"{kind}.json"
        learner.save(path)
        files[kind] = json.loads(path.read_text())
    return files


COMMON_EDITS = [
    ("format_version", REMOVE), ("format_version", 3), ("format_version", "2"),
    ("learner", REMOVE), ("learner", 7),
    ("params", REMOVE), ("params", [1]),
    ("observation_shape", REMOVE), ("observation_shape", [0]), ("observation_shape", "1"),
    ("observation_shape", [1.5]), ("observation_shape", [True]), ("observation_shape", [3]),
    ("state", REMOVE), ("state", []),
]
TREE_DISCRETE_EDITS = [
    ("state.n_actions", REMOVE), ("state.n_actions", 7), ("state.n_actions", 1),
    ("state.n_actions", 0), ("state.n_actions", "2"), ("state.n_actions", 2.0),
    ("state.n_actions", True),
    ("state.action_columns", [[0], [0]]),
    ("state.model", REMOVE), ("state.model", 5), ("state.model", "not a model"),
    ("state.model", lambda m: m.replace("max_feature_idx=1", "max_feature_idx=2")),
    ("state.model", lambda m: m.replace("-1:0:1", "-1:0:1:2")),
    ("state.model", lambda m: re.sub(r"leaf_value=\S+", "leaf_value=nan", m, count=1)),
]
EDITS = {
    "policyboost": [
        *COMMON_EDITS, *TREE_DISCRETE_EDITS,
        ("params.epsilon", 2.0), ("params.epsilon", REMOVE), ("params.depth", 3),
        ("params.action_features", "env"),
    ],
    "nppg": [*TREE_DISCRETE_EDITS, ("params.stationary_rate", 0.0)],
    "policyboost-continuous": [
        ("state.action_low", REMOVE), ("state.action_low", [-1.0] * 3),
        ("state.action_low", [None] * 4), ("state.action_low", "low"),
        ("state.action_high", [-2.0] * 4), ("state.action_high", [float("nan")] * 4),
        ("state.models", REMOVE), ("state.models", lambda m: m[:3]), ("state.models", [5] * 4),
        ("state.models", lambda m: [t.replace("max_feature_idx=11", "max_feature_idx=12")
                                    for t in m]),
        ("state.n_actions", 2), ("observation_shape", [11]),
    ],
    "reinforce": [
        *COMMON_EDITS,
        ("state.low", REMOVE), ("state.low", [0.0, 0.0]), ("state.low", [float("inf")]),
        ("state.high", lambda h: [-5.0]), ("state.high", ["x"]),
        ("state.preferences", REMOVE), ("state.preferences", lambda p: p[:-1]),
        ("state.preferences", lambda p: [[*row[:1], float("nan")] for row in p]),
        ("params.bins", 11), ("params.bins", 0),
    ],
    "reinforce-continuous": [
        ("state.weights", REMOVE), ("state.weights", lambda w: [row[:-1] for row in w]),
        ("state.weights", lambda w: [[float("inf")] * len(row) for row in w]),
        ("state.action_low", lambda low: low[:2]), ("state.action_high", "high"),
    ],
    "sarsa": [
        *COMMON_EDITS,
        ("state.alpha", REMOVE), ("state.alpha", -1.0), ("state.alpha", 2.0),
        ("state.alpha", float("nan")), ("state.alpha", "1"), ("state.alpha", 10**30),
        ("state.q", REMOVE), ("state.q", 3),
        ("state.q.order", REMOVE), ("state.q.order", 2), ("state.q.order", -1),
        ("state.q.low", [0.0, 0.0]), ("state.q.high", lambda h: [-2.0]),
        ("state.q.weights", REMOVE), ("state.q.weights", lambda w: [row[:-1] for row in w]),
        ("state.q.weights", lambda w: [[float("nan")] * len(row) for row in w]),
        ("state.q.unknown", 1), ("params.action_set", [[0.0], [1.0], [2.0]]),
    ],
    "lspi": [
        ("state.policy_iterations", REMOVE), ("state.policy_iterations", [0]),
        ("state.policy_iterations", [11]), ("state.policy_iterations", "3"),
        ("state.q.weights", lambda w: [row[:-1] for row in w]), ("state.q.order", 4),
    ],
}
CASES = [(kind, field, value) for kind, edits in EDITS.items() for field, value in edits]


def case_id(case):
    kind, field, value = case
    shown = "removed" if value is REMOVE else "edited" if callable(value) else repr(value)
    return f"{kind}:{field}={shown}"[:80]


@pytest.mark.parametrize("case", CASES, ids=[case_id(c) for c in CASES])
def test_an_edited_learner_file_is_refused_in_one_line_naming_the_file_and_the_field(
    saved, tmp_path, case
):
    kind, field, value = case
    path = tmp_path / f"{kind}.json"
    path.write_text(json.dumps(with_edit(saved[kind], field, value)))
    with pytest.raises(ValueError) as caught:
        agents.load(path)
    message = one_line(caught)
    prefix = f"invalid learner file {str(path)!r}: "
    assert message.startswith(prefix), message
    detail = message[len(prefix):]
    if field.startswith("params."):
        # The constructor checks the hyperparameters: "params: invalid epsilon 2.0: ...".
        assert "params" in detail and field.split(".")[1] in detail, message
    else:
        assert f"{field} " in detail or f"{field}:" in detail, message
    assert len(message) < 400, message


@pytest.mark.parametrize("kind", list(EDITS))
def test_an_unedited_learner_file_loads(saved, tmp_path, kind):
    path = tmp_path / f"{kind}.json"
    path.write_text(json.dumps(saved[kind]))
    assert agents.load(path).observation_shape == tuple(saved[kind]["observation_shape"])


def test_a_tree_learner_file_from_before_action_features_loads(saved, tmp_path):
    """Files written before action features had no action_columns (the committed
    leaderboard's Corridor World policies): None, the plain rows."""
    path = tmp_path / "older.json"
    path.write_text(json.dumps(with_edit(saved["policyboost"], "state.action_columns", REMOVE)))
    probe = np.linspace(-1, 11, 25)[:, None]
    current = tmp_path / "current.json"
    current.write_text(json.dumps(saved["policyboost"]))
    assert np.array_equal(agents.load(path).behaviour_probabilities(probe),
                          agents.load(current).behaviour_probabilities(probe))


def test_the_n_actions_of_a_policyboost_file_must_be_its_models(saved, tmp_path):
    path = tmp_path / "seven.json"
    path.write_text(json.dumps(with_edit(saved["policyboost"], "state.n_actions", 7)))
    with pytest.raises(ValueError) as caught:
        agents.load(path)
    assert one_line(caught) == (
        f"invalid learner file {str(path)!r}: state.n_actions 7: expected 2, the actions "
        "its state.model was fitted over (its action feature's categories 0..1)"
    )


def test_evaluating_a_learner_file_without_its_model_is_one_line(saved, tmp_path, capsys):
    path = tmp_path / "no-model.json"
    path.write_text(json.dumps(with_edit(saved["policyboost"], "state.model", REMOVE)))
    assert pb_bench(["evaluate", CORRIDOR, "--agent", str(path), "--episodes", "2"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err, err
    assert f"invalid learner file {str(path)!r}: state.model is missing" in err
