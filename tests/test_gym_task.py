"""task=gymnasium: any registered gymnasium environment, stepped in lockstep through its
vector API, each trial bitwise a plain loop over one ``gymnasium.make(id)`` seeded once;
bad declarations refused naming the key (docs/gymnasium.md)."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

from lsq import seeding
from lsq.engine import open_engine
from lsq.gym_task.config import GymTaskConfig, ObservationVariable
from lsq.gym_task.discretise import Discretiser, bin_of
from lsq.gym_task.engine import CONTINUE, LockstepEngine
from lsq.run import config as lsq_config
from lsq.td import learn
from lsq.validation import ConfigError

PENDULUM = {
    "id": "Pendulum-v1",
    "actions": [-2.0, 0.0, 2.0],
    "observation": {"0": {"bins": 4}, "1": {"bins": 4}, "2": {"bins": 5}},
    "reward_bounds": [-16.3, 0.0],
}


def cartpole(**changes) -> GymTaskConfig:
    """The worked example's task config (config/hydra/task/gym_cartpole.yaml)."""
    cfg = lsq_config.compose(["task=gym_cartpole", "agent=ls_q"])
    task = lsq_config.to_trial(cfg).task
    if not changes:
        return task
    fields = {k: getattr(task, k) for k in GymTaskConfig.__dataclass_fields__}
    return GymTaskConfig(**{**fields, **changes})


def policy(trial: int, rng: np.random.Generator, observation: np.ndarray) -> int:
    """Random actions for even trials, a balancing rule for odd ones (long episodes, some
    reaching the step limit)."""
    if trial % 2 == 0:
        return int(rng.integers(2))
    return int(observation[2] + 0.5 * observation[3] > 0)


def run_engine(task, seeds, episodes: int, rule):
    """Run the engine as the loop does (each trial resetting on its own); return per trial
    its episodes' (reset seed, observations, rewards, terminated, truncated, actions)."""
    n = len(seeds)
    initial_rngs = [seeding.stream(s, seeding.INITIAL) for s in seeds]
    action_rngs = [seeding.stream(s, seeding.TASK) for s in seeds]
    engine = LockstepEngine(task, n)
    domain = engine.domain
    records = [[] for _ in range(n)]
    done_episodes = np.zeros(n, dtype=np.int64)

    def start(mask):
        rows = np.flatnonzero(mask)
        reset_seeds = domain.draw_initial([initial_rngs[i] for i in rows])
        if mask.all():
            engine.reset(reset_seeds)
        else:
            engine.reset_trials(mask, reset_seeds)
        for i, seed in zip(rows, reset_seeds, strict=True):
            records[i].append(
                {"seed": int(seed), "obs": [engine.state[i].copy()], "rewards": [],
                 "terminated": [], "truncated": [], "actions": []}
            )  # fmt: skip

    with engine:
        start(np.ones(n, dtype=bool))
        while (done_episodes < episodes).any():
            actions = np.array([rule(i, action_rngs[i], engine.state[i]) for i in range(n)])
            outcome = engine.step(actions)
            ended = np.zeros(n, dtype=bool)
            for i in range(n):
                if done_episodes[i] >= episodes:
                    continue
                record = records[i][-1]
                record["actions"].append(int(actions[i]))
                record["obs"].append(engine.state[i].copy())
                record["rewards"].append(float(outcome.rewards[i]))
                record["terminated"].append(bool(engine.terminated[i]))
                record["truncated"].append(bool(engine.truncated[i]))
                if outcome.terminal[i] or engine.steps[i] == task.episode_steps:
                    done_episodes[i] += 1
                    ended[i] = done_episodes[i] < episodes
            if ended.any():
                start(ended)
    return records


def plain_loop(env_id: str, episodes: list[dict], action_values=None) -> list[dict]:
    """Replay one trial's episodes on one ``gymnasium.make(env_id)``: ``reset(seed=s)``
    before the first (s its recorded seed), ``reset()`` before each later one (recorded
    as CONTINUE), then its actions."""
    env = gymnasium.make(env_id)
    replayed = []
    for k, record in enumerate(episodes):
        if k == 0:
            assert record["seed"] >= 0
            obs, _ = env.reset(seed=record["seed"])
        else:
            assert record["seed"] == CONTINUE
            obs, _ = env.reset()
        out = {"obs": [obs], "rewards": [], "terminated": [], "truncated": []}
        for action in record["actions"]:
            act = action if action_values is None else action_values[action]
            obs, reward, terminated, truncated, _ = env.step(act)
            out["obs"].append(obs)
            out["rewards"].append(float(reward))
            out["terminated"].append(bool(terminated))
            out["truncated"].append(bool(truncated))
        replayed.append(out)
    env.close()
    return replayed


