import math

import cv2
import numpy as np
import pytest

from expnet.robot.perception import BlobDetector
from expnet.sim.camera import HEIGHT, WIDTH, ProjectionRenderer, camera_frame
from expnet.sim.world import World

POSES = [(0.31, 0.0), (0.5, 0.15), (0.7, -0.2), (1.0, 0.3), (1.2, -0.4), (1.5, 0.0), (0.9, 0.45)]


@pytest.fixture(scope="module")
def world():
    return World()


def blob_at(world, renderer, forward, left):
    world.reset()
    world.place_marker_relative(forward, left)
    return BlobDetector().detect(renderer.render(None))


def test_pinhole_projects_a_floor_point_where_geometry_says(world):
    r = ProjectionRenderer(world, noise=0)
    world.reset()
    origin, R = camera_frame(world.data, r.cam_id)
    # camera 0.55 m up, 0.15 m ahead of the axle, pitched 42° down: a floor point 1.0 m ahead lies
    # atan(0.55 / 0.85) = 32.9° below the horizon, 9.1° above the optical axis: row 119.5 − f tan 9.1°
    p = (np.array([1.0, 0.0, 0.0]) - origin) @ R.T
    u, v = r.pinhole.project(p)
    angle = math.radians(42.0) - math.atan2(0.55, 0.85)
    assert u == pytest.approx(159.5, abs=1e-6)
    assert v == pytest.approx(119.5 - r.pinhole.f * math.tan(angle), abs=0.05)
    assert r.pinhole.f == pytest.approx(120 / math.tan(math.radians(25)))


def test_calibration_floor_from_the_paddles_to_1_5_m(world):
    r = ProjectionRenderer(world, noise=0)
    in_gripper = blob_at(world, r, 0.30, 0.0)
    assert abs(in_gripper.x - 159.5) < 2 and in_gripper.bbox[1] + in_gripper.bbox[3] == HEIGHT
    far = blob_at(world, r, 1.5, 0.0)
    assert far.detected and far.area >= 500
    assert blob_at(world, r, 1.5, 0.35).area >= 500  # towards the edge of the view too


def test_marker_straight_ahead_is_centred(world):
    blob = blob_at(world, ProjectionRenderer(world, noise=0), 0.8, 0.0)
    assert blob.x == pytest.approx(159.5, abs=0.5)


def test_noise_is_seeded_and_real(world):
    r = ProjectionRenderer(world, noise=4)
    world.reset()
    a = r.render(np.random.default_rng(1))
    b = r.render(np.random.default_rng(1))
    c = r.render(np.random.default_rng(2))
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    clean = ProjectionRenderer(world, noise=0).render(None)
    assert 3.5 < np.std(a[:100].astype(float) - clean[:100]) < 4.5  # σ = 4 levels on the floor
    assert a.shape == (HEIGHT, WIDTH, 3) and a.dtype == np.uint8


def mujoco_renderer(world):
    try:
        from expnet.sim.camera.mujoco import MujocoRenderer

        return MujocoRenderer(world)
    except Exception as err:  # no OpenGL here: say why, do not fail
        pytest.skip(f"MuJoCo's OpenGL renderer is unavailable: {err}")


def test_projection_and_mujoco_renderers_agree_on_the_blob_centroid(world):
    ours = ProjectionRenderer(world, noise=0)
    theirs = mujoco_renderer(world)
    try:
        for forward, left in POSES:
            a = blob_at(world, ours, forward, left)
            world.reset()
            world.place_marker_relative(forward, left)
            b = BlobDetector().detect(theirs.render())
            assert a.detected and b.detected, (forward, left)
            assert math.hypot(a.x - b.x, a.y - b.y) < 3.0, (forward, left, a, b)
    finally:
        theirs.close()


# --- Plain: where perception may skip the image ------------------------------------------------


def test_outside_the_plain_box_a_noiseless_image_is_the_floor_whose_saturation_is_24(world):
    # the floor (0.55, 0.53, 0.5) lit at 0.55 + 0.45 · (light · up) = 0.55 + 0.45 / √1.13 = 0.9733:
    # (136.5, 131.5, 124.1), painted (137, 132, 124); OpenCV's saturation 255 · (137 − 124)/137 = 24.2
    r = ProjectionRenderer(world, noise=0)
    world.reset()
    world.place_marker_relative(0.8, 0.2)
    image = r.render(None)
    left, top, width, height = r.plain.box
    outside = np.ones((HEIGHT, WIDTH), dtype=bool)
    outside[top : top + height, left : left + width] = False
    assert outside.any() and (image[outside] == (137, 132, 124)).all()
    assert r.plain.saturation == 24
    blob = BlobDetector().detect(image)  # the marker lies inside the box
    assert left <= blob.bbox[0] and blob.bbox[0] + blob.bbox[2] <= left + width


def test_the_plain_bound_holds_every_noisy_floor_pixel_and_counts_the_background_beyond_the_floor():
    world = World()
    r = ProjectionRenderer(world, noise=4, seed=3)
    world.reset(robot=(0.0, 0.0, 0.0))
    image = r.render(np.random.default_rng(0))
    left, top, width, height = r.plain.box
    saturation = cv2.cvtColor(image, cv2.COLOR_RGB2HSV)[..., 1].astype(int)
    saturation[top : top + height, left : left + width] = -1
    assert 24 < saturation.max() <= r.plain.saturation < 90  # the noise's, below the detector's 90
    inside = r.plain.saturation
    world.reset(robot=(19.0, 0.0, 0.0))  # 1 m from the floor's edge, looking past it
    r.render(np.random.default_rng(0))
    beyond = r._plain_saturation(r._background[0, 0])
    assert r.plain.saturation == max(inside, beyond) and beyond > inside  # darker: more saturated noise


@pytest.mark.parametrize("scene", ["open_floor", "arena", "two_objects"])
def test_perception_in_the_plain_box_finds_the_blobs_of_the_whole_image(scene):
    from expnet.core.params import Params
    from expnet.robot.perception import Vision
    from expnet.sim.pioneer import SimPioneer
    from expnet.studies import two_objects

    rng = np.random.default_rng(11)
    robot = SimPioneer(scene, rng=np.random.default_rng(2))
    vision = two_objects.vision(Params()) if scene == "two_objects" else Vision.of(BlobDetector())
    used = seen = 0
    for k in range(240):
        if k % 40 == 0:
            robot.reset(
                robot=(*rng.uniform(-0.5, 0.5, 2), rng.uniform(-3, 3)), marker=(rng.uniform(0.2, 1.2), 0.0)
            )
        robot.act(float(rng.choice([100.0, 0.0, -100.0])), float(rng.choice([0.0, 8.0, -8.0])))
        frame = robot.sense()
        whole, boxed = vision.look(frame.image), vision.look(frame.image, plain=frame.plain)
        assert boxed == whole or all(
            a.detected is b.detected is False for a, b in zip(whole, boxed, strict=True)
        )
        used += frame.plain.saturation < 90 and frame.plain.box[2] * frame.plain.box[3] < HEIGHT * WIDTH
        seen += whole[0].detected
    assert seen > 20 and used > 100  # the marker in view often, and the box smaller than the image
