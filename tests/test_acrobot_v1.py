"""Gymnasium's Acrobot-v1 as a lockstep domain: the engine reproduces
``gymnasium.make("Acrobot-v1")`` bit for bit, resets trials on their own, draws each
trial's start from its own stream; config, discretiser and registration.

Equality is bitwise on this machine: numpy's vectorised sin and cos give the bits of the
one-element path gymnasium takes, and ``lsq.acrobot_v1.dynamics.square`` gives those of
gymnasium's scalar ``x ** 2`` (the C library's pow, which numpy's array ``x ** 2``
does not call).  The states, rewards and terminated / truncated flags are compared with
``==``, never a tolerance.
"""

from dataclasses import fields
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from omegaconf import OmegaConf

from lsq.acrobot_v1 import AcrobotV1TaskConfig
from lsq.acrobot_v1.config import SCHEMAS
from lsq.acrobot_v1.discretise import discretise, n_states
from lsq.acrobot_v1.dynamics import Derivatives, derivatives, square
from lsq.acrobot_v1.engine import AcrobotV1Domain, LockstepEngine
from lsq.engine import SimulationDiverged, open_engine
from lsq.run import config as lsq_config
from lsq.seeding import INITIAL, stream, trial_seed
from lsq.validation import ConfigError

YAML = Path(__file__).resolve().parent.parent / "config" / "hydra" / "task" / "acrobot_v1.yaml"


def pump(state, rng, explore):
    """An elbow torque that pumps energy (sign of the elbow's rate), random with
    probability ``explore``: it reaches the goal within a few hundred steps."""
    if rng.random() < explore:
        return int(rng.integers(3))
    return 2 if state[3] > 0 else 0


def gymnasium_episodes(seq, episodes, explore, seed):
    """Run ``episodes`` episodes of gymnasium's Acrobot-v1, each started by its own
    ``reset`` drawing from the trial's INITIAL stream; return per episode the start, the
    actions and per step (state, reward, terminated, truncated)."""
    env = gym.make("Acrobot-v1")
    env.reset(seed=0)
    env.unwrapped.np_random = stream(seq, INITIAL)
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(episodes):
        env.reset()
        start = env.unwrapped.state.copy()
        actions, steps = [], []
        while True:
            a = pump(env.unwrapped.state, rng, explore)
            _, reward, terminated, truncated, _ = env.step(a)
            actions.append(a)
            steps.append((env.unwrapped.state.copy(), reward, terminated, truncated))
            if terminated or truncated:
                break
        out.append((start, actions, steps))
    return out


