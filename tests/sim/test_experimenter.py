import numpy as np

from expnet.robot.perception import BlobDetector
from expnet.sim.experimenter import GRIPPER_HALF_WIDTH, GRIPPER_REACH, Experimenter
from expnet.sim.pioneer import SimPioneer


def test_placements_are_in_view_large_enough_and_clear_of_the_robot():
    robot = SimPioneer(rng=np.random.default_rng(0))
    experimenter = Experimenter(robot, np.random.default_rng(1))
    detector = BlobDetector()
    distances = []
    for _ in range(60):
        blob = experimenter.place()
        frame = robot.sense()
        seen = detector.detect(frame.image)
        assert blob.detected and blob.area >= 500
        assert seen.detected and seen.area >= 450  # the robot's own noisy frame agrees
        assert not frame.break_beam and not robot.world.marker_contacts_robot()
        forward, left = robot.world.marker_in_robot_frame()
        assert not (forward < GRIPPER_REACH + 0.06 and abs(left) < GRIPPER_HALF_WIDTH + 0.06)
        distances.append(forward)
    assert min(distances) < 0.7 and max(distances) > 1.3  # spread over the view


def test_same_seed_same_placements():
    def places(seed):
        robot = SimPioneer(rng=np.random.default_rng(0))
        experimenter = Experimenter(robot, np.random.default_rng(seed))
        return [
            tuple(np.round(robot.world.marker_in_robot_frame(), 9)) for _ in range(5) if experimenter.place()
        ]

    assert places(4) == places(4) and places(4) != places(5)
