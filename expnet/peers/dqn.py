"""DQN, one network per goal: model-free deep RL, the function estimator the paper argues against.

``skrl``'s JAX DQN (``skrl.agents.jax.dqn``), driven frame by frame through its ``act``,
``record_transition`` and ``post_interaction``, so that it runs in the studies' own loop, with its
update step written here (``_td_grad``) so that it learns as Stable-Baselines3's DQN does: a Huber loss
and the gradient's norm clipped, and optionally double DQN's target. **Settings** (``DQNSettings``):
the RL Baselines3 Zoo's tuned DQN for Acrobot-v1, a task of our shape (a few continuous inputs, three
discrete actions, −1 a step until a goal, γ = 0.99), with SB3's algorithm; each field names its
source. The target network is copied whole every 250 frames (``target_period_frames``), and one
gradient step is taken per frame in fours.

**Observation**: the perceived blob and the break-beam, ``(detected, x / 320, y / 240, beam)``
(``x`` and ``y`` 0 when nothing is detected). **Reward**: −1 a frame; an episode ends in one of
three ways (``OUTCOMES``), the same for every learner: **reached** (reward 0, terminal); **lost**,
the object out of view in studies 1–2 (terminal, reward ``failure_reward(failure_frames, γ)``: the
EN's F, the cost of an outcome with no path to the goal, 600 frames, priced as this learner prices
time, the discounted sum of −1 a frame over F frames, −99.76 at γ = 0.99: losing costs what F more
frames would, and more than any path to the goal); **cut off** by a time limit, where no next
observation is sensed, so the last frame's transition is not stored (bootstrapping from the frame
the action was chosen at would teach a self-loop). **Actions**: indices into the caller's action
list (Table 3's four), a fresh choice every frame (no action repeat: the Zoo's classic-control
settings have none).

ε-greedy is ours, drawn from the ``rng`` passed in: skrl 2.1.1's own draws its random actions
from a copy of the action space's generator made afresh for each draw
(``gymnasium.vector.utils.batch_space``), so every "random" action is the same one. skrl samples
its replay batches from numpy's global generator and its initial weights from its own JAX key:
``seed`` sets both (``skrl.utils.set_seed``) when the learner is made, so a run is the same for
the same seed provided nothing else in the process draws from numpy's global generator (nothing
in expnet does).
"""

from __future__ import annotations

import functools
import logging
from collections.abc import Mapping
from dataclasses import asdict, dataclass, replace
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