@pytest.mark.parametrize("seed", [3, 20130601])
def test_cartpole_trials_equal_a_plain_gymnasium_loop_bit_for_bit(seed):
    task = cartpole()
    seeds = seeding.trial_seeds(seed, 0, 4)
    records = run_engine(task, seeds, 3, policy)
    endings = set()
    for i, trial in enumerate(records):
        # the first reset's seed is the first draw of the trial's INITIAL stream
        first = seeding.stream(seeds[i], seeding.INITIAL).integers(2**63)
        assert trial[0]["seed"] == first
        for record, plain in zip(trial, plain_loop("CartPole-v1", trial), strict=True):
            assert np.array_equal(np.array(record["obs"]), np.array(plain["obs"]))
            for key in ("rewards", "terminated", "truncated"):
                assert record[key] == plain[key], key
            endings.add("terminated" if record["terminated"][-1] else "limit")
    assert endings == {"terminated", "limit"}  # both ways an episode ends were tested


def test_box_actions_pendulum_equal_a_plain_loop_bit_for_bit():
    task = GymTaskConfig(**PENDULUM, episode_steps=60)
    seeds = seeding.trial_seeds(5, 0, 3)
    records = run_engine(task, seeds, 3, lambda i, rng, obs: int(rng.integers(3)))
    for trial in records:
        for record, plain in zip(
            trial, plain_loop("Pendulum-v1", trial, task.action_values), strict=True
        ):
            assert np.array_equal(np.array(record["obs"]), np.array(plain["obs"]))
            assert record["rewards"] == plain["rewards"]


def test_draw_initial_seeds_each_trial_once_then_continues_its_stream():
    with LockstepEngine(cartpole(), 2) as engine:
        domain = engine.domain
        rngs = [seeding.stream(s, seeding.INITIAL) for s in seeding.trial_seeds(4, 0, 2)]
        first = domain.draw_initial(rngs)
        expected = [seeding.stream(s, seeding.INITIAL).integers(2**63)
                    for s in seeding.trial_seeds(4, 0, 2)]  # fmt: skip
        assert first.tolist() == expected and (first >= 0).all()
        assert domain.draw_initial(rngs[1:]).tolist() == [CONTINUE]
        # another trial's Generator (even of the same seed) is drawn from afresh
        again = seeding.stream(seeding.trial_seed(4, 1), seeding.INITIAL)
        assert domain.draw_initial([again]).tolist() == [expected[1]]
        # CONTINUE needs the trial's stream: a trial reset only for an evaluation has none
        engine.reset()
        engine.reset_trials(np.array([True, False]), np.array([7]))
        engine.reset_trials(np.array([True, False]), np.array([CONTINUE]))
        with pytest.raises(ValueError, match="trial 1 has no stream yet"):
            engine.reset_trials(np.array([False, True]), np.array([CONTINUE]))


def steps_to_end(engine, row: int) -> None:
    """Step the engine (action 0 for all) until trial ``row``'s episode has ended."""
    while not (engine.terminated[row] or engine.truncated[row]):
        engine.step(np.zeros(engine.n_trials, dtype=np.int64))


def test_an_evaluation_starts_from_its_seed_and_leaves_the_trials_stream_alone():
    task = cartpole(evaluation_seed=99)
    plain = gymnasium.make("CartPole-v1")
    starts = [plain.reset(seed=11)[0], plain.reset()[0], plain.reset()[0]]
    evaluation, _ = gymnasium.make("CartPole-v1").reset(seed=99)
    one, other = np.array([True, False]), np.array([False, True])
    with LockstepEngine(task, 2) as engine:
        engine.reset(np.array([11, 12]))
        own = engine.env.get_attr("np_random")[0]
        assert np.array_equal(engine.state[0], starts[0])
        steps_to_end(engine, 0)
        engine.reset_trials(one, np.array([CONTINUE]))
        assert np.array_equal(engine.state[0], starts[1])
        steps_to_end(engine, 0)
        engine.reset_trials(one, None)  # a greedy evaluation: its own seed and stream
        assert np.array_equal(engine.state[0], evaluation)
        assert engine.env.get_attr("np_random")[0] is not own
        engine.reset_trials(other, np.array([CONTINUE]))  # the other trial goes on alone
        steps_to_end(engine, 0)
        engine.reset_trials(one, np.array([CONTINUE]))  # back to the trial's own stream
        assert engine.env.get_attr("np_random")[0] is own
        assert np.array_equal(engine.state[0], starts[2])


