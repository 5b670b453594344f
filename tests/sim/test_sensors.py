import math

import numpy as np
import pytest

from expnet.sim.sensors import BreakBeam, Encoders, Laser
from expnet.sim.world import World


@pytest.fixture(scope="module")
def open_floor():
    return World()


@pytest.fixture(scope="module")
def arena():
    return World("arena")


@pytest.mark.parametrize(
    ("forward", "left", "expected"),
    [
        (0.30, 0.0, True),  # against the back plate, across the beam at 0.32 m
        (0.36, 0.03, True),  # still across it (0.04 m off the beam line < radius 0.06)
        (0.39, 0.0, False),  # just past the beam: 0.07 m > radius
        (0.60, 0.0, False),  # well ahead
        (0.32, 0.22, False),  # beside the gripper
    ],
)
def test_break_beam_true_exactly_when_the_object_is_between_the_paddles(open_floor, forward, left, expected):
    open_floor.reset()
    open_floor.place_marker_relative(forward, left)
    assert BreakBeam(open_floor).read() is expected


def test_break_beam_ignores_walls(arena):
    # Robot at x = 0.85 facing east: the east wall's inner face (x = 1.25) lies across the beam (0.85 + 0.32).
    arena.reset(robot=(0.93, 0.0, 0.0), marker=(-0.5, 0.0))
    assert BreakBeam(arena).read() is False


def test_laser_sees_walls_at_their_distance_and_not_the_object(arena):
    arena.reset(robot=(0.0, 0.0, 0.0), marker=(0.0, 0.0))
    arena.place_marker_relative(0.6, 0.0)  # right in front of the laser
    laser = Laser(arena, noise=0.0)
    scan = laser.read()
    ahead = scan[np.argmin(np.abs(laser.angles))]
    left = scan[np.argmin(np.abs(laser.angles - math.pi / 2))]
    assert ahead == pytest.approx(1.25 - 0.18, abs=1e-3)  # laser 0.18 m ahead of the axle
    assert left == pytest.approx(1.25, abs=1e-3)
    assert len(scan) == 668 and laser.angles[0] == pytest.approx(-math.radians(120))


def test_laser_noise_has_its_sigma_and_ranges_beyond_the_maximum_read_the_maximum(arena, open_floor):
    arena.reset(robot=(0.3, -0.2, 0.4), marker=(0.0, 0.0))
    laser = Laser(arena)
    clean = laser.read()
    errors = np.concatenate([laser.read(np.random.default_rng(s)) - clean for s in range(20)])
    assert np.std(errors) == pytest.approx(laser.noise, rel=0.05)  # σ = 0.01 m over 13,360 rays
    assert abs(np.mean(errors)) < 0.001
    # nothing in view on the open floor: true range beyond 4 m, so a noisy reading above 4 m is
    # cut to 4 m: about half the rays read exactly the maximum, the rest a little short of it
    open_floor.reset()
    scan = Laser(open_floor).read(np.random.default_rng(0))
    assert np.mean(scan == 4.0) == pytest.approx(0.5, abs=0.06)
    assert np.mean(4.0 - scan[scan < 4.0]) == pytest.approx(0.01 * math.sqrt(2 / math.pi), rel=0.15)


def test_encoders_measure_the_commanded_motion(open_floor):
    open_floor.reset()
    open_floor.command(100.0, 0.0)
    for _ in range(20):
        open_floor.step()
    v, w = Encoders(open_floor).read()
    assert v == pytest.approx(100.0, abs=2.0) and w == pytest.approx(0.0, abs=0.1)
    open_floor.reset()
    open_floor.command(0.0, -5.0)
    for _ in range(20):
        open_floor.step()
    v, w = Encoders(open_floor).read()
    assert v == pytest.approx(0.0, abs=1.0) and w == pytest.approx(-5.0, abs=0.5)
    noisy = [Encoders(open_floor).read(np.random.default_rng(s))[0] for s in range(200)]
    assert np.std(noisy) == pytest.approx(2.0, rel=0.2)


def test_robot_pushes_the_object(open_floor):
    open_floor.reset(marker=(0.6, 0.0))
    start = open_floor.marker_position()
    open_floor.command(100.0, 0.0)
    for _ in range(80):  # 8 s at 100 mm/s: 0.8 m, the object is met after ~0.3 m
        open_floor.step()
    moved = open_floor.marker_position() - start
    assert moved[0] > 0.3 and abs(moved[1]) < 0.05 and open_floor.marker_upright()
    assert BreakBeam(open_floor).read()  # pushed along in the gripper


def test_front_on_contacts_are_told_from_side_scrapes(open_floor):
    open_floor.reset()
    # 1 mm into the left wheel (outer face at 0.158 + 0.024 = 0.182 m; marker radius 0.06 m)
    open_floor.place_marker_relative(0.0, 0.241)
    assert open_floor.marker_contacts_robot() and not open_floor.marker_contacts_robot(front_only=True)
    open_floor.reset(marker=(0.6, 0.0))
    open_floor.command(100.0, 0.0)
    hit = False
    for _ in range(40):
        open_floor.step()
        hit |= open_floor.marker_contacts_robot(front_only=True)
    assert hit  # driving into it is front-on


def test_with_no_walls_in_the_scene_the_laser_casts_no_rays_and_reads_max_range(open_floor, monkeypatch):
    """The open floor has nothing the laser sees: every range is 4 m, with the same noise draws as
    if it had cast its rays (the generator stays in step)."""
    import mujoco

    from expnet.sim.sensors import Laser

    laser = Laser(open_floor)

    def no_rays(*args):
        raise AssertionError("cast rays at an empty scene")

    a, b = np.random.default_rng(3), np.random.default_rng(3)
    casting = Laser(open_floor)
    casting._anything = True  # cast the rays anyway: none hits anything
    cast = casting.read(b)
    monkeypatch.setattr(mujoco, "mj_multiRay", no_rays)
    assert (laser.read(None) == 4.0).all()
    np.testing.assert_array_equal(laser.read(a), cast)  # the same ranges, the same noise
    assert a.random() == b.random()  # and the generators still in step