def lockstep_episodes(cfg, seqs, actions, episodes):
    """Run the trials' episodes in one engine as the learning loop will: a trial's
    episode ends at a terminal state or after ``cfg.episode_steps`` steps (truncated),
    and then that trial alone is reset (``reset_trials``) to a start drawn from its own
    INITIAL stream.  ``actions[i][e]``: trial i's actions in episode e (steps past its
    end, and trials that are done, get action 0).  Return per trial, per episode, per
    step (state, reward, terminated, truncated)."""
    n = len(seqs)
    rngs = [stream(seq, INITIAL) for seq in seqs]
    out = [[[] for _ in range(episodes)] for _ in range(n)]
    episode, t = np.zeros(n, dtype=int), np.zeros(n, dtype=int)
    with LockstepEngine(cfg, n) as engine:
        engine.reset(engine.domain.draw_initial(rngs))
        while (episode < episodes).any():
            active = episode < episodes
            a = np.zeros(n, dtype=np.int64)
            for i in np.flatnonzero(active):
                plan = actions[i][episode[i]]
                a[i] = plan[t[i]] if t[i] < len(plan) else 0
            outcome = engine.step(a)
            t += 1
            terminated = outcome.terminal.copy()
            truncated = t >= cfg.episode_steps  # gymnasium's TimeLimit
            for i in np.flatnonzero(active):
                step = (engine.state[i].copy(), outcome.rewards[i], terminated[i], truncated[i])
                out[i][episode[i]].append(step)
            done = active & (terminated | truncated)
            episode[done] += 1
            t[done] = 0
            again = done & (episode < episodes)
            if again.any():
                starts = engine.domain.draw_initial([rngs[i] for i in np.flatnonzero(again)])
                engine.reset_trials(again, starts)
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_engine_equals_gymnasium_bit_for_bit(seed):
    cfg = AcrobotV1TaskConfig()
    n, episodes = 4, 2
    seqs = [trial_seed(seed, i) for i in range(n)]
    # trials 0 and 1 pump (they reach the goal), 2 and 3 act at random (truncated at 500)
    explore = [0.2, 0.3, 1.0, 1.0]
    reference = [gymnasium_episodes(seqs[i], episodes, explore[i], seed) for i in range(n)]
    actions = [[actions for _, actions, _ in trial] for trial in reference]
    ours = lockstep_episodes(cfg, seqs, actions, episodes)
    ends = set()
    for i in range(n):
        for e, (_, _, steps) in enumerate(reference[i]):
            assert len(ours[i][e]) == len(steps), (i, e)
            for (s, r, term, trunc), (s_gym, r_gym, term_gym, trunc_gym) in zip(
                ours[i][e], steps, strict=True
            ):
                assert s.tobytes() == np.asarray(s_gym, dtype=np.float64).tobytes()
                assert (r, bool(term), bool(trunc)) == (r_gym, term_gym, trunc_gym)
            ends.add("terminated" if steps[-1][2] else "truncated")
    assert ends == {"terminated", "truncated"}  # both ends were compared


def test_equality_from_a_set_state_with_both_angles_wrapping():
    # env.unwrapped.state set by hand (float64), a fast start that wraps both angles.
    cfg = AcrobotV1TaskConfig()
    start = np.array([[3.0, -3.1, 12.0, -28.0], [-0.05, 0.07, -0.02, 0.09]])
    rng = np.random.default_rng(5)
    actions = rng.integers(3, size=(200, 2))
    with LockstepEngine(cfg, 2) as engine:
        engine.reset(start)
        ours = [(engine.step(a).rewards.copy(), engine.physics_state()) for a in actions]
    env = gym.make("Acrobot-v1")
    for i in range(2):
        env.reset(seed=0)
        env.unwrapped.state = start[i].copy()
        for t, a in enumerate(actions[:, i]):
            _, reward, terminated, _, _ = env.step(int(a))
            assert ours[t][1][i].tobytes() == env.unwrapped.state.tobytes()
            assert ours[t][0][i] == reward
            if terminated:
                break


def test_derivatives_are_gymnasiums_dsdt_bit_for_bit():
    # states across the whole range (and beyond it: RK4's intermediate points), each torque
    rng = np.random.default_rng(9)
    n = 400
    y = rng.uniform(-1, 1, (4, n)) * np.array([[2 * np.pi], [2 * np.pi], [20.0], [45.0]])
    torque = rng.choice([-1.0, 0.0, 1.0], size=n)
    env = gym.make("Acrobot-v1").unwrapped
    expected = np.array([env._dsdt(np.append(y[:, i], torque[i]))[:4] for i in range(n)]).T
    fast = Derivatives(n)(y, torque, np.empty((4, n)))
    assert fast.tobytes() == expected.tobytes()
    assert derivatives(y, torque).tobytes() == expected.tobytes()


def test_square_is_the_c_librarys_pow_not_x_times_x():
    x = np.random.default_rng(0).uniform(-30, 30, 5000)
    scalar = np.array([np.float64(v) ** 2 for v in x])  # gymnasium's path
    assert square(x).tobytes() == scalar.tobytes()


