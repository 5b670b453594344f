import math

import numpy as np
import pytest

from expnet import Behaviour, ExperienceNetwork, Mode, Params, exploration_weights, goal

HAPTIC = goal(haptic=True)


def half_chance_network():
    # From 0, links 100 → goal 1 and 110 → dead 2: P(goal | 0) = 1 / (1 + e^(−100/750)) = 0.53329
    # (Eq. 6 as printed: no weight for unseen outcomes)
    net = ExperienceNetwork.pioneer(Params(unseen_outcomes=0.0))
    for i in range(3):
        net.add_experience({"detected": True, "x": 50.0 * i, "y": 0.0, "haptic": i == 1})
    net.add_link(0, 1, (100.0, 0.0), 1, 1)
    net.add_link(0, 2, (110.0, 0.0), 1, 1)
    return net


def test_follow_frequency_is_p_goal():
    net = half_chance_network()
    p = 1 / (1 + math.exp(-100 / 750))
    b = Behaviour(net, HAPTIC, np.random.default_rng(3))
    follows = 0
    n = 4000
    for _ in range(n):
        follows += b.step(0).mode is Mode.FOLLOW
        b.step(2)  # a change of experience makes the next step at 0 decide again
    # binomial σ = sqrt(p(1 − p)/n) = 0.0079; allow 4σ
    assert abs(follows / n - p) < 0.032


def test_following_performs_a_star():
    net = half_chance_network()
    b = Behaviour(net, HAPTIC, np.random.default_rng(0))
    decisions = [b.step(0) for _ in range(1)] + [b.step(2) for _ in range(1)]
    for _ in range(50):
        d = b.step(0)
        b.step(2)
        if d.mode is Mode.FOLLOW:
            assert d.motor == (100.0, 0.0) and d.link == 0
            break
    else:
        pytest.fail("never followed")
    assert decisions[1].mode is Mode.EXPLORE  # a dead end has P = 0: always explore


def test_exploration_weights_prefer_less_performed_actions():
    # 1/(1 + c) for c = 0, 1, 3, 0 → 1, 1/2, 1/4, 1 over a total of 2.75
    np.testing.assert_allclose(
        exploration_weights([0, 1, 3, 0]), [1 / 2.75, 0.5 / 2.75, 0.25 / 2.75, 1 / 2.75]
    )


def test_least_performed_exploration_rarely_repeats_the_first_action():
    # After one start of action a, weights are 1/2 for a and 1 for the other three:
    # P(repeat) = 0.5 / 3.5 = 1/7 (uniform would repeat 1/4 of the time).
    b = Behaviour(ExperienceNetwork.pioneer(), None, np.random.default_rng(1))
    n, repeats = 4000, 0
    for e in range(n):
        first = b.step(2 * e).motor
        b.step(-1)
        repeats += b.step(2 * e).motor == first
        b.step(-1)
    assert abs(repeats / n - 1 / 7) < 0.025  # σ = 0.0055


def test_uniform_exploration_is_the_random_control():
    b = Behaviour(ExperienceNetwork.pioneer(), HAPTIC, np.random.default_rng(1), exploration="uniform")
    motors = set()
    for _ in range(100):
        motors.add(b.step(0).motor)
        b.step(1)
    assert motors == set(Params().actions)


def test_timeout_redecides_after_50_frames_in_the_same_experience():
    b = Behaviour(ExperienceNetwork.pioneer(), None, np.random.default_rng(0))
    for _ in range(150):  # frames 1–50, 51–100, 101–150: three decisions
        b.step(7)
    assert sum(b.started.values()) == 3
    b.step(7)
    assert sum(b.started.values()) == 4


def test_reset_forces_a_new_decision():
    b = Behaviour(ExperienceNetwork.pioneer(), None, np.random.default_rng(0))
    b.step(7)
    b.reset()
    b.step(7)
    assert sum(b.started.values()) == 2


def test_same_seed_same_decisions():
    def run(seed):
        b = Behaviour(half_chance_network(), HAPTIC, np.random.default_rng(seed))
        return [(b.step(i % 3).motor) for i in range(60)]

    assert run(5) == run(5)