def test_a_trial_does_not_depend_on_the_chunk():
    task = cartpole(greedy_evaluations=2)
    agent = lsq_config.to_trial(lsq_config.compose(["task=gym_cartpole", "agent=q_egreedy"])).agent
    task.episodes = 4
    seeds = seeding.trial_seeds(11, 0, 3)
    together = learn.run_chunk(task, agent, seeds, [0, 1, 2])
    alone = learn.run_chunk(task, agent, seeds[1:2], [1])
    mine = together[together["trial"] == 1].reset_index(drop=True)
    assert mine.equals(alone)


def test_reset_trials_resets_only_the_masked_rows_from_their_seeds():
    task = cartpole()
    with LockstepEngine(task, 3) as engine:
        engine.reset(np.array([1, 2, 3]))
        engine.step(np.array([0, 1, 0]))
        before = engine.state.copy()
        engine.reset_trials(np.array([False, True, False]), np.array([42]))
        fresh, _ = gymnasium.make("CartPole-v1").reset(seed=42)
        assert np.array_equal(engine.state[1], fresh)
        assert np.array_equal(engine.state[[0, 2]], before[[0, 2]])
        assert engine.steps.tolist() == [1, 0, 1]


def test_auto_takes_sync_for_cartpole_whose_native_env_autoresets():
    from gymnasium.vector import SyncVectorEnv

    # CartPoleVectorEnv autoresets on the next step only: auto takes SyncVectorEnv
    with LockstepEngine(cartpole(), 2) as engine:
        assert isinstance(engine.env, SyncVectorEnv)
    with pytest.raises(ConfigError, match="task.vectorization='vector_entry_point'"):
        LockstepEngine(GymTaskConfig(**PENDULUM, vectorization="vector_entry_point"), 2)


def by_hand(episodes: list[dict]) -> list[dict]:
    """Replay one trial's episodes on a CartPoleVectorEnv of one env stepped by hand: its
    state set to one single env's starts (seeded once, ``reset()`` after), its autoreset
    never armed."""
    from gymnasium.envs.classic_control.cartpole import CartPoleVectorEnv

    vector = CartPoleVectorEnv(num_envs=1)
    vector.reset(seed=0)
    single = gymnasium.make("CartPole-v1")
    replayed = []
    for k, record in enumerate(episodes):
        if k == 0:
            single.reset(seed=record["seed"])
        else:
            assert record["seed"] == CONTINUE
            single.reset()
        vector.state[:, 0] = single.unwrapped.state
        vector.steps[0] = 0
        out = {"obs": [vector.state.T.astype(np.float32)[0]], "rewards": [],
               "terminated": [], "truncated": []}  # fmt: skip
        for action in record["actions"]:
            vector.prev_done[...] = False
            obs, reward, terminated, truncated, _ = vector.step(np.array([action]))
            out["obs"].append(obs[0])
            out["rewards"].append(float(reward[0]))
            out["terminated"].append(bool(terminated[0]))
            out["truncated"].append(bool(truncated[0]))
        replayed.append(out)
    return replayed


def test_native_cartpole_stepped_by_hand_is_bitwise_the_vector_env_and_near_the_single():
    from gymnasium.envs.classic_control.cartpole import CartPoleEnv, CartPoleVectorEnv

    task = cartpole(vectorization="vector_entry_point")
    with LockstepEngine(task, 2) as engine:
        assert isinstance(engine.env.unwrapped, CartPoleVectorEnv)
    records = run_engine(task, seeding.trial_seeds(3, 0, 4), 3, policy)
    endings = set()
    for trial in records:
        for record, reference in zip(trial, by_hand(trial), strict=True):
            assert np.array_equal(np.array(record["obs"]), np.array(reference["obs"]))
            for key in ("rewards", "terminated", "truncated"):
                assert record[key] == reference[key], key
            endings.add("terminated" if record["terminated"][-1] else "limit")
    assert endings == {"terminated", "limit"}
    # each native step agrees with the single env's within 1e-12 from the same state
    # (numpy's sine on arrays need not be the C library's on scalars)
    rng = np.random.default_rng(0)
    states = rng.uniform(-0.2, 0.2, size=(4, 200))
    actions = rng.integers(2, size=200)
    vector = CartPoleVectorEnv(num_envs=200)
    vector.reset(seed=0)
    vector.state = states.copy()
    vector.step(actions)
    single = CartPoleEnv()
    single.reset(seed=0)
    for i in range(200):
        single.state = states[:, i].copy()
        single.step(int(actions[i]))
        assert np.allclose(single.state, vector.state[:, i], rtol=0, atol=1e-12)