def test_trajectory_does_not_depend_on_other_trials_or_chunk_size():
    cfg = AcrobotV1TaskConfig()
    rng = np.random.default_rng(3)
    actions = rng.integers(3, size=(300, 5))
    start = AcrobotV1Domain(cfg, 5).draw_initial([np.random.default_rng(i) for i in range(5)])

    def trajectory(columns):
        with LockstepEngine(cfg, len(columns)) as engine:
            engine.reset(start[columns])
            rows = []
            for a in actions[:, columns]:
                out = engine.step(a)
                rows.append((engine.physics_state(), out.states.copy(), out.angle.copy()))
            return rows

    alone = trajectory([2])
    chunk = trajectory([0, 1, 2, 3, 4])
    pair = trajectory([4, 2])
    for (s1, d1, a1), (s5, d5, a5), (s2, d2, a2) in zip(alone, chunk, pair, strict=True):
        assert s1[0].tobytes() == s5[2].tobytes() == s2[1].tobytes()
        assert d1[0] == d5[2] == d2[1]
        assert a1[0] == a5[2] == a2[1]


def test_reset_trials_resets_only_the_masked_rows_as_a_fresh_reset():
    cfg = AcrobotV1TaskConfig()
    n = 4
    rng = np.random.default_rng(7)
    with LockstepEngine(cfg, n) as engine, LockstepEngine(cfg, 2) as fresh:
        engine.reset(engine.domain.draw_initial([np.random.default_rng(i) for i in range(n)]))
        for _ in range(40):
            engine.step(rng.integers(3, size=n))
        before = engine.physics_state()
        kept = {k: getattr(engine.outcome, k).copy() for k in ("states", "rewards", "angle")}
        engine.outcome.terminal[:] = True  # as if every trial had just ended
        mask = np.array([False, True, False, True])
        initial = np.array([[0.05, -0.02, 0.01, 0.0], [0.0, 0.0, 0.0, 0.0]])
        engine.reset_trials(mask, initial)
        states = fresh.reset(initial)
        after = engine.physics_state()
        assert after[~mask].tobytes() == before[~mask].tobytes()
        assert after[mask].tobytes() == fresh.physics_state().tobytes()
        np.testing.assert_array_equal(engine.outcome.states[mask], states)
        np.testing.assert_array_equal(engine.outcome.terminal, [True, False, True, False])
        for key, value in kept.items():
            np.testing.assert_array_equal(getattr(engine.outcome, key)[~mask], value[~mask])
        for key in ("states", "rewards", "angle", "velocity", "at_target"):
            mine = getattr(engine.outcome, key)[mask]
            assert mine.tobytes() == getattr(fresh.outcome, key).tobytes(), key
        np.testing.assert_array_equal(engine.steps, [40, 0, 40, 0])
        for _ in range(60):
            a = rng.integers(3, size=n)
            out = engine.step(a)
            ref = fresh.step(a[mask])
            assert engine.physics_state()[mask].tobytes() == fresh.physics_state().tobytes()
            assert out.angle[mask].tobytes() == ref.angle.tobytes()
        with pytest.raises(ValueError, match=r"initial has shape \(1, 4\), need \(2, 4\)"):
            engine.reset_trials(mask, initial[:1])


def test_draw_initial_is_gymnasiums_reset_from_each_trials_own_stream():
    cfg = AcrobotV1TaskConfig()
    domain = AcrobotV1Domain(cfg, 3)
    seqs = [trial_seed(11, i) for i in range(3)]
    together = domain.draw_initial([stream(s, INITIAL) for s in seqs])
    assert together.shape == (3, 4) and together.dtype == np.float64
    env = gym.make("Acrobot-v1")
    for i, seq in enumerate(seqs):
        alone = domain.draw_initial([stream(seq, INITIAL)])
        assert alone[0].tobytes() == together[i].tobytes()
        env.reset(seed=0)
        env.unwrapped.np_random = stream(seq, INITIAL)
        env.reset()
        assert env.unwrapped.state.dtype == np.float32  # gymnasium's cast, kept
        assert together[i].tobytes() == env.unwrapped.state.astype(np.float64).tobytes()
    # four draws per reset: the stream goes on where four uniforms leave it
    rng, twin = stream(seqs[0], INITIAL), stream(seqs[0], INITIAL)
    domain.draw_initial([rng])
    twin.uniform(size=4)
    assert rng.random() == twin.random()
    assert np.all(np.abs(together) <= 0.1)
    # gymnasium's own seeding: reset(seed=s) is a draw from its Generator of seed s
    env.reset(seed=42)
    expected = domain.draw_initial([gym.utils.seeding.np_random(42)[0]])
    assert expected[0].tobytes() == env.unwrapped.state.astype(np.float64).tobytes()


