import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import expnet.sim  # noqa: F401  (registers the environment)

SCENES = ["open_floor", "arena"]


@pytest.mark.parametrize("scene", SCENES)
def test_passes_gymnasiums_env_checker(scene):
    env = gym.make("expnet/Pioneer-v0", scene=scene)
    check_env(env.unwrapped, skip_render_check=True)


@pytest.mark.parametrize("scene", SCENES)
def test_same_seed_same_rollout(scene):
    def rollout(seed):
        env = gym.make("expnet/Pioneer-v0", scene=scene)
        obs, _ = env.reset(seed=seed)
        frames = [obs]
        for k in range(15):
            obs, *_ = env.step(np.array([100.0, 5.0 if k % 2 else -5.0], dtype=np.float32))
            frames.append(obs)
        return frames

    a, b, c = rollout(7), rollout(7), rollout(8)
    for x, y in zip(a, b, strict=True):
        for key in x:
            np.testing.assert_array_equal(x[key], y[key])
    assert not np.array_equal(a[-1]["image"], c[-1]["image"])


def test_reaching_the_object_ends_the_episode_with_reward():
    env = gym.make("expnet/Pioneer-v0")
    env.reset(seed=0)
    robot = env.unwrapped._robot
    robot.world.place_marker_relative(0.45, 0.0)
    rewards, done = [], False
    for _ in range(40):
        _, reward, done, _, _ = env.step(np.array([100.0, 0.0], dtype=np.float32))
        rewards.append(reward)
        if done:
            break
    assert done and rewards[-1] == 1.0 and sum(rewards) == 1.0


def test_render_returns_the_camera_image():
    env = gym.make("expnet/Pioneer-v0", render_mode="rgb_array")
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(env.render(), obs["image"])


def test_close_releases_the_renderer():
    """close() releases what __init__ took: with MuJoCo's renderer, its OpenGL context."""
    env = gym.make("expnet/Pioneer-v0")
    closed = []
    robot = env.unwrapped._robot
    robot.camera.close = lambda: closed.append(True)
    env.close()
    assert closed == [True]


def test_the_class_docstring_is_its_manual():
    from expnet.sim.env import PioneerEnv

    doc = PioneerEnv.__doc__
    for section in ("Description", "Action Space", "Observation Space", "Rewards", "Starting State",
                    "Episode End", "Arguments"):  # fmt: skip
        assert f"## {section}" in doc, section
    # what the manual states, the env has
    env = gym.make("expnet/Pioneer-v0")
    assert "Box([-300, -30], [300, 30], float32)" in doc
    np.testing.assert_array_equal(env.action_space.low, [-300, -30])
    np.testing.assert_array_equal(env.action_space.high, [300, 30])
    assert env.action_space.dtype == np.float32
    obs = env.observation_space
    assert "(240, 320, 3), uint8" in doc and obs["image"].shape == (240, 320, 3)
    assert obs["image"].dtype == np.uint8 and obs["break_beam"].n == 2
    assert "668 laser ranges" in doc and obs["scan"].shape == (668,)
    assert (obs["scan"].low.min(), obs["scan"].high.max()) == pytest.approx((0.02, 4.0))
    np.testing.assert_array_equal(obs["odometry"].low, [-2000, -360])
    np.testing.assert_array_equal(obs["odometry"].high, [2000, 360])
    assert "after 3,000 steps" in doc and env.spec.max_episode_steps == 3000
    assert "one 10 Hz frame per step" in doc and env.unwrapped.metadata["render_fps"] == 10
    env.close()


def test_the_arena_start_is_study_3s():
    """Same draw as study 3: ±0.9 m (not ±1.0), at least 0.6 m from the object."""
    import math

    env = gym.make("expnet/Pioneer-v0", scene="arena")
    for seed in range(40):
        _, info = env.reset(seed=seed)
        x, y, _ = info["robot_pose"]
        assert max(abs(x), abs(y)) <= 0.9 + 1e-6 and math.hypot(x, y) >= 0.6 - 1e-6
    env.close()