@dataclass(frozen=True)
class DQNSettings:
    """How DQN learns: the Zoo's tuned DQN for Acrobot-v1 (rl-baselines3-zoo, ``hyperparams/dqn.yml``)
    run with Stable-Baselines3's DQN algorithm (``stable_baselines3.DQN``'s defaults), each field's
    source beside it. ``as_data()`` records them, with the target's lag in frames."""

    hidden: tuple[int, ...] = (256, 256)  # Zoo: net_arch [256, 256], ReLU
    learning_rate: float = 6.3e-4  # Zoo (Adam)
    batch_size: int = 128  # Zoo
    memory_size: int = 50_000  # Zoo: buffer_size
    learning_starts: int = 128  # Zoo: 0; skrl samples no batch from a memory holding less than one
    discount: float = 0.99  # Zoo: gamma
    train_freq: int = 4  # Zoo: a training round every 4 frames …
    gradient_steps: int = 4  # … of as many gradient steps as frames since the last (Zoo: −1)
    target_period_frames: int = 250  # Zoo: target_update_interval, in frames (SB3 counts steps)
    tau: float = 1.0  # SB3: the target copied whole (a hard update)
    loss: str = "huber"  # SB3: smooth L1 (Huber, δ = 1); or "mse"
    max_grad_norm: float = 10.0  # SB3: the gradient's global norm clipped (0: not clipped)
    double: bool = False  # SB3 and the Zoo: DQN's own target (True: double DQN's)
    explore_fraction: float = 0.12  # Zoo: ε falls linearly over this share of the budget …
    initial_epsilon: float = 1.0  # SB3 …
    final_epsilon: float = 0.1  # … to this (Zoo)

    def __post_init__(self) -> None:
        if self.loss not in LOSSES:
            raise ValueError(f"loss {self.loss!r}: one of {', '.join(LOSSES)}")
        if self.train_freq < 1 or self.gradient_steps < 1 or not 0.0 < self.tau <= 1.0:
            raise ValueError("train_freq and gradient_steps must be at least 1, and tau in (0, 1]")
        updates = self.target_period_frames * self.gradient_steps / self.train_freq
        if updates < 1 or updates != int(updates):
            raise ValueError(
                f"a target update every {self.target_period_frames} frames is not a whole number of "
                f"gradient steps at {self.gradient_steps} every {self.train_freq} frames"
            )

    @property
    def updates_per_frame(self) -> float:
        """Gradient steps per frame of experience (the replay ratio)."""
        return self.gradient_steps / self.train_freq

    @property
    def target_updates(self) -> int:
        """Gradient steps between target updates: skrl's ``target_update_interval``."""
        return round(self.target_period_frames * self.updates_per_frame)

    @property
    def target_lag_frames(self) -> float:
        """How long the target lags the network, in frames: the period of a hard copy, or the time
        constant of Polyak averaging by ``tau`` every ``target_period_frames`` (period ÷ τ)."""
        return self.target_period_frames / self.tau

    def describe(self) -> str:
        """One line: the network, the batch, the rates and the target."""
        net = (
            "×".join(str(h) for h in self.hidden)
            if len(set(self.hidden)) > 1
            else f"{len(self.hidden)}×{self.hidden[0]}"
        )
        kind = "double DQN" if self.double else "DQN"
        clip = f", gradient norm clipped at {self.max_grad_norm:g}" if self.max_grad_norm > 0 else ""
        return (
            f"skrl's {kind} (JAX): {net} ReLU, batch {self.batch_size}, lr {self.learning_rate:g}, "
            f"discount {self.discount:g}, {self.updates_per_frame:g} gradient steps a frame, the target "
            f"{'copied' if self.tau == 1 else f'averaged by τ = {self.tau:g}'} every {self.target_period_frames} "
            f"frames, {self.loss} loss{clip}"
        )

    def as_data(self) -> dict[str, Any]:
        """Every setting, and the derived replay ratio and target lag, as JSON data."""
        data = asdict(self)
        data["hidden"] = list(self.hidden)
        data.update(updates_per_frame=self.updates_per_frame, target_lag_frames=self.target_lag_frames)
        return data


LOSSES = ("huber", "mse")

SOURCES = {  # where each of DQNSettings' values comes from (docs/paper.md's table is made from these)
    "hidden": "Zoo (`net_arch: [256, 256]`)",
    "learning_rate": "Zoo",
    "batch_size": "Zoo",
    "memory_size": "Zoo (`buffer_size`)",
    "learning_starts": "Zoo's 0; skrl samples no batch from a memory holding less than one",
    "discount": "Zoo (`gamma`)",
    "train_freq": "Zoo (`train_freq: 4`)",
    "gradient_steps": "Zoo (`gradient_steps: -1`: as many as frames since the last round)",
    "target_period_frames": "Zoo (`target_update_interval: 250`; SB3 counts it in steps)",
    "tau": "SB3 (`tau: 1.0`, a hard copy)",
    "loss": "SB3 (smooth L1)",
    "max_grad_norm": "SB3 (`max_grad_norm`)",
    "double": "SB3 and the Zoo: DQN's own target",
    "explore_fraction": "Zoo (`exploration_fraction`)",
    "initial_epsilon": "SB3 (`exploration_initial_eps`)",
    "final_epsilon": "Zoo (`exploration_final_eps`)",
}