def test_goal_is_the_target_reward_zero_and_terminal_only_after_a_step():
    cfg = AcrobotV1TaskConfig()
    with LockstepEngine(cfg, 3) as engine:
        # straight up (tip 2 m above the shoulder), hanging still, horizontal
        engine.reset(np.array([[np.pi, 0.0, 0.0, 0.0], [0.0] * 4, [np.pi / 2, 0.0, 0.0, 0.0]]))
        out = engine.outcome
        np.testing.assert_array_equal(out.at_target, [True, False, False])
        np.testing.assert_array_equal(out.rewards, [0.0, -1.0, -1.0])
        np.testing.assert_array_equal(out.terminal, [False, False, False])
        engine.step(np.ones(3, dtype=np.int64))
        np.testing.assert_array_equal(out.terminal, out.at_target)
        np.testing.assert_array_equal(out.rewards, out.terminal - 1.0)
    domain = engine.domain
    assert domain.reward_bounds == (-1.0, 0.0)
    assert domain.terminates and domain.has_target
    assert domain.metric_options() == {"window": 100, "max_period": 50, "success_steps": 1}
    assert np.all(domain.draw_initial([]) == np.empty((0, 4)))


def test_metric_angle_is_theta1_unwrapped_and_velocity_dtheta1():
    cfg = AcrobotV1TaskConfig()
    with LockstepEngine(cfg, 1) as engine:
        engine.reset(np.array([[3.0, 0.0, 12.0, 0.0]]))  # turning forward, near the top
        angles, wrapped = [engine.outcome.angle[0]], [3.0]
        for _ in range(20):
            out = engine.step(np.array([1]))
            angles.append(out.angle[0])
            wrapped.append(engine.state[0, 0])
            assert out.velocity[0] == engine.state[0, 2]
    turns = (np.asarray(angles) - np.asarray(wrapped)) / (2 * np.pi)
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-12)
    assert np.abs(np.diff(angles)).max() < np.pi  # continuous: no jump of 2 pi
    assert np.abs(turns).max() >= 1  # it did go over the top


