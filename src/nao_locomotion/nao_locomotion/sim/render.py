"""Headless rendering of NAO configurations to RGB frames (and videos).

Uses MuJoCo's offscreen renderer; ``MUJOCO_GL`` picks the backend and must be set
before ``mujoco`` is first imported: unless the user chose one,
:func:`select_gl_backend` takes ``egl`` when an EGL library is installed and falls
back to ``osmesa`` (software, Debian ``libosmesa6``) otherwise. The backend cannot
change inside a running process, so a failing one is reported with that hint.

The camera follows the robot: it looks at the torso from a fixed distance, azimuth
and elevation (world frame), so a walking robot stays in view.
"""

from __future__ import annotations

import ctypes.util
import os

import numpy as np


def select_gl_backend() -> str:
    """Set ``MUJOCO_GL`` (egl, else osmesa) if unset; return the backend in use."""
    if "MUJOCO_GL" not in os.environ:
        has_egl = ctypes.util.find_library("EGL") is not None
        os.environ["MUJOCO_GL"] = "egl" if has_egl or not ctypes.util.find_library(
            "OSMesa") else "osmesa"
    return os.environ["MUJOCO_GL"]


select_gl_backend()

import mujoco  # noqa: E402  (after choosing the GL backend)

from nao_locomotion.model.robot_model import NOMINAL_JOINT_ANGLES  # noqa: E402
from nao_locomotion.sim.mujoco_model import NaoMjModel  # noqa: E402


class Renderer:
    """Renders NAO at given configurations.

    Args:
        width, height: image size (pixels).
        distance: camera distance from the torso (m).
        azimuth, elevation: camera direction (deg, MuJoCo's free camera; the default
            shows the robot's front-left from slightly above).
        mj: an existing :class:`NaoMjModel` to share (else one is built).
    """

    def __init__(self, width: int = 640, height: int = 480, distance: float = 1.2,
                 azimuth: float = 150.0, elevation: float = -15.0,
                 mj: NaoMjModel | None = None):
        self.mj = mj or NaoMjModel()
        model = self.mj.model
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        try:
            self._renderer = mujoco.Renderer(model, height=height, width=width)
        except Exception as exc:  # GL failures come as several exception types
            raise RuntimeError(
                f"offscreen rendering with MUJOCO_GL={os.environ.get('MUJOCO_GL')} failed "
                f"({exc}); try MUJOCO_GL=osmesa (Debian: libosmesa6)") from exc
        self._data = mujoco.MjData(model)
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.distance = distance
        self.camera.azimuth = azimuth
        self.camera.elevation = elevation
        self._scene_option = mujoco.MjvOption()
        # The visual geoms (group 1) and the floor (group 2); collision twins stay hidden.
        self._scene_option.geomgroup[:] = [0, 1, 1, 0, 0, 0]
        self._scene_option.sitegroup[:] = 0

    def frame(self, base_pos, base_quat_xyzw, joint_positions: dict[str, float]) -> np.ndarray:
        """RGB image (height, width, 3) uint8 of the robot at that configuration.

        ``base_pos``: torso position (m, world); ``base_quat_xyzw``: torso orientation;
        ``joint_positions``: rad by joint name (missing joints take the nominal pose).
        """
        qpos = self.mj.qpos(base_pos, base_quat_xyzw, joint_positions,
                            default=NOMINAL_JOINT_ANGLES)
        return self.frame_qpos(qpos)

    def frame_qpos(self, qpos: np.ndarray) -> np.ndarray:
        """RGB image of a MuJoCo qpos (what the simulator holds)."""
        self._data.qpos[:] = qpos
        mujoco.mj_kinematics(self.mj.model, self._data)
        self.camera.lookat[:] = [qpos[0], qpos[1], max(qpos[2] - 0.1, 0.15)]
        self._renderer.update_scene(self._data, camera=self.camera,
                                    scene_option=self._scene_option)
        return self._renderer.render().copy()

    def close(self) -> None:
        self._renderer.close()

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class VideoWriter:
    """Writes RGB frames to an MP4 (H.264) or GIF file through imageio-ffmpeg."""

    def __init__(self, path: str, width: int, height: int, fps: float):
        import imageio_ffmpeg

        codec = "gif" if path.lower().endswith(".gif") else "libx264"
        self._writer = imageio_ffmpeg.write_frames(
            path, (width, height), fps=fps, codec=codec, macro_block_size=1,
            pix_fmt_out="rgb8" if codec == "gif" else "yuv420p")
        self._writer.send(None)

    def write(self, frame: np.ndarray) -> None:
        self._writer.send(np.ascontiguousarray(frame))

    def close(self) -> None:
        self._writer.close()