def test_bsa_boxes_are_162_with_their_boundaries():
    task = cartpole()
    discretise = Discretiser(task)
    assert engine_states(task) == 162
    theta = task.variables[2]
    degrees = np.radians([-7, -6, -3, -1, -0.5, 0, 0.5, 1, 3, 6, 7])
    assert bin_of(theta, degrees).tolist() == [0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5]
    assert bin_of(task.variables[0], np.array([-1.0, -0.8, 0.0, 0.8, 2.0])).tolist() == [
        0, 1, 1, 2, 2,
    ]  # fmt: skip
    assert discretise(np.array([2.0, 1.0, 0.2, 1.0])) == 161
    assert discretise(np.array([-2.0, -1.0, -0.2, -1.0])) == 0


def test_the_discretiser_is_bin_of_bit_for_bit():
    """Its whole-array bins equal the per-variable definition (``bin_of``) on every value:
    on edges and bounds, outside them, infinities and NaN (edges); few edges, many
    (searched), uniform bins."""
    many = list(np.linspace(-1.0, 1.0, 40))
    task = GymTaskConfig(
        observation={"0": {"edges": [-0.5, 0.0, 0.5]}, "1": {"bins": 7, "low": -2.0, "high": 3.0},
                     "2": {"edges": many}, "3": {"bins": 3, "low": -1.0, "high": 1.0}},
        reward_bounds=[0.0, 1.0],
    )  # fmt: skip
    rng = np.random.default_rng(0)
    x = rng.uniform(-4, 4, size=(400, 4))
    x[:40] = rng.choice([-0.5, 0.0, 0.5, -2.0, 3.0, -1.0, 1.0, *many[:5]], size=(40, 4))
    x[40:45, [0, 2]] = [[np.inf, -np.inf], [np.nan, np.nan], [-np.inf, np.inf], [0, 0], [1, 1]]
    places = [7 * 41 * 3, 41 * 3, 3, 1]
    expected = sum(
        place * bin_of(v, x[:, v["index"]]) for v, place in zip(task.variables, places, strict=True)
    )
    assert np.array_equal(Discretiser(task)(x), expected)
    out = np.zeros(len(x), dtype=np.int64)
    assert Discretiser(task)(x, out=out) is out and np.array_equal(out, expected)


def engine_states(task) -> int:
    with open_engine(task, 1) as engine:
        return engine.n_states


def test_uniform_bins_take_finite_bounds_from_the_space_and_clip():
    task = GymTaskConfig(**PENDULUM)
    first = task.variables[0]
    assert (first["low"], first["high"], first["bins"]) == (-1.0, 1.0, 4)
    assert bin_of(first, np.array([-2.0, -1.0, -0.5, 0.0, 0.99, 1.0, 3.0])).tolist() == [
        0, 0, 1, 2, 3, 3, 3,
    ]  # fmt: skip


def test_rewards_outside_the_declared_bounds_are_refused_naming_the_key():
    task = GymTaskConfig(**{**PENDULUM, "reward_bounds": [-1e-6, 0.0]})
    with LockstepEngine(task, 1) as engine, pytest.raises(ConfigError, match="task.reward_bounds"):
        engine.reset(np.array([0]))
        for _ in range(5):
            engine.step(np.array([0]))


def test_an_observation_not_finite_or_huge_is_refused_naming_the_trial():
    from lsq.engine import MAX_ABS_STATE, SimulationDiverged

    with LockstepEngine(cartpole(), 3) as engine:
        engine.reset(np.array([1, 2, 3]))
        step = engine._stepper.step

        def returning(value, trial):
            def stepped(actions):
                observation, *rest = step(actions)
                observation = np.array(observation, dtype=np.float64)
                observation[trial] = value
                return observation, *rest

            return stepped

        # many large values, each below the limit: their sum of squares is not, no error
        engine._stepper.step = returning(0.9 * MAX_ABS_STATE, slice(None))
        engine.step(np.zeros(3, dtype=np.int64))
        for value in (np.nan, np.inf, 2 * MAX_ABS_STATE):
            engine.reset(np.array([1, 2, 3]))
            engine._stepper.step = returning(value, 1)
            with pytest.raises(SimulationDiverged, match="in trial 1 at control step 1"):
                engine.step(np.zeros(3, dtype=np.int64))


