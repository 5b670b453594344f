import numpy as np
import pytest

from expnet.robot.perception import BlobDetector, Vision, hue_degrees, hue_distance
from expnet.robot.protocol import FrameError, Plain

BLUE = (40, 122, 230)  # hue 214°: (240 + 60 · (40 − 122)/190) = 214.1


def floor(h=240, w=320):
    return np.full((h, w, 3), (120, 118, 112), dtype=np.uint8)


def test_rectangle_centroid_and_area():
    img = floor()
    img[100:120, 50:80] = BLUE  # 20 × 30 = 600 px, centre (64.5, 109.5) in pixel-centre coordinates
    blob = BlobDetector().detect(img)
    assert blob.detected and blob.area == 600
    assert (blob.x, blob.y) == pytest.approx((64.5, 109.5))
    assert blob.bbox == (50, 100, 30, 20)


def test_the_500_px_minimum():
    img = floor()
    img[0:20, 0:25] = BLUE  # exactly 500 px
    assert BlobDetector().detect(img).area == 500
    img = floor()
    img[0:1, 0:499] = BLUE  # 499 px
    assert not BlobDetector().detect(img).detected


def test_largest_blob_wins():
    img = floor()
    img[10:40, 10:40] = BLUE  # 900 px
    img[100:140, 200:240] = BLUE  # 1600 px
    blob = BlobDetector().detect(img)
    assert blob.area == 1600 and (blob.x, blob.y) == pytest.approx((219.5, 119.5))


def test_blob_inside_a_hole_is_a_separate_component():
    img = floor()
    img[50:150, 50:150] = BLUE  # a ring of 10000 − 3600 = 6400 px ...
    img[70:130, 70:130] = (120, 118, 112)
    img[90:110, 90:110] = BLUE  # ... around a separate 400 px square
    blob = BlobDetector().detect(img)
    assert blob.area == 6400


@pytest.mark.parametrize(
    "rgb", [(230, 40, 40), (40, 230, 60), (40, 200, 230), (130, 40, 230), (100, 100, 110)]
)
def test_off_hue_colours_are_ignored(rgb):
    img = floor()
    img[50:150, 50:150] = rgb
    assert not BlobDetector().detect(img).detected


def patch_of_hue(hue):
    """A 40 × 40 patch of max 230 (blue), min 40 (red), whose green gives ``hue`` (180° < hue < 240°)
    to within 0.16°: hue = 240 − 60 (g − 40)/190. Saturation 210, value 230."""
    g = round(40 + (240 - hue) * 190 / 60)
    exact = 240 - 60 * (g - 40) / 190
    assert abs(exact - hue) < 0.17
    return np.full((40, 40, 3), (40, g, 230), dtype=np.uint8)


@pytest.mark.parametrize("tolerance", [7.0, 14.0, 20.0])
def test_the_hue_window_is_exactly_the_tolerance_either_side(tolerance):
    """Hues within tolerance − 0.5° of 214° are seen, those beyond tolerance + 0.5° are not, on both
    sides (OpenCV's 8-bit hue alone, in 2° steps, cannot tell them apart)."""
    detector = BlobDetector(hue_tolerance=tolerance)
    for sign in (-1, 1):
        for offset, seen in ((tolerance - 0.5, True), (tolerance + 0.5, False)):
            img = floor()
            img[0:40, 0:40] = patch_of_hue(214 + sign * offset)
            assert detector.detect(img).detected is seen, (tolerance, sign * offset)


def test_the_hue_window_wraps_round_red():
    detector = BlobDetector(hue=2.0, hue_tolerance=10.0)
    for rgb, seen in (((230, 40, 60), True), ((230, 60, 40), True), ((230, 40, 120), False)):
        img = floor()  # hues 353.7°, 6.3° and 334.7°: 8.3° and 4.3° from 2° round red, then 27.3°
        img[0:40, 0:40] = rgb
        assert detector.detect(img).detected is seen, rgb


def test_hue_degrees_by_hand():
    rgb = np.array(
        [[255, 0, 0], [0, 255, 0], [0, 0, 255], [40, 122, 230], [255, 0, 128], [90, 90, 90]], np.uint8
    )
    expected = [0.0, 120.0, 240.0, 240 + 60 * (40 - 122) / 190, 360 - 60 * 128 / 255, 0.0]
    np.testing.assert_allclose(hue_degrees(rgb), expected)
    np.testing.assert_allclose(hue_distance(np.array([350.0, 10.0, 190.0]), 0.0), [10.0, 10.0, 170.0])


def test_a_square_blobs_centre_and_nothing_seen():
    img = floor()
    img[100:130, 100:130] = BLUE
    blob = BlobDetector().detect(img)
    assert blob.detected and blob.x == pytest.approx(114.5) and blob.y == pytest.approx(114.5)
    assert blob.area == 900
    blob = BlobDetector().detect(floor())
    assert not blob.detected and np.isnan(blob.x) and np.isnan(blob.y)


@pytest.mark.parametrize(
    ("image", "fragment"),
    [
        (np.zeros((240, 320), np.uint8), "H×W×3"),
        (np.zeros((240, 320, 4), np.uint8), "H×W×3"),
        (np.zeros((240, 320, 3), np.float32), "uint8"),
        ([[1, 2, 3]], "numpy array"),
    ],
)
def test_bad_frames_are_refused(image, fragment):
    with pytest.raises(FrameError, match=fragment):
        BlobDetector().detect(image)


# --- a simulated camera's Plain: look inside its box alone, only where nothing outside can count --


def test_a_blob_inside_the_plain_box_is_found_as_in_the_whole_image():
    img = floor()
    img[100:120, 50:80] = BLUE
    whole = BlobDetector().detect(img)
    boxed = BlobDetector().detect(img, plain=Plain((40, 90, 60, 40), 30))  # the box's pixels only
    assert boxed == whole  # centroid (64.5, 109.5), area 600 and bbox in the frame's pixels
    assert (boxed.x, boxed.y, boxed.bbox) == (64.5, 109.5, (50, 100, 30, 20))


def test_the_box_alone_is_looked_at_only_when_nothing_outside_can_reach_the_least_saturation():
    img = floor()
    img[10:40, 200:240] = BLUE  # 1,200 px outside the box
    img[150:170, 50:80] = BLUE  # 600 px inside it
    box = (40, 140, 60, 40)
    assert BlobDetector().detect(img, plain=Plain(box, 89)).area == 600  # 89 < 90: the box alone
    assert BlobDetector().detect(img, plain=Plain(box, 90)).area == 1200  # 90 may count: it all
    assert not BlobDetector().detect(img, plain=Plain((0, 0, 0, 0), 0)).detected  # nothing drawn


def test_vision_looks_at_the_box_once_for_every_hue_and_finds_each_hues_blob():
    img = floor()
    img[150:170, 50:80] = BLUE
    img[150:180, 120:140] = (230, 48, 40)  # hue 2.5°: 60 · (48 − 40)/190
    vision = Vision((("blue", BlobDetector()), ("red", BlobDetector(hue=2.0))))
    blue, red = vision.look(img, plain=Plain((40, 140, 110, 45), 60))
    assert (blue.area, blue.x, blue.y) == (600, 64.5, 159.5)
    assert (red.area, red.x, red.y) == (600, 129.5, 164.5)
    assert vision.look(img) == (blue, red)
