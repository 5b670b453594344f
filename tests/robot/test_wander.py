import math

import numpy as np
import pytest

from expnet import Params
from expnet.robot.agent import Perceived
from expnet.robot.control import Command
from expnet.robot.protocol import Frame
from expnet.robot.wander import Wander, avoid_walls

ANGLES = np.radians(np.linspace(-120, 120, 241))
P = Params()  # slow from 0.6 m, stop at 0.3 m, turn away at 25 deg/s, clear at ±15° to 1.5 m


def wall_scan(ahead_m, left_m=4.0, right_m=4.0):
    scan = np.full(len(ANGLES), 4.0)
    scan[np.abs(ANGLES) <= math.radians(20)] = ahead_m
    scan[(math.radians(20) < ANGLES) & (math.radians(70) >= ANGLES)] = left_m
    scan[(-math.radians(20) > ANGLES) & (-math.radians(70) <= ANGLES)] = right_m
    return scan


def seen(scan, detected=False):
    frame = Frame(None, False, scan, (0.0, 0.0), 0.0)
    x = 100.0 if detected else math.nan
    return Perceived(frame, {"detected": detected, "x": x, "y": x, "haptic": False}, 0)


class Steer:
    """A controller that always turns right, and counts how often the object was lost."""

    def __init__(self):
        self.lost = 0

    def begin(self):
        pass

    def reached(self, seen):
        return False

    def command(self, seen):
        return Command((0.0, -5.0), "follow")

    def end(self, reached):
        self.lost += reached is True


def test_avoid_walls_on_hand_made_scans():
    assert avoid_walls(wall_scan(2.0), ANGLES, P) == (1.0, 0.0)
    factor, turn = avoid_walls(wall_scan(0.45, left_m=3.0, right_m=0.8), ANGLES, P)
    assert factor == pytest.approx(0.5) and turn == 25.0  # (0.45 − 0.3) / (0.6 − 0.3); more room left
    factor, turn = avoid_walls(wall_scan(0.2, left_m=0.5, right_m=2.0), ANGLES, P)
    assert factor == 0.0 and turn == -25.0


def test_wander_alternates_its_turn_at_random_intervals():
    w = Wander(np.random.default_rng(0), P, ANGLES)
    commands = [w.command(seen(wall_scan(4.0))) for _ in range(600)]
    assert all(c.motor[0] == 100.0 and c.mode == "wander" for c in commands)
    turns = [c.motor[1] for c in commands]
    changes = [k for k in range(1, len(turns)) if turns[k] != turns[k - 1]]
    gaps = np.diff(changes)
    assert set(turns) == {5.0, -5.0} and gaps.min() >= 20 and gaps.max() < 60


def test_wander_interval_and_turn_come_from_params():
    p = Params(wander_min_frames=5, wander_max_frames=6, wander_turn=2.0)
    w = Wander(np.random.default_rng(1), p, ANGLES)
    turns = [w.command(seen(wall_scan(4.0))).motor[1] for _ in range(30)]
    changes = [k for k in range(1, len(turns)) if turns[k] != turns[k - 1]]
    assert set(turns) == {2.0, -2.0} and set(np.diff(changes)) == {5}


def test_the_steering_controller_drives_while_the_object_is_seen_and_avoidance_overrides():
    steer = Steer()
    w = Wander(np.random.default_rng(0), P, ANGLES, steer)
    c = w.command(seen(wall_scan(3.0), detected=True))
    assert c == Command((0.0, -5.0), "follow") and w.direction == -1  # it steers the wander too
    c = w.command(seen(wall_scan(0.45, left_m=3.0, right_m=0.8)))
    assert steer.lost == 1  # the object left the view: the steering controller's goal
    assert c.mode == "avoid" and c.motor == pytest.approx((50.0, 25.0))  # overrides the turn, slows
    assert w.command(seen(wall_scan(1.2))).motor[1] == 25.0  # turns until clear to 1.5 m at ±15°
    c = w.command(seen(wall_scan(2.0), detected=True))
    assert c.mode == "follow" and w.avoiding == 0 and w.hold == P.avoid_hold_frames  # clear at last
    for _ in range(P.avoid_hold_frames):  # then the wander drives on (the hold) before the steering may steer
        assert w.command(seen(wall_scan(4.0), detected=True)).mode == "hold"
    assert w.command(seen(wall_scan(4.0), detected=True)).mode == "follow"