# task=gymnasium as a researcher writes it: an id, the state, the reward bounds
LINES = ["task=gymnasium", "agent=ls_q", "task.reward_bounds=[0.0,1.0]"]
STATE = "task.observation={0: {bins: 3}, 2: {bins: 6}}"


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ([STATE, "task.id=NoSuchEnv-v0"], "task.id='NoSuchEnv-v0' is not a registered"),
        (["task.id=Pendulum-v1", "task.observation={0: {bins: 3}}", "task.reward_bounds=[-17,0]"],
         "task.actions: the action space .* is continuous"),
        (["task.observation={speed: {bins: 3}}"], "task.observation.speed='speed' is not an"),
        (["task.observation={1: {bins: 3}}"], "task.observation.1.low: the observation space's"),
        (["task.observation={0: {bins: 1}}"], r"task.observation.0.bins=1 is out of range"),
        (["task.observation={0: {bins: 3, low: 1, high: -1}}"], "task.observation.0.low=1.0 must"),
        ([STATE, "task.reward_bounds=[1.0,0.0]"], "task.reward_bounds"),
        ([STATE, "task.success=goal"], "task.success"),
        ([STATE, "task.episode_steps=501"], "task.episode_steps=501"),
        ([], "task.observation is empty"),
    ],
)  # fmt: skip
def test_bad_declarations_are_refused_naming_the_key(overrides, message):
    cfg = lsq_config.compose([*LINES, *overrides])
    with pytest.raises(ConfigError, match=message):
        lsq_config.to_trial(cfg)


def test_the_one_line_task_composes():
    trial = lsq_config.to_trial(lsq_config.compose([*LINES, STATE]))
    assert trial.task.id == "CartPole-v1" and trial.task.episode_steps == 500
    assert [v["bins"] for v in trial.task.variables] == [3, 6]


@pytest.mark.parametrize(
    ("observation", "message"),
    [
        ({"1": {"bins": 3}}, r"task.observation.1.low: the observation space's bound is -inf"),
        ({"0": {"bins": 1}}, r"task.observation.0.bins=1 is out of range"),
        ({"0": {"bins": 3, "low": 1.0, "high": 1.0}}, r"task.observation.0.low=1.0 must be below"),
        ({"7": {"bins": 3}}, r"task.observation.7='7' is not an observation variable"),
        ({"2": {"edges": [0.1, 0.0]}}, r"task.observation.2.edges"),
        ({}, "task.observation is empty"),
    ],
)
def test_bad_observation_variables_are_refused_naming_them(observation, message):
    with pytest.raises(ConfigError, match=message):
        GymTaskConfig(observation=observation, reward_bounds=[0.0, 1.0])


def test_continuous_actions_without_values_and_bad_reward_bounds_are_refused():
    with pytest.raises(ConfigError, match="task.actions: the action space .* is continuous"):
        GymTaskConfig(**{**PENDULUM, "actions": None})
    with pytest.raises(ConfigError, match="task.actions is for a continuous"):
        GymTaskConfig(observation={"0": ObservationVariable(bins=2, low=-1, high=1)},
                      reward_bounds=[0, 1], actions=[0.0])  # fmt: skip
    for bounds in ([0.0, 0.0], [1.0, 0.0], None):
        with pytest.raises(ConfigError, match="task.reward_bounds"):
            GymTaskConfig(
                observation={"0": {"bins": 2, "low": -1, "high": 1}}, reward_bounds=bounds
            )


def test_the_task_yaml_lists_every_field_and_the_domain_is_registered():
    import yaml

    from lsq.engine import DOMAINS
    from lsq.run.config import AGENT_FAMILIES, CONFIG_DIR, SCHEMA_MODULES
    from lsq.run.trial import SIMULATORS

    listed = yaml.safe_load((CONFIG_DIR / "task" / "gymnasium.yaml").read_text())
    assert set(listed) - {"defaults"} == set(GymTaskConfig.__dataclass_fields__)
    assert DOMAINS["gymnasium"] == "lsq.gym_task.engine"
    assert "lsq.gym_task.config" in SCHEMA_MODULES
    assert AGENT_FAMILIES["gymnasium"] == SIMULATORS["gymnasium"].replace("learn", "config")
