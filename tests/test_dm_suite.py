"""task=dm_suite: any dm_control suite task, one suite environment per trial, each episode
bitwise ``suite.load(domain, task, task_kwargs={"random": seed})`` reset and given the same
actions; bad declarations refused naming the key (docs/dm_suite.md)."""

from __future__ import annotations

import numpy as np
import pytest
from dm_control import suite
from dm_control.suite import pendulum

from lsq import seeding
from lsq.dm_suite import config as suite_config
from lsq.dm_suite.config import DmSuiteTaskConfig
from lsq.dm_suite.discretise import Discretiser, bin_of, n_states
from lsq.dm_suite.engine import LockstepEngine
from lsq.run import config as lsq_config
from lsq.run.plan import Plan
from lsq.td import learn
from lsq.validation import ConfigError

WALKER = {
    "domain": "walker",
    "task": "walk",
    "actions": [[0.0] * 6, [1.0, -1.0, 0.5, -0.5, 1.0, -1.0], [-0.3] * 6],
    "observation": [
        {"key": "height", "bins": 4, "low": 0.0, "high": 1.5},  # a scalar observation
        {"key": "orientations", "index": 3, "bins": 5, "low": -1.0, "high": 1.0},
    ],
    "episode_steps": 30,
}


def pendulum_task(**changes) -> DmSuiteTaskConfig:
    """The worked example's task config (config/hydra/task/dm_pendulum.yaml)."""
    task = lsq_config.to_trial(lsq_config.compose(["task=dm_pendulum", "agent=ls_q"])).task
    if not changes:
        return task
    fields = {k: getattr(task, k) for k in DmSuiteTaskConfig.__dataclass_fields__}
    return DmSuiteTaskConfig(**{**fields, **changes})


def snapshot(env) -> np.ndarray:
    """Return an environment's physics state with its time: (time, qpos, qvel, act)."""
    return np.concatenate([[env.physics.data.time], env.physics.get_state()])


def run_engine(task, seeds, episodes: int, length):
    """Run the engine as the loop does, each trial resetting on its own when its episode
    ends (after ``length(trial, episode)`` steps, or the suite's LAST); return per trial its
    episodes' (reset seed, physics states, components, rewards, LAST flags, terminal
    flags, discrete states, actions)."""
    n = len(seeds)
    initial_rngs = [seeding.stream(s, seeding.INITIAL) for s in seeds]
    action_rngs = [seeding.stream(s, seeding.TASK) for s in seeds]
    engine = LockstepEngine(task, n)
    records = [[] for _ in range(n)]
    done = np.zeros(n, dtype=np.int64)

    def start(mask):
        rows = np.flatnonzero(mask)
        reset_seeds = engine.domain.draw_initial([initial_rngs[i] for i in rows])
        if mask.all():
            engine.reset(reset_seeds)
        else:
            engine.reset_trials(mask, reset_seeds)
        for i, seed in zip(rows, reset_seeds, strict=True):
            records[i].append(
                {"seed": int(seed), "physics": [snapshot(engine.envs[i])],
                 "values": [engine.values[i].copy()], "states": [int(engine.outcome.states[i])],
                 "rewards": [], "last": [], "terminal": [], "actions": []}
            )  # fmt: skip

    with engine:
        start(np.ones(n, dtype=bool))
        while (done < episodes).any():
            actions = np.array([rng.integers(engine.n_actions) for rng in action_rngs])
            outcome = engine.step(actions)
            ended = np.zeros(n, dtype=bool)
            for i in range(n):
                if done[i] >= episodes:
                    continue
                record = records[i][-1]
                record["actions"].append(int(actions[i]))
                record["physics"].append(snapshot(engine.envs[i]))
                record["values"].append(engine.values[i].copy())
                record["states"].append(int(outcome.states[i]))
                record["rewards"].append(float(outcome.rewards[i]))
                record["last"].append(bool(engine.last[i]))
                terminal = outcome.terminal
                record["terminal"].append(False if terminal is None else bool(terminal[i]))
                if engine.last[i] or engine.steps[i] == length(i, len(records[i]) - 1):
                    done[i] += 1
                    ended[i] = done[i] < episodes
            if ended.any():
                start(ended)
    return records


