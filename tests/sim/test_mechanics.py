"""The robot's answer to one frame's command: what the hand-written bounds and the EN's actions rely on.

Both act a frame at a time: the study-1 bound centres the blob by turns of a frame or a few, and the
EN changes action whenever its experience changes. A change of the physics (timestep, substeps,
solver, contacts, servos) that keeps the held speeds and turn rates can still change these. Before
0.13 the wheel servos were stiffer than the 5 ms step could follow and the "frictionless" caster
took the floor's friction: a frame forward then a frame standing, in turn, moved the robot 13 mm
backwards in 40 frames, with both wheels off the floor at the end of 288 of the 800 substeps; and
with a 10 ms step (tried on a copy) one-frame turns turned 1.0° in 40 frames instead of 8.6°.
docs/simulation.md says what changed.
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
    # 5 deg/s is 0.5° a frame; the wheels turn at it (the servos' integral action; the encoders
    # read 5 deg/s, test_sensors), and their 48 mm wide treads scrub: the body turns 0.48–0.49°
    steps = turned([(0.0, TURN)], frames=60)
    assert sum(steps[20:]) / 40 == pytest.approx(0.488, abs=0.005)
    assert sum(steps[20:]) / 40 < 0.5


def test_turns_of_one_frame_add_up_to_their_share_of_a_held_turn():
    held = sum(turned([(0.0, TURN)]))  # 20° asked in 40 frames; the start's ramp and the scrub: 19.36°
    pulsed = sum(turned([(0.0, TURN), (0.0, 0.0)]))  # a frame turning, a frame standing
    assert held == pytest.approx(19.36, abs=0.2)
    assert pulsed / held == pytest.approx(0.5, abs=0.05)  # each pulse turns, and stops, within its frame


def advanced_mm(commands: list[tuple[float, float]], frames: int = 40) -> float:
    """How far the axle moves forward from rest, the commands repeated in turn."""
    world = World()
    world.reset(marker=(-3.0, 0.0))
    x = world.robot_pose()[0]
    for k in range(frames):
        world.command(*commands[k % len(commands)])
        world.step()
    return (world.robot_pose()[0] - x) * 1000.0


def test_moves_of_one_frame_add_up_to_their_share_of_a_held_move():
    # 100 mm/s for 40 frames is 400 mm; the set-points reach it within the first frame
    held = advanced_mm([(100.0, 0.0)])
    pulsed = advanced_mm([(100.0, 0.0), (0.0, 0.0)])  # before 0.13: -13 mm
    assert held == pytest.approx(400.0, abs=8.0)
    assert pulsed / held == pytest.approx(0.5, abs=0.05)


def test_the_caster_rolls_without_friction():
    # a contact takes the friction of its higher-priority geom, else the larger of the two: the
    # caster's priority keeps the floor's 1.0 off it, so its contact is a normal force alone
    world = World()
    world.reset(marker=(-3.0, 0.0))
    world.step()
    m, d = world.model, world.data
    caster = m.geom("caster").id
    contacts = [d.contact[i] for i in range(d.ncon) if caster in (d.contact[i].geom1, d.contact[i].geom2)]
    assert len(contacts) == 1 and contacts[0].dim == 1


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
    assert substeps_in_the_air([(100.0, 0.0)]) == 0  # before 0.13: 8 of 800, in the start from rest
    assert substeps_in_the_air([(0.0, TURN)]) == 0


@pytest.mark.parametrize(
    "commands",
    [[(100.0, 0.0), (0.0, 0.0)], [(100.0, 0.0), (0.0, TURN)], [(100.0, 0.0), (-100.0, 0.0)]],
    ids=["forward-stand", "forward-turn", "forward-back"],
)
def test_commands_that_change_every_frame_keep_the_wheels_on_the_floor(commands):
    assert substeps_in_the_air(commands) == 0  # forward-stand before 0.13: 288 of 800