def test_discretiser_bins_all_four_variables_over_their_ranges():
    cfg = AcrobotV1TaskConfig()
    assert n_states(cfg) == 6**4 == 1296
    v1, v2 = 4 * np.pi, 9 * np.pi
    y = np.array(
        [
            [-np.pi, np.pi, 0.0, -1e-12],  # theta1: first bin, last (pi), middle
            [-np.pi, np.pi, 0.0, 0.0],
            [-v1, v1, 0.0, 0.0],
            [-v2, v2, 1e-12, 0.0],
        ]
    )
    expected = [0, 1295, ((3 * 6 + 3) * 6 + 3) * 6 + 3, ((2 * 6 + 3) * 6 + 3) * 6 + 3]
    np.testing.assert_array_equal(discretise(cfg, y), expected)
    small = AcrobotV1TaskConfig(theta1_bins=2, theta2_bins=3, dtheta1_bins=4, dtheta2_bins=5)
    assert n_states(small) == 120
    # theta1 0.1 -> bin 1 of 2; theta2 -2 -> bin 0 of 3; dtheta1 -1 -> bin 1 of 4;
    # dtheta2 20 -> floor((20 + 9 pi) 5 / (18 pi)) = 4 of 5
    assert discretise(small, np.array([0.1, -2.0, -1.0, 20.0])) == ((1 * 3 + 0) * 4 + 1) * 5 + 4


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("theta1_bins", 1, "task.theta1_bins=1 is out of range"),
        ("theta2_bins", 1, "task.theta2_bins=1 is out of range"),
        ("dtheta1_bins", 0, "task.dtheta1_bins=0 is out of range"),
        ("dtheta2_bins", 1, "task.dtheta2_bins=1 is out of range"),
        ("torques", [], r"task.torques=\[\] is empty"),
        ("torques", [1.0, 0.0, 1.0], "task.torques=.* repeats a value"),
        ("torques", [0.0, float("nan")], "task.torques=.* non-finite"),
        ("episode_steps", 0, "task.episode_steps=0 is out of range"),
        ("loop_max_period", 51, "task.loop_max_period=51 is out of range"),
        ("random_episodes", 101, "task.random_episodes=101 is out of range"),
    ],
)
def test_bad_values_are_refused_naming_the_key(key, value, message):
    with pytest.raises(ConfigError, match=message):
        AcrobotV1TaskConfig(**{key: value})


def test_defaults_are_gymnasiums():
    cfg = AcrobotV1TaskConfig()
    env = gym.make("Acrobot-v1")
    assert cfg.episode_steps == env.spec.max_episode_steps == 500
    assert cfg.control_period == env.unwrapped.dt == 0.2
    assert cfg.torques == list(env.unwrapped.AVAIL_TORQUE)
    assert env.unwrapped.book_or_nips == "book" and env.unwrapped.torque_noise_max == 0.0
    assert gym.__version__ == "1.4.0"  # the release the docs and the equality tests name


def test_yaml_lists_every_field_with_its_default_and_the_schema_is_registered():
    raw = OmegaConf.to_container(OmegaConf.load(YAML))
    assert raw.pop("defaults") == ["base_acrobot_v1", "_self_"]
    assert list(raw) == [f.name for f in fields(AcrobotV1TaskConfig)]
    defaults = AcrobotV1TaskConfig()
    for key, value in raw.items():
        assert value == getattr(defaults, key), key
    assert {"task": {"acrobot_v1": AcrobotV1TaskConfig}} == SCHEMAS
    assert lsq_config.schemas()["task"]["acrobot_v1"] is AcrobotV1TaskConfig


def test_composed_config_is_validated_and_the_engine_found_by_name():
    cfg = lsq_config.compose(["task=acrobot_v1", "agent=ls_q", "task.theta1_bins=4"])
    trial = lsq_config.to_trial(cfg)
    assert (trial.task.theta1_bins, trial.task.success_steps) == (4, 1)
    with pytest.raises(ConfigError, match="task.dtheta2_bins=1"):
        lsq_config.to_trial(
            lsq_config.compose(["task=acrobot_v1", "agent=ls_q", "task.dtheta2_bins=1"])
        )
    with pytest.raises(ConfigError, match="cannot run on task='acrobot_v1'"):
        lsq_config.to_trial(lsq_config.compose(["task=acrobot_v1", "agent=ls"]))
    with open_engine(trial.task, 2) as engine:
        assert isinstance(engine, LockstepEngine)
        assert (engine.n_states, engine.n_actions) == (4 * 6**3, 3)


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
def test_divergence_raises_naming_trial_and_step():
    with LockstepEngine(AcrobotV1TaskConfig(), 3) as engine:
        engine.reset()
        engine.step(np.zeros(3, dtype=np.int64))
        engine.state[1, 3] = np.inf
        with pytest.raises(SimulationDiverged, match="trial 1 at control step 2"):
            engine.step(np.zeros(3, dtype=np.int64))