def replay(task, record: dict) -> dict:
    """Replay one episode on a fresh ``suite.load(domain, task, task_kwargs={"random":
    seed})``: reset, then its actions' declared values."""
    env = suite.load(task.domain, task.task, task_kwargs={"random": record["seed"]})
    timestep = env.reset()
    out = {"physics": [snapshot(env)], "observations": [timestep.observation], "rewards": [],
           "last": []}  # fmt: skip
    for action in record["actions"]:
        timestep = env.step(task.action_values[action])
        out["physics"].append(snapshot(env))
        out["observations"].append(timestep.observation)
        out["rewards"].append(timestep.reward)
        out["last"].append(timestep.last())
    env.close()
    return out


def assert_equal_to_the_suite(task, records) -> None:
    """Every recorded episode equals its replay on the suite: physics states and the
    declared components bitwise, rewards and LAST flags equal, the discrete states the
    components' bins."""
    for trial in records:
        for record in trial:
            plain = replay(task, record)
            assert np.array_equal(np.array(record["physics"]), np.array(plain["physics"]))
            components = [
                [np.asarray(obs[c["key"]])[c["index"]] for c in task.components]
                for obs in plain["observations"]
            ]
            assert np.array_equal(np.array(record["values"]), np.array(components))
            assert record["rewards"] == plain["rewards"]
            assert record["last"] == plain["last"]
            states = Discretiser(task)(np.array(components))
            assert record["states"] == states.tolist()


@pytest.mark.parametrize("seed", [3, 20130701])
def test_pendulum_trials_equal_the_suite_bit_for_bit(seed):
    task = pendulum_task()
    assert task.episode_steps == 1000  # the suite's 20 s of 0.02-s steps

    # trial 0 runs to the suite's time limit (its LAST), the others end earlier, each at
    # lengths of its own, so the trials reset on their own (reset_trials of a subset)
    def length(trial, episode):
        return 1000 if trial == 0 else 40 + 97 * trial + 31 * episode

    records = run_engine(task, seeding.trial_seeds(seed, 0, 4), 2, length)
    assert_equal_to_the_suite(task, records)
    assert all(len(r["actions"]) == 1000 and r["last"][-1] for r in records[0])
    assert not any(r["last"][-1] for trial in records[1:] for r in trial)
    seeds = [r["seed"] for trial in records for r in trial]
    assert len(set(seeds)) == len(seeds)  # every episode from a seed of its own


def test_vector_actions_and_a_scalar_observation_walker_equal_the_suite():
    task = DmSuiteTaskConfig(**WALKER)
    assert task.components[0]["index"] == ()  # height is a scalar observation
    records = run_engine(task, seeding.trial_seeds(5, 0, 2), 2, lambda i, e: 30 - 7 * i)
    assert_equal_to_the_suite(task, records)


@pytest.fixture
def terminating_pendulum(monkeypatch):
    """The pendulum with a termination of its own (the episode ends once the pole is
    within 60 degrees of upright), for the engine and the reference alike."""

    def get_termination(self, physics):
        return 0.0 if physics.pole_vertical() > 0.5 else None

    monkeypatch.setattr(pendulum.SwingUp, "get_termination", get_termination)
    suite_config._spec.cache_clear()
    yield
    suite_config._spec.cache_clear()


def test_a_task_that_terminates_ends_its_episodes_there_as_the_suite(terminating_pendulum):
    task = pendulum_task(episode_steps=300)
    records = run_engine(task, seeding.trial_seeds(2, 0, 4), 3, lambda i, e: 300)
    assert_equal_to_the_suite(task, records)
    episodes = [r for trial in records for r in trial]
    ended = [r for r in episodes if r["terminal"] and r["terminal"][-1]]
    assert ended and all(r["last"][-1] and len(r["actions"]) < 300 for r in ended)
    assert all(r["terminal"][-1] == r["last"][-1] for r in episodes)
    with LockstepEngine(task, 1) as engine:
        assert engine.domain.terminates
        assert "greedy_steps" in engine.domain.greedy_columns


def test_the_pendulum_never_terminates_early():
    with LockstepEngine(pendulum_task(), 1) as engine:
        assert not engine.domain.terminates and engine.outcome.terminal is None


def test_a_trial_does_not_depend_on_the_chunk():
    task = pendulum_task(episodes=3, episode_steps=50)
    agent = lsq_config.to_trial(lsq_config.compose(["task=dm_pendulum", "agent=q_egreedy"])).agent
    seeds = seeding.trial_seeds(11, 0, 3)
    together = learn.run_chunk(task, agent, seeds, [0, 1, 2])
    alone = learn.run_chunk(task, agent, seeds[1:2], [1])
    mine = together[together["trial"] == 1].reset_index(drop=True)
    assert mine.equals(alone)
    assert "steps" not in together  # the pendulum's episodes end by the clock only


