"""Render a run to a video from its trace: pybullet's software renderer (no display needed), seen from above,
with the trace of the last minute and the active goal's reach circle drawn on top. Imports no rclpy.

The video is made after the run from the recorded poses (the robot is placed at each pose and rendered), so it
costs the run nothing and can be made again from any run directory.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from hk_common.task import TaskConfig

from .bullet import p
from .config import SimConfig
from .world import Simulator

TRAIL_STEPS = 600          # the trace shows the last minute


class TopDownCamera:
    """A fixed camera above the arena centre and the projection of world points to its pixels."""

    def __init__(self, cfg: SimConfig, size: int):
        self.size = size
        height = cfg.arena_size * 1.5
        fov = 2 * math.degrees(math.atan((cfg.arena_size / 2 + 1.0) / height))
        self.view = p.computeViewMatrix((0, 0, height), (0, 0, 0), (0, 1, 0))
        self.proj = p.computeProjectionMatrixFOV(fov, 1.0, 1.0, height + 5.0)
        # pybullet's matrices are column-major.
        self._m = np.array(self.proj).reshape(4, 4).T @ np.array(self.view).reshape(4, 4).T

    def pixels(self, xy: np.ndarray, z: float = 0.0) -> np.ndarray:
        pts = np.c_[xy, np.full(len(xy), z), np.ones(len(xy))] @ self._m.T
        ndc = pts[:, :2] / pts[:, 3:4]
        return np.c_[(ndc[:, 0] + 1) / 2 * self.size, (1 - ndc[:, 1]) / 2 * self.size]

    def render(self, client: int) -> Image.Image:
        _, _, rgba, _, _ = p.getCameraImage(self.size, self.size, self.view, self.proj,
                                            renderer=p.ER_TINY_RENDERER, physicsClientId=client)
        return Image.fromarray(np.reshape(rgba, (self.size, self.size, 4))[:, :, :3].astype(np.uint8))


def render_video(path: Path, cfg: SimConfig, task: TaskConfig, poses: np.ndarray, active_goals: np.ndarray,
                 fps: int = 20, speed: float = 10.0, size: int = 480, title: str = "") -> int:
    """Write ``path`` (.mp4, H.264) from poses (x, y, yaw per control step) and the active goal of each step;
    ``speed`` simulated seconds per video second. Returns the number of frames written."""
    import imageio_ffmpeg
    if len(poses) == 0:
        raise ValueError("no poses to render")
    every = max(1, round(speed / fps / cfg.control_dt))
    goals = np.array(task.goal_points)
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp.mp4")
    writer = imageio_ffmpeg.write_frames(str(tmp), (size, size), fps=fps, quality=7, macro_block_size=16)
    writer.send(None)
    frames, done = 0, False
    try:
        with Simulator(cfg, task.goal_points) as sim:
            sim.reset(0)
            camera = TopDownCamera(cfg, size)
            trail_px = camera.pixels(poses[:, :2])
            ring_px = float(np.ptp(camera.pixels(np.array([[0.0, 0.0], [task.reach_radius, 0.0]]))[:, 0]))
            for k in range(0, len(poses), every):
                x, y, yaw = poses[k]
                p.resetBasePositionAndOrientation(sim.robot, (x, y, sim.body_class.RIDE_HEIGHT),
                                                  p.getQuaternionFromEuler((0, 0, yaw)), physicsClientId=sim.client)
                img = camera.render(sim.client)
                draw = ImageDraw.Draw(img)
                trail = trail_px[max(0, k - TRAIL_STEPS):k + 1]
                if len(trail) > 1:
                    draw.line([tuple(q) for q in trail], fill=(30, 90, 220), width=2)
                gx, gy = camera.pixels(goals[[int(active_goals[k])]])[0]
                draw.ellipse((gx - ring_px, gy - ring_px, gx + ring_px, gy + ring_px), outline=(220, 30, 30), width=3)
                draw.text((8, 8), f"{title}  t = {k * cfg.control_dt:6.1f} s  goal {int(active_goals[k])}",
                          fill=(0, 0, 0))
                writer.send(np.ascontiguousarray(np.asarray(img)))
                frames += 1
        done = True
    finally:
        writer.close()
        if done:
            tmp.replace(path)          # a video is complete or absent, never half-written
        else:
            tmp.unlink(missing_ok=True)
    return frames