def test_the_behaviour_plans_again_only_when_links_or_goals_change():
    """A decision with the links and the goal experiences unchanged reuses the last plan (it would
    be the same); a consolidated link updates it, and a new goal experience makes a new one."""
    net = ExperienceNetwork.pioneer()
    a = {"detected": True, "x": 100.0, "y": 100.0, "haptic": False}
    b = {"detected": True, "x": 100.0, "y": 200.0, "haptic": True}
    net.observe(a, (0.0, 0.0))
    net.observe(b, (100.0, 0.0))  # a link a → b
    target = goal(haptic=True)
    behaviour = Behaviour(net, target, np.random.default_rng(0), Params())
    hows, plans = [], []
    for change in (None, None, "stay", "consolidate", "goal"):
        if change == "stay":  # a frame in b: b consolidated (Eq. 2), no link
            net.observe({**b, "y": 203.0}, (0.0, 0.0))
        elif change == "consolidate":
            net.break_chain()
            net.observe(a, (0.0, 0.0))
            net.observe(b, (100.0, 0.0))
        elif change == "goal":
            net.add_experience({"detected": True, "x": 10.0, "y": 10.0, "haptic": True})
        behaviour.reset()
        behaviour.step(0)
        hows.append(behaviour.planner.how)
        plans.append(behaviour.plan())
    assert hows == ["full", "kept", "kept", "updated", "full"]
    assert plans[0] is plans[1] is plans[2] and plans[3] is not plans[2]


def corridor(params, arrivals=20, seed=0):
    """A deterministic corridor: one continuous position (variance 20) and a ``home`` flag at 100;
    each frame moves ±3. Every run starts at 10 (a walk of 30 frames) and ends at home. Returns
    the network, the plan and each run's frames."""
    from expnet.core.spec import Continuous, MotorSpec, SensorSpec

    sensor = SensorSpec(flags=("home",), continuous=(Continuous("position", 20.0),))
    net = ExperienceNetwork(sensor, MotorSpec((Continuous("v", 1.0),)), params)
    behaviour = Behaviour(
        net, goal(home=True), np.random.default_rng(seed), params, actions=((3.0,), (-3.0,))
    )
    frames = []
    for _ in range(arrivals):
        position, motor, t = 10.0, (0.0,), 0
        net.break_chain()
        behaviour.reset()
        while True:
            e = net.observe({"home": position >= 100.0, "position": position}, motor)
            if position >= 100.0:
                break
            motor = behaviour.step(e).motor
            position = min(max(position + motor[0], 0.0), 100.0)
            t += 1
        frames.append(t)
    return net, behaviour.plan(), frames


def start_of(net):
    return net.recognised({"home": False, "position": 10.0})


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_in_a_world_whose_outcomes_repeat_a_well_trodden_path_is_followed(seed):
    # the defaults: T over the outcomes seen is the walk's 30 frames, and P(goal) keeps only the
    # first step's unseen share, 1/(n + 1) after n traversals: near 1 after 20 arrivals
    net, plan, frames = corridor(Params(), seed=seed)
    assert (
        max(frames[-5:]) <= 36 and sum(frames[-5:]) <= 5 * 33
    )  # the last runs walk home (a step aside at most)
    assert plan.p_goal(start_of(net)) > 0.9
    assert plan.time_to_goal(start_of(net)) == pytest.approx(30.0, rel=0.1)
    # with Good–Turing's share (0 once every outcome has repeated), P(goal) is 1 and every walk straight
    net, plan, frames = corridor(Params(unseen_share="good-turing"), seed=seed)
    assert frames[-5:] == [30] * 5 and plan.p_goal(start_of(net)) == pytest.approx(1.0)


def test_a_share_counted_at_every_step_keeps_a_well_trodden_path_in_doubt():
    # 0.4's reading: a unit prior at every one of the 30 steps multiplies; the walk is known, yet
    # P(goal) stays near one half and T counts F for the unseen shares
    net, plan, _ = corridor(Params(unseen_share="prior", p_goal_unseen="every step", unseen_in_time=True))
    assert plan.p_goal(start_of(net)) < 0.7 and plan.time_to_goal(start_of(net)) > 200
    net, plan, _ = corridor(Params())  # 0.5: counted once, for the first step; T over what was seen
    assert plan.p_goal(start_of(net)) > 0.9 and plan.time_to_goal(start_of(net)) == pytest.approx(
        30.0, abs=1.5
    )
