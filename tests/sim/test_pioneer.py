"""The simulated Pioneer as a whole: the run's frame rate is the world's."""

import numpy as np
import pytest

from expnet import Params
from expnet.sim.pioneer import SimPioneer


@pytest.mark.parametrize("hz", [10.0, 20.0, 5.0])
def test_each_frame_advances_one_period_of_the_runs_frame_rate(hz):
    robot = SimPioneer(rng=np.random.default_rng(0), params=Params(frame_rate_hz=hz))
    robot.reset()
    start = robot.world.time
    for _ in range(round(hz)):  # one second of frames, driving forward
        robot.act(100.0, 0.0)
    assert robot.world.dt == pytest.approx(1.0 / hz)
    assert robot.world.time - start == pytest.approx(1.0)
    assert robot.sense().time - start == pytest.approx(1.0)
