"""DQN, one network per goal: model-free deep RL, the function estimator the paper argues against.

``skrl``'s JAX DQN (``skrl.agents.jax.dqn``), driven frame by frame through its ``act``,
``record_transition`` and ``post_interaction``, so that it runs in the studies' own loop.
Settings: skrl's documented defaults (``DQN_CFG``: batch 64, learning rate 10⁻³, discount 0.99,
Polyak 0.005, a target update every 10 updates) and its examples' Q-network (two hidden layers of
64, ReLU), with what DQN usually adds on a robot: an update every ``update_interval`` frames after
``learning_starts`` frames, and ε falling linearly from 1 to ``final_epsilon`` over the first
``explore_fraction`` of the budget.

**Observation**: the perceived blob and the break-beam, ``(detected, x / 320, y / 240, beam)``
(``x`` and ``y`` 0 when nothing is detected). **Reward**: −1 a frame; an episode ends in one of
three ways (``OUTCOMES``), the same for every learner: **reached** (reward 0, terminal); **lost**,
the object out of view in studies 1–2 (terminal, reward ``failure_reward(failure_frames, γ)``: the
EN's F, the cost of an outcome with no path to the goal, 600 frames, priced as this learner prices
time, the discounted sum of −1 a frame over F frames, −99.76 at γ = 0.99: losing costs what F more
frames would, and more than any path to the goal); **cut off** by a time limit, where no next
observation is sensed, so the last frame's transition is not stored (bootstrapping from the frame
the action was chosen at would teach a self-loop). **Actions**: indices into the caller's action
list (Table 3's four).

ε-greedy is ours, drawn from the ``rng`` passed in: skrl 2.1.1's own draws its random actions
from a copy of the action space's generator made afresh for each draw
(``gymnasium.vector.utils.batch_space``), so every "random" action is the same one. skrl samples
its replay batches from numpy's global generator and its initial weights from its own JAX key:
``seed`` sets both (``skrl.utils.set_seed``) when the learner is made, so a run is the same for
the same seed provided nothing else in the process draws from numpy's global generator (nothing
in expnet does).
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from expnet.peers.memory import in_place_memory

WIDTH, HEIGHT = 320.0, 240.0
SIZE = 4
REACHED, LOST, CUT_OFF = "reached", "lost", "cut off"
OUTCOMES = (REACHED, LOST, CUT_OFF)


def failure_reward(frames: float, discount: float) -> float:
    """The reward of losing the object for a learner paying −1 a frame at ``discount``: the
    discounted sum of ``frames`` more frames, −(1 − γ^F) / (1 − γ) (−F when γ = 1).

    >>> round(failure_reward(600, 0.99), 2), failure_reward(3, 0.5), failure_reward(600, 1.0)
    (-99.76, -1.75, -600.0)
    """
    if discount == 1.0:
        return -float(frames)
    return -(1.0 - discount**frames) / (1.0 - discount)


def observation(sensation: Mapping[str, Any]) -> NDArray[np.float32]:
    """What DQN sees of a sensation: ``(detected, x / 320, y / 240, beam)``."""
    detected = bool(sensation["detected"])
    x = float(sensation["x"]) / WIDTH if detected else 0.0
    y = float(sensation["y"]) / HEIGHT if detected else 0.0
    return np.array([float(detected), x, y, float(bool(sensation["haptic"]))], dtype=np.float32)


class DQNLearner:
    """skrl's DQN over a discrete action list (see the module docstring).

    Args:
        n_actions: how many actions (the caller maps indices to motor commands).
        rng: the ε-greedy choices.
        seed: seeds skrl's generators (replay sampling, initial weights).
        budget_frames: the learning budget, in frames: ε's schedule is a fraction of it.
        size: the observation's length (``SIZE``; more for a goal-conditioned observation).
        failure_frames: the cost of losing the object, frames (the EN's ``failure_time``).
    """

    def __init__(
        self,
        n_actions: int,
        rng: np.random.Generator,
        seed: int,
        *,
        budget_frames: int,
        size: int = SIZE,
        hidden: tuple[int, ...] = (64, 64),
        learning_starts: int = 1000,
        update_interval: int = 4,
        learning_rate: float = 1e-3,
        explore_fraction: float = 0.1,
        initial_epsilon: float = 1.0,
        final_epsilon: float = 0.05,
        memory_size: int = 100_000,
        failure_frames: float = 600.0,
    ) -> None:
        import gymnasium
        from skrl import config, logger
        from skrl.agents.jax.dqn import DQN, DQN_CFG
        from skrl.utils import set_seed
        from skrl.utils.model_instantiators.jax import deterministic_model

        # skrl's default device is "cuda:0": without CUDA it warns, then falls back to the CPU
        config.jax.device = "cpu"
        level = logger.level
        logger.setLevel(logging.WARNING)  # set_seed logs the seed, ours, at every learner
        try:
            set_seed(seed)
        finally:
            logger.setLevel(level)
        self.budget = max(1, int(budget_frames))
        observations = gymnasium.spaces.Box(-1.0, 2.0, (size,), np.float32)
        actions = gymnasium.spaces.Discrete(n_actions)
        network = [{"name": "net", "input": "OBSERVATIONS", "layers": list(hidden), "activations": "relu"}]
        models = {
            role: deterministic_model(
                observation_space=observations,
                action_space=actions,
                device="cpu",
                network=network,
                output="ACTIONS",
            )
            for role in ("q_network", "target_q_network")
        }
        for role, model in models.items():
            model.init_state_dict(role=role)
        self.rng, self.n_actions, self.failure_frames = rng, n_actions, float(failure_frames)
        self.discount = float(DQN_CFG().discount_factor)
        self._decay = max(1.0, explore_fraction * self.budget)
        self.initial_epsilon, self.final_epsilon = initial_epsilon, final_epsilon
        cfg = DQN_CFG(
            learning_starts=learning_starts, update_interval=update_interval, learning_rate=learning_rate
        )
        memory = in_place_memory(memory_size)
        self.agent = DQN(
            models=models,
            memory=memory,
            observation_space=observations,
            action_space=actions,
            device="cpu",
            cfg=cfg,
        )
        self.agent.init()
        self.agent.enable_training_mode(True)
        self.frames = 0  # frames of experience so far: skrl's timestep
        self._last: tuple[NDArray[np.float32], int] | None = None

    def epsilon(self) -> float:
        """The exploration rate now: ``initial_epsilon`` (1), falling linearly to ``final_epsilon``."""
        start, end = self.initial_epsilon, self.final_epsilon
        return max(end, start - (start - end) * self.frames / self._decay)

    def weights(self) -> dict[str, Any]:
        """The Q-network's and the target network's weights, as nested lists (JSON)."""
        import jax

        return {
            role: jax.tree_util.tree_map(lambda a: np.asarray(a).tolist(), model.state_dict.params)
            for role, model in self.agent.models.items()
        }

    def load(self, weights: Mapping[str, Any]) -> None:
        """Start from ``weights()`` of another learner (its memory and optimiser are not taken)."""
        import jax
        import jax.numpy as jnp

        for role, model in self.agent.models.items():
            params = jax.tree_util.tree_map(
                lambda a: jnp.asarray(a, dtype=jnp.float32),
                weights[role],
                is_leaf=lambda a: isinstance(a, list),
            )
            model.state_dict = model.state_dict.replace(params=params)

    def greedy(self, obs: NDArray[np.float32]) -> int:
        """The action of highest value (no exploration, nothing learned)."""
        action, _ = self.agent.act(obs[None, :], None, timestep=self.frames, timesteps=self.budget)
        return int(np.asarray(action).ravel()[0])

    def begin(self) -> None:
        """A new episode: no transition from the last frame of the one before."""
        self._last = None

    def act(self, obs: NDArray[np.float32]) -> int:
        """Learn from the frame that led to ``obs`` (reward −1) and choose the next action."""
        if self._last is not None:
            self._record(obs, -1.0, terminated=False, truncated=False)
        if self.rng.random() < self.epsilon():
            index = int(self.rng.integers(self.n_actions))
        else:
            index = self.greedy(obs)
        self._last = (obs, index)
        return index

    def end(self, obs: NDArray[np.float32] | None, outcome: str) -> None:
        """The episode ended (``outcome``, one of ``OUTCOMES``) at ``obs`` (``None`` when cut off:
        nothing was sensed after the last action); see the module docstring."""
        if outcome not in OUTCOMES:
            raise ValueError(f"outcome {outcome!r}: one of {', '.join(OUTCOMES)}")
        if self._last is not None and outcome != CUT_OFF:
            if obs is None:
                raise ValueError(f"an episode {outcome} needs the observation it ended at")
            reward = 0.0 if outcome == REACHED else failure_reward(self.failure_frames, self.discount)
            self._record(obs, reward, terminated=True, truncated=False)
        self._last = None

    def _record(self, obs: NDArray[np.float32], reward: float, *, terminated: bool, truncated: bool) -> None:
        assert self._last is not None
        before, action = self._last
        self.agent.record_transition(
            observations=before[None, :], states=None, actions=np.array([[action]]),
            rewards=np.array([[reward]], dtype=np.float32), next_observations=obs[None, :], next_states=None,
            terminated=np.array([[terminated]]), truncated=np.array([[truncated]]), infos={},
            timestep=self.frames, timesteps=self.budget,
        )  # fmt: skip
        self.agent.post_interaction(timestep=self.frames, timesteps=self.budget)
        self.frames += 1