def test_reset_trials_resets_only_the_masked_rows_from_their_seeds():
    task = pendulum_task()
    with LockstepEngine(task, 3) as engine:
        engine.reset(np.array([1, 2, 3]))
        engine.step(np.array([0, 1, 2]))
        before = engine.physics_state()
        engine.reset_trials(np.array([False, True, False]), np.array([42]))
        fresh = suite.load("pendulum", "swingup", task_kwargs={"random": 42})
        fresh.reset()
        after = engine.physics_state()
        assert np.array_equal(after[1], fresh.physics.get_state())
        assert np.array_equal(after[[0, 2]], before[[0, 2]])
        assert engine.steps.tolist() == [1, 0, 1]


def test_a_trial_stepped_past_its_last_step_restarts_from_the_evaluation_seed():
    task = pendulum_task(evaluation_seed=7)
    with LockstepEngine(task, 1) as engine:
        engine.reset(np.array([9]))
        for _ in range(1000):
            engine.step(np.array([2]))
        assert engine.last[0]  # the suite's time limit
        engine.step(np.array([0]))  # a finished trial, stepped and ignored by the loop
        fresh = suite.load("pendulum", "swingup", task_kwargs={"random": 7})
        fresh.reset()
        fresh.step(task.action_values[0])
        assert engine.steps[0] == 1
        assert np.array_equal(engine.physics_state()[0], fresh.physics.get_state())


def test_the_grid_is_uniform_bins_in_mixed_radix_the_first_most_significant():
    task = pendulum_task()
    assert n_states(task) == 8 * 8 * 6
    cosine, sine, rate = task.components
    assert bin_of(cosine, np.array([-2.0, -1.0, -0.76, -0.74, 0.0, 0.99, 1.0])).tolist() == [
        0, 0, 0, 1, 4, 7, 7,
    ]  # fmt: skip
    assert bin_of(rate, np.array([-20.0, -3.01, -2.99, 0.0, 8.9, 20.0])).tolist() == [
        0, 1, 2, 3, 5, 5,
    ]  # fmt: skip
    discretise = Discretiser(task)
    assert discretise(np.array([1.0, 1.0, 9.0])) == n_states(task) - 1
    assert discretise(np.array([-1.0, -1.0, -9.0])) == 0
    assert discretise(np.array([0.0, -1.0, 0.0])) == (4 * 8 + 0) * 6 + 3


def test_rewards_outside_the_declared_bounds_are_refused_naming_the_key():
    task = pendulum_task(reward_bounds=[0.5, 1.0])  # the pendulum's reward is mostly 0
    with LockstepEngine(task, 1) as engine, pytest.raises(ConfigError, match="task.reward_bounds"):
        engine.reset(np.array([0]))
        for _ in range(20):
            engine.step(np.array([1]))


