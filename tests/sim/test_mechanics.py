"""The robot's answer to one frame's command: what the hand-written bounds and the EN's actions rely on.

Both act a frame at a time: the study-1 bound centres the blob by turns of a frame or a few, and the
EN changes action whenever its experience changes. A change of the physics (timestep, substeps,
solver, contacts) that keeps the held speeds and turn rates can still change these: with a 10 ms
timestep in the scene (tried on a copy, docs/performance.md) a held turn keeps its rate (17.07° in
40 frames against 17.16°), but a frame of turning then a frame of standing turns 1.0° in 40 frames
instead of 8.6°, and seed 0's study-1 bound doubled (8.4 s a run to 16.9 s). The last test fails
there; these tests hold the 5 ms physics to its own numbers.
"""

import math

import pytest

from expnet.sim.world import World

TURN = 5.0  # deg/s, Table 3's turn


def heading_deg(world: World) -> float:
    return math.degrees(world.robot_pose()[2])


def turned(commands: list[tuple[float, float]], frames: int = 40) -> list[float]:
    """The heading change of each frame, from rest, the commands repeated in turn."""
    world = World()
    world.reset(marker=(-3.0, 0.0))
    out, before = [], heading_deg(world)
    for k in range(frames):
        world.command(*commands[k % len(commands)])
        world.step()
        now = heading_deg(world)
        out.append(now - before)
        before = now
    return out


def test_a_held_turn_turns_the_body_a_little_slower_than_the_wheels_say():
    # 5 deg/s is 0.5° a frame; the wheels scrub on the floor as they turn the body, which turns
    # 0.41–0.42° a frame once under way (the encoders read the wheels: 5 deg/s, test_sensors)
    steps = turned([(0.0, TURN)], frames=60)
    assert sum(steps[20:]) / 40 == pytest.approx(0.415, abs=0.01)


def test_turns_of_one_frame_add_up_to_their_share_of_a_held_turn():
    held = sum(turned([(0.0, TURN)]))
    pulsed = sum(turned([(0.0, TURN), (0.0, 0.0)]))  # a frame turning, a frame standing
    assert held == pytest.approx(17.16, abs=0.3)
    assert pulsed / held == pytest.approx(0.5, abs=0.05)  # each pulse turns, and stops, within its frame


def substeps_in_the_air(commands: list[tuple[float, float]], frames: int = 40) -> int:
    """How many physics substeps, from rest, end with neither wheel touching the floor."""
    world = World()
    world.reset(marker=(-3.0, 0.0))
    m, d = world.model, world.data
    wheels = {m.body("left_wheel").id, m.body("right_wheel").id}
    air = 0
    for k in range(frames):
        world.command(*commands[k % len(commands)])
        world.substeps, substeps = 1, world.substeps  # the same ramp and steps, one substep at a time
        for _ in range(substeps):
            world.step()
            air += not any(
                m.geom_bodyid[d.contact[i].geom1] in wheels or m.geom_bodyid[d.contact[i].geom2] in wheels
                for i in range(d.ncon)
            )
        world.substeps = substeps
    return air


def test_held_commands_keep_the_wheels_on_the_floor():
    assert substeps_in_the_air([(100.0, 0.0)]) <= 10  # 8 of 800, all in the start from rest
    assert substeps_in_the_air([(0.0, TURN)]) == 0


@pytest.mark.xfail(
    strict=True, reason="known: the robot hops when its command changes every frame (docs/simulation.md)"
)
def test_commands_that_change_every_frame_keep_the_wheels_on_the_floor():
    assert substeps_in_the_air([(100.0, 0.0), (0.0, 0.0)]) <= 10  # 288 of 800 today