def fine_tuning(settings: DQNSettings) -> DQNSettings:
    """``settings`` for a learner started from weights it was given: ε starts at its floor and the
    updates as soon as a batch is in memory (it exploits what it was given)."""
    return replace(settings, initial_epsilon=settings.final_epsilon, learning_starts=settings.batch_size)


# the settings 0.14 and before used: skrl's DQN_CFG defaults with an update every 4 frames, which
# averages the target by τ = 0.005 every 10 updates, a lag of 8,000 frames (13 robot minutes)
SKRL_DEFAULTS = DQNSettings(
    hidden=(64, 64), learning_rate=1e-3, batch_size=64, memory_size=100_000, learning_starts=1000,
    train_freq=4, gradient_steps=1, target_period_frames=40, tau=0.005, loss="mse", max_grad_norm=0.0,
    explore_fraction=0.1, final_epsilon=0.05,
)  # fmt: skip


class DQNLearner:
    """skrl's DQN over a discrete action list, learning by ``settings`` (see the module docstring).

    Args:
        n_actions: how many actions (the caller maps indices to motor commands).
        rng: the ε-greedy choices.
        seed: seeds skrl's generators (replay sampling, initial weights).
        budget_frames: the learning budget, in frames: ε's schedule is a fraction of it.
        size: the observation's length (``SIZE``; more for a goal-conditioned observation).
        settings: how it learns (``DQNSettings()``); keyword ``overrides`` replace single fields.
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
        settings: DQNSettings | None = None,
        failure_frames: float = 600.0,
        **overrides: Any,
    ) -> None:
        import gymnasium
        from skrl import config, logger
        from skrl.agents.jax.dqn import DQN_CFG
        from skrl.utils import set_seed
        from skrl.utils.model_instantiators.jax import deterministic_model

        s = replace(settings or DQNSettings(), **overrides)
        # skrl's default device is "cuda:0": without CUDA it warns, then falls back to the CPU
        config.jax.device = "cpu"
        level = logger.level
        logger.setLevel(logging.WARNING)  # set_seed logs the seed, ours, at every learner
        try:
            set_seed(seed)
        finally:
            logger.setLevel(level)
        self.settings, self.budget = s, max(1, int(budget_frames))
        observations = gymnasium.spaces.Box(-1.0, 2.0, (size,), np.float32)
        actions = gymnasium.spaces.Discrete(n_actions)
        network = [{"name": "net", "input": "OBSERVATIONS", "layers": list(s.hidden), "activations": "relu"}]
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
        self.discount = s.discount
        self._decay = max(1.0, s.explore_fraction * self.budget)
        self.initial_epsilon, self.final_epsilon = s.initial_epsilon, s.final_epsilon
        cfg = DQN_CFG(
            learning_starts=s.learning_starts, update_interval=s.train_freq, gradient_steps=s.gradient_steps,
            learning_rate=s.learning_rate, batch_size=s.batch_size, discount_factor=s.discount,
            polyak=s.tau, target_update_interval=s.target_updates,
        )  # fmt: skip
        self.agent = _agent_class()(
            models=models,
            memory=in_place_memory(s.memory_size),
            observation_space=observations,
            action_space=actions,
            device="cpu",
            cfg=cfg,
        )
        self.agent.init()
        self.agent.learn_as(s)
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
        return int(self.agent.greedy(obs[None, :]))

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


def _td_step(
    act: Any, target_act: Any, transformation: Any, opt_state: Any, params: Any, target_params: Any,
    inputs: Any, next_inputs: Any, actions: Any, rewards: Any, terminated: Any, discount: float, loss: str,
    double: bool,
) -> Any:  # fmt: skip
    """One step of the optimiser (``transformation``, skrl's optax chain) down the TD loss's gradient
    (``_td_grad``): the new optimiser state and parameters."""
    import optax

    grad = _td_grad(act, target_act, params, target_params, inputs, next_inputs, actions, rewards,
                    terminated, discount, loss, double)  # fmt: skip
    updates, opt_state = transformation.update(grad, opt_state, params)
    return opt_state, optax.apply_updates(params, updates)


def _td_grad(
    act: Any, target_act: Any, params: Any, target_params: Any, inputs: Any, next_inputs: Any, actions: Any,
    rewards: Any, terminated: Any, discount: float, loss: str, double: bool,
) -> Any:  # fmt: skip
    """One gradient of the TD loss: the target from the target network's values of the next
    observation (at the network's own best action when ``double``), Huber or squared error."""
    import jax
    import jax.numpy as jnp

    next_target = target_act(next_inputs, role="target_q_network", params=target_params)[0]
    rows = jnp.arange(next_target.shape[0])
    if double:
        best = jnp.argmax(act(next_inputs, role="q_network", params=params)[0], axis=-1)
        next_value = next_target[rows, best].reshape(-1, 1)
    else:
        next_value = jnp.max(next_target, axis=-1, keepdims=True)
    target = (rewards + discount * jnp.logical_not(terminated) * next_value).reshape(-1)

    def td_loss(p: Any) -> Any:
        error = act(inputs, role="q_network", params=p)[0][rows, actions.reshape(-1)] - target
        if loss == "huber":  # δ = 1: ½e² within ±1, |e| − ½ beyond
            size = jnp.abs(error)
            return jnp.where(size <= 1.0, 0.5 * error**2, size - 0.5).mean()
        return (error**2).mean()

    return jax.grad(td_loss)(params)


def _best(act: Any, params: Any, observations: Any) -> Any:
    """The index of the highest value of each observation (``DQN.act`` without exploration)."""
    import jax.numpy as jnp

    return jnp.argmax(act({"observations": observations}, role="q_network", params=params)[0], axis=-1)


@functools.cache
def _agent_class() -> type:
    """The skrl DQN with its update step ours (``_td_grad``): the loss, the gradient's clip and double
    DQN's target as ``DQNSettings`` say; sampling, the optimiser's step and the target's update
    skrl's own. The target network's values are computed inside the jitted step, and the greedy
    action by one jitted call: each is one dispatch instead of one per operation."""
    import jax
    from skrl.agents.jax.dqn import DQN
    from skrl.resources.optimizers.jax import Adam

    step = jax.jit(_td_step, static_argnames=("act", "target_act", "transformation", "loss", "double"))
    best = jax.jit(_best, static_argnames=("act",))

    class Agent(DQN):
        def learn_as(self, settings: DQNSettings) -> None:
            self.loss_name, self.double = settings.loss, settings.double
            self.optimizer = Adam(
                model=self.q_network, lr=settings.learning_rate, grad_norm_clip=settings.max_grad_norm
            )

        def greedy(self, observations: Any) -> int:
            return int(best(self.q_network.act, self.q_network.state_dict.params, observations)[0])

        def update(self, *, timestep: int, timesteps: int) -> None:
            for _ in range(self.cfg.gradient_steps):
                obs, states, actions, rewards, next_obs, next_states, terminated = self.memory.sample(
                    names=self._tensors_names, batch_size=self.cfg.batch_size
                )[0]
                inputs = {"observations": self._observation_preprocessor(obs, train=True),
                          "states": self._state_preprocessor(states, train=True)}  # fmt: skip
                next_inputs = {"observations": self._observation_preprocessor(next_obs, train=True),
                               "states": self._state_preprocessor(next_states, train=True)}  # fmt: skip
                q = self.q_network
                opt_state, params = step(
                    q.act, self.target_q_network.act, self.optimizer.transformation, self.optimizer.state,
                    q.state_dict.params, self.target_q_network.state_dict.params, inputs, next_inputs,
                    actions, rewards, terminated, self.cfg.discount_factor, self.loss_name, self.double,
                )  # fmt: skip
                q.state_dict = q.state_dict.replace(params=params)
                self.optimizer = self.optimizer.replace(state=opt_state)
                self._update_counter += 1
                if not self._update_counter % self.cfg.target_update_interval:
                    self.target_q_network.update_parameters(self.q_network, polyak=self.cfg.polyak)

    return Agent