# task=dm_suite as a researcher writes it: a suite task, its actions and its state
LINES = ["task=dm_suite", "agent=ls_q", "task.actions=[-1.0,0.0,1.0]"]
STATE = "task.observation=[{key: velocity, bins: 4, low: -8.0, high: 8.0}]"
COSINE = "task.observation=[{key: orientation, index: 0, bins: 4, low: -1.0, high: 1.0}]"


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ([STATE, "task.domain=nosuch"], r"task.domain='nosuch' is not a dm_control suite domain"),
        ([STATE, "task.task=balance"], r"task.task='balance' is not a task of the suite's"),
        (["task.observation=[{key: angle, bins: 4, low: -1.0, high: 1.0}]"],
         r"task.observation\[0\].key='angle' is not an observation of the task"),
        (["task.observation=[{key: orientation, index: 2, bins: 4, low: -1.0, high: 1.0}]"],
         r"task.observation\[0\].index=2 is out of range: observation 'orientation' has 2"),
        (["task.observation=[{key: orientation, bins: 4, low: -1.0, high: 1.0}]"],
         r"task.observation\[0\].index: observation 'orientation' has 2 entries"),
        (["task.observation=[{key: velocity, bins: 1, low: -8.0, high: 8.0}]"],
         r"task.observation\[0\].bins=1 is out of range"),
        (["task.observation=[{key: velocity, bins: 4, low: 8.0, high: 8.0}]"],
         r"task.observation\[0\].low=8.0 must be below task.observation\[0\].high=8.0"),
        (["task.observation=[{key: velocity, bins: 4, low: -8.0}]"],
         r"task.observation\[0\].high: declare the bound"),
        (["task.observation=[{key: velocity, bin: 4, low: -8.0, high: 8.0}]"],
         r"task.observation\[0\]: unknown keys \['bin'\]"),
        ([f"{STATE[:-1]}, {{key: velocity, index: 0, bins: 3, low: -1.0, high: 1.0}}]"],
         r"task.observation\[1\]: component velocity\[0\] is declared twice"),
        (["task.observation={velocity: {bins: 4}}"], r"task.observation: give a list"),
        ([], r"task.observation is empty"),
        ([STATE, "task.reward_bounds=[1.0,0.0]"], r"task.reward_bounds=\[1.0, 0.0\]: need"),
        ([STATE, "task.reward_bounds=[0.0,0.0]"], r"task.reward_bounds"),
        ([STATE, "task.actions=[-1.0,2.0]"],
         r"task.actions\[1\]=2.0 is outside the action spec's bounds"),
        ([STATE, "task.actions=[[1.0,0.0]]"],
         r"task.actions\[0\]=\[1.0, 0.0\] has shape \(2,\): the action spec's is \(1,\)"),
        ([STATE, "task.actions=[]"], r"task.actions=\[\]: declare the discrete values"),
        ([STATE, "task.actions=null"], r"task.actions=None: declare the discrete values"),
        ([STATE, "task.actions=[0.5,0.5]"], r"repeats a value"),
        ([STATE, "task.success_reward=1.5"], r"task.success_reward=1.5 is out of range"),
        ([STATE, "task.episode_steps=1001"], r"task.episode_steps=1001 is out of range"),
        ([COSINE, "task.domain=lqr", "task.task=lqr_2_1", "task.actions=[[0.0]]"],
         r"task.observation\[0\].key='orientation' is not an observation"),
        (["task.domain=lqr", "task.task=lqr_2_1", "task.actions=[[0.0]]",
          "task.observation=[{key: position, index: 0, bins: 4, low: -1.0, high: 1.0}]"],
         r"task.episode_steps: lqr lqr_2_1 has no time limit; declare one"),
    ],
)  # fmt: skip
def test_bad_declarations_are_refused_naming_the_key(overrides, message):
    cfg = lsq_config.compose([*LINES, *overrides])
    with pytest.raises(ConfigError, match=message):
        lsq_config.to_trial(cfg)


def test_the_one_line_task_composes():
    trial = lsq_config.to_trial(lsq_config.compose([*LINES, STATE]))
    assert (trial.task.domain, trial.task.task, trial.task.episode_steps) == (
        "pendulum", "swingup", 1000,
    )  # fmt: skip
    assert trial.task.control_period == 0.02
    assert trial.task.action_values.tolist() == [[-1.0], [0.0], [1.0]]


def test_a_bad_declaration_stops_the_plan_before_any_job():
    experiment = {
        "analysis": "dm_suite",
        "seed": 1,
        "target": "ls_q",
        "trial": ["task=dm_pendulum", "task.actions=[-1.0,3.0]"],
        "conditions": {"ls_q": ["agent=ls_q"], "q_egreedy": ["agent=q_egreedy"]},
        "scales": {"smoke": {"trials": 2, "chunk": 2}},
    }
    with pytest.raises(ConfigError, match=r"task.actions\[1\]=3.0 is outside"):
        Plan({"experiments": {"dm": experiment}, "claims": {}}, scale="smoke")


def test_the_task_yaml_lists_every_field_and_the_domain_is_registered():
    import yaml

    from lsq.analysis.stats import ANALYSES
    from lsq.engine import DOMAINS
    from lsq.run.config import AGENT_FAMILIES, CONFIG_DIR, SCHEMA_MODULES
    from lsq.run.trial import SIMULATORS

    listed = yaml.safe_load((CONFIG_DIR / "task" / "dm_suite.yaml").read_text())
    assert set(listed) - {"defaults"} == set(DmSuiteTaskConfig.__dataclass_fields__)
    assert DOMAINS["dm_suite"] == "lsq.dm_suite.engine"
    assert "lsq.dm_suite.config" in SCHEMA_MODULES
    assert AGENT_FAMILIES["dm_suite"] == SIMULATORS["dm_suite"].replace("learn", "config")
    assert "dm_suite" in ANALYSES
