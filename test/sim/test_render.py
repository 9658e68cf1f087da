"""Headless rendering: frames show the configuration, the camera follows the torso."""

import imageio_ffmpeg
import numpy as np
import pytest

from nao_locomotion.model import load_robot_model
from nao_locomotion.sim.render import Renderer, VideoWriter, select_gl_backend

W, H = 160, 120


@pytest.fixture(scope="module")
def renderer():
    with Renderer(W, H) as r:
        yield r


@pytest.fixture(scope="module")
def stance():
    q = load_robot_model().nominal_configuration()
    return q[:3], q[3:7]


def test_frames_show_the_configuration(renderer, stance):
    assert select_gl_backend() in ("egl", "osmesa", "glfw")
    pos, quat = stance
    standing = renderer.frame(pos, quat, {})
    assert standing.shape == (H, W, 3) and standing.dtype == np.uint8
    assert standing.std() > 5  # not a blank image
    again = renderer.frame(pos, quat, {})
    arm_up = renderer.frame(pos, quat, {"LShoulderPitch": -1.5, "RShoulderPitch": -1.5})
    # The same pose renders (almost: reflections settle) the same, another one not.
    same = np.abs(again.astype(int) - standing).mean()
    other = np.abs(arm_up.astype(int) - standing).mean()
    assert same < 0.1
    assert other > 10 * same and other > 0.3


def test_camera_follows_the_robot(renderer, stance):
    pos, quat = stance
    here = renderer.frame(pos, quat, {}).astype(int)
    # 3 m away the robot is still centred: the central region looks about the same,
    # while the floor pattern behind it has moved.
    there = renderer.frame(pos + np.array([3.0, 0.0, 0.0]), quat, {}).astype(int)
    centre = (slice(H // 4, 3 * H // 4), slice(W // 3, 2 * W // 3))
    assert np.abs(here[centre] - there[centre]).mean() < 10


def test_video_writer_makes_a_readable_mp4(renderer, stance, tmp_path):
    path = str(tmp_path / "clip.mp4")
    writer = VideoWriter(path, W, H, fps=10)
    pos, quat = stance
    for k in range(5):
        writer.write(renderer.frame(pos, quat, {"HeadYaw": 0.3 * k}))
    writer.close()
    reader = imageio_ffmpeg.read_frames(path)
    meta = next(reader)
    assert tuple(meta["size"]) == (W, H)
    assert sum(1 for _ in reader) == 5
