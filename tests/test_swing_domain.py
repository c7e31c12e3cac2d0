"""The giant-swing dm_control domain follows the suite's conventions."""

import mujoco
import numpy as np
import pytest

from lsq.swing import GiantSwingTaskConfig, load, posture_targets
from lsq.swing.domain import initial_action


@pytest.fixture(scope="module")
def env():
    return load()


def test_every_element_is_named_and_there_are_two_cameras(env):
    model = env.physics.model
    for kind, count in [
        (mujoco.mjtObj.mjOBJ_BODY, model.nbody),
        (mujoco.mjtObj.mjOBJ_JOINT, model.njnt),
        (mujoco.mjtObj.mjOBJ_GEOM, model.ngeom),
        (mujoco.mjtObj.mjOBJ_SITE, model.nsite),
        (mujoco.mjtObj.mjOBJ_ACTUATOR, model.nu),
        (mujoco.mjtObj.mjOBJ_CAMERA, model.ncam),
    ]:
        for i in range(1 if kind == mujoco.mjtObj.mjOBJ_BODY else 0, count):
            assert mujoco.mj_id2name(model.ptr, kind, i), (kind, i)
    assert model.ncam >= 2
    assert [model.id2name(i, "joint") for i in range(model.njnt)] == ["hands", "shoulder", "hip"]


def test_model_has_no_contacts_and_uses_the_configured_integrator(env):
    model = env.physics.model
    # RK4 at 12.5 ms, 4 substeps of the 0.05-s control period (docs/giant_swing.md)
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert model.opt.timestep == pytest.approx(0.0125)
    assert model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    hard = load(GiantSwingTaskConfig(integrator="implicitfast", timestep=0.005)).physics.model
    assert hard.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert hard.opt.timestep == pytest.approx(0.005)
    assert np.isclose(env.control_timestep(), 0.05)
    assert env.physics.body_length() == pytest.approx(0.40)
    np.testing.assert_allclose(model.body_mass[2:], [0.15, 0.5, 0.35])


def test_config_reaches_the_model():
    cfg = GiantSwingTaskConfig(servo_torque_limit=0.3, leg_mass=0.4, timestep=0.005)
    model = load(cfg).physics.model
    np.testing.assert_allclose(model.actuator_forcerange, [[-0.3, 0.3]] * 2)
    assert model.body_mass[-1] == pytest.approx(0.4)
    assert model.opt.timestep == pytest.approx(0.005)


def test_starts_hanging_still_and_observation_matches_spec(env):
    timestep = env.reset()
    spec = env.observation_spec()
    assert set(spec) == set(timestep.observation)
    for key, value in timestep.observation.items():
        spec[key].validate(value)
        assert value.shape == spec[key].shape
    np.testing.assert_array_equal(timestep.observation["bar_orientation"], [1.0, 0.0])
    np.testing.assert_array_equal(timestep.observation["velocity"], 0.0)
    assert env.physics.toe_height() == pytest.approx(-0.40)


def test_rewards_in_unit_interval_over_random_rollouts():
    for reward in ("height", "rotation"):
        env = load(GiantSwingTaskConfig(reward=reward))
        rng = np.random.default_rng(0)
        targets = posture_targets(GiantSwingTaskConfig())
        env.reset()
        rewards = [env.step(targets[rng.integers(len(targets))]).reward for _ in range(300)]
        assert min(rewards) >= 0.0 and max(rewards) <= 1.0
        assert max(rewards) > min(rewards)


def test_same_seed_and_actions_give_identical_trajectories():
    def run(seed):
        env = load(random=seed)
        env.reset()
        rng = np.random.default_rng(seed)
        out = []
        for _ in range(100):
            ts = env.step(rng.uniform(-1, 1, size=2))
            out.append(np.concatenate([ts.observation[k] for k in ts.observation]))
        return np.array(out)

    np.testing.assert_array_equal(run(3), run(3))
    assert not np.array_equal(run(3), run(4))


def test_environment_kwargs_pass_through():
    env = load(environment_kwargs={"flat_observation": True})
    observation = env.reset().observation
    assert list(observation) == ["observations"]
    assert observation["observations"].shape == (7,)
    limited = load(environment_kwargs={"time_limit": 1.0})
    limited.reset()
    steps = 0
    while not limited.step(np.zeros(2)).last():
        steps += 1
    assert steps + 1 == 20  # 1 s of 0.05-s control steps


def test_posture_targets_grid():
    cfg = GiantSwingTaskConfig()
    targets = posture_targets(cfg)
    assert targets.shape == (9, 2)
    np.testing.assert_allclose(np.rad2deg(targets[5]), [0.0, 45.0])
    assert initial_action(cfg) == 4
