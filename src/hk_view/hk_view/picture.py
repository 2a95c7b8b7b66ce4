"""The recorded 3D scene drawn from above with matplotlib: what Foxglove's 3D panel shows of a bag at one moment,
from the bag's scene messages alone (decoded through the schemas recorded with them). For pictures of a run where
no Foxglove app can run. Imports no rclpy."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Polygon, Rectangle
from mcap.reader import make_reader

from .decode import decode
from .scene import RGBA, ROBOT_FRAME, SCENE, TF, TRACE


def scene_at(mcap_file: Path, log_ns: int, namespace: str = "/hk"):
    """The entities shown at log time ``log_ns`` (by id: replaced and deleted as the messages say) and the
    robot's newest transform (None if the file holds no scene)."""
    entities, transform = {}, None
    topics = [f"{namespace}/{name}" for name in (SCENE, TRACE, TF)]
    with open(mcap_file, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(topics=topics, end_time=log_ns + 1):
            msg = decode(schema.name, schema.data, message.data)
            if channel.topic == topics[2]:
                transform = msg.transforms[0]
                continue
            for deletion in msg.deletions:
                entities.pop(deletion.id, None)
            entities.update({e.id: e for e in msg.entities})
    return entities, transform


def _rgba(c) -> tuple[float, float, float, float]:
    return (c.r, c.g, c.b, c.a)


def draw_scene(ax, entities: dict, tf) -> None:
    """Boxes, discs, lines and labels in the world frame; the robot's body and heading at transform ``tf``."""
    x0, y0 = tf.translation.x, tf.translation.y
    yaw = 2 * math.atan2(tf.rotation.z, tf.rotation.w)
    c, s = math.cos(yaw), math.sin(yaw)
    for _, e in sorted(entities.items()):
        if e.frame_id == ROBOT_FRAME:
            for cube in e.cubes:
                hx, hy = cube.size.x / 2, cube.size.y / 2
                corners = [(x0 + c * px - s * py, y0 + s * px + c * py)
                           for px, py in ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))]
                ax.add_patch(Polygon(corners, color=_rgba(cube.color), zorder=5))
            for arrow in e.arrows:            # drawn longer than the body: at the arena's scale it is a dot
                length = 2.5 * (arrow.shaft_length + arrow.head_length)
                ax.annotate("", (x0 + length * c, y0 + length * s), (x0, y0), zorder=6,
                            arrowprops=dict(arrowstyle="-|>", color=_rgba(arrow.color), lw=1.5))
            continue
        for cube in e.cubes:
            p, size = cube.pose.position, cube.size
            ax.add_patch(Rectangle((p.x - size.x / 2, p.y - size.y / 2), size.x, size.y, color=_rgba(cube.color)))
        for cylinder in e.cylinders:
            p = cylinder.pose.position
            ax.add_patch(Circle((p.x, p.y), cylinder.size.x / 2, color=_rgba(cylinder.color)))
        for text in e.texts:
            ax.annotate(text.text, (text.pose.position.x, text.pose.position.y), xytext=(6, 6),
                        textcoords="offset points", fontsize=8)
        for line in e.lines:
            points = np.array([(q.x, q.y) for q in line.points])
            ax.plot(points[:, 0], points[:, 1], "-", color=_rgba(line.color), lw=1.0)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x / m")
    ax.set_ylabel("y / m")
    ax.legend(handles=[Patch(color=RGBA["wall"], label="wall, box"),
                       Patch(color=RGBA["goal"], label="goal: reach circle"),
                       Patch(color=RGBA["active goal"], label="the active goal"),
                       Line2D([], [], color=RGBA["path"], lw=1.0, label="path, the last minute"),
                       Patch(color=RGBA["body"], label="the robot (arrow: its heading)")],
              loc="upper left", bbox_to_anchor=(0.0, -0.12), ncol=3, fontsize=7, frameon=False)
