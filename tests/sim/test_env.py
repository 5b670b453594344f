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