def test_the_hold_after_a_wall_turn_is_its_own_driver():
    """While the wander holds the steering off after a wall turn, its commands say so ("hold") when
    the steering would have driven (the object in view); with nothing to hold off they are the
    wander's."""
    import numpy as np

    from expnet.robot.agent import Perceived
    from expnet.robot.control import Command
    from expnet.robot.protocol import Frame
    from expnet.robot.wander import Wander

    class Steer:
        def begin(self):
            pass

        def reached(self, seen):
            return False

        def command(self, seen):
            return Command((100.0, 0.0), "follow")

        def end(self, reached):
            pass

    params = Params()
    angles = np.linspace(-1.5, 1.5, 31)
    open_floor = Frame(None, False, np.full(31, 5.0), (0.0, 0.0), 0.0)
    wander = Wander(np.random.default_rng(0), params, angles, Steer())
    wander.hold = 2
    seen = Perceived(open_floor, {"detected": True, "x": 100.0, "y": 100.0, "haptic": False}, 0)
    unseen = Perceived(open_floor, {"detected": False, "x": 0.0, "y": 0.0, "haptic": False}, 0)
    assert [wander.command(seen).mode for _ in range(3)] == ["hold", "hold", "follow"]
    wander.hold = 1
    assert wander.command(unseen).mode == "wander"


class Turn(Steer):
    """A controller that turns at ``w`` deg/s while driving forward."""

    def __init__(self, w):
        super().__init__()
        self.w = w

    def command(self, seen):
        return Command((100.0, self.w), "follow")


def test_the_steer_hand_over_lets_the_en_turn_away_from_the_wall_but_never_towards_it():
    """``avoid_handover="steer"``: a wall at 0.45 m ahead, more room left (the laser turns left at
    +25°/s, speed × 0.5). A steering turn to the left stands, slowed by the laser's factor; one to
    the right, towards the nearer wall, gives way to the laser's turn; and once clear there is no
    hold."""
    p = Params(avoid_handover="steer")
    near_wall = wall_scan(0.45, left_m=3.0, right_m=0.8)
    away = Wander(np.random.default_rng(0), p, ANGLES, Turn(5.0))
    c = away.command(seen(near_wall, detected=True))
    assert c.mode == "follow" and c.motor == pytest.approx((50.0, 5.0))  # (0.45 − 0.3) / (0.6 − 0.3)
    towards = Wander(np.random.default_rng(0), p, ANGLES, Turn(-5.0))
    c = towards.command(seen(near_wall, detected=True))
    assert c.mode == "avoid" and c.motor == pytest.approx((50.0, 25.0))
    towards.command(seen(wall_scan(2.0), detected=True))  # clear at ±15° to 1.5 m: the turn ends
    assert towards.avoiding == 0 and towards.hold == 0
    assert towards.command(seen(wall_scan(4.0), detected=True)) == Command((100.0, -5.0), "follow")


def test_a_turn_until_slow_ends_once_no_wall_is_within_the_slowing_range():
    """``avoid_turn_until="slow"`` ends the turn when the sector ahead (±70°) is free beyond 0.6 m,
    where "clear" waits until ±15° is free to 1.5 m."""
    for until, turning_at_1_2 in (("clear", True), ("slow", False)):
        w = Wander(np.random.default_rng(0), Params(avoid_turn_until=until), ANGLES)
        assert w.command(seen(wall_scan(0.45, left_m=3.0, right_m=0.8))).mode == "avoid"
        assert (w.command(seen(wall_scan(1.2))).mode == "avoid") is turning_at_1_2


def test_an_anchored_object_is_not_pushed():
    """Driven into the arena's object at 200 mm/s for 15 s, the robot pushes it over half a metre;
    anchored (10⁴ × its mass and inertia), it moves under 5 mm and the robot stops against it."""
    from expnet.sim.world import World

    moved = {}
    for anchored in (False, True):
        world = World("arena")
        world.reset(robot=(-0.6, 0.0, 0.0), marker=(0.0, 0.0))
        if anchored:
            world.anchor("marker")
        for _ in range(150):
            world.command(200.0, 0.0)
            world.step()
        moved[anchored] = float(np.hypot(*world.marker_position()[:2]))
    assert moved[False] > 0.5 and moved[True] < 0.005
