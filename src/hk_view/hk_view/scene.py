"""The run as a 3D scene in Foxglove's own schemas (protobuf, from foxglove-sdk): what the live viewer serves and
what the recorder writes into the run's MCAP beside the ROS 2 messages. Imports no rclpy.

Three topics in the graph's namespace, each a Foxglove schema:
- ``scene`` (foxglove.SceneUpdate): the arena's walls and boxes, the goals with their reach circles (the active
  one green, the others grey) and the robot's body in its own frame. Sent at the start, whenever the active goal
  changes, and every ``refresh_steps`` steps, so a viewer that joins or seeks finds it soon.
- ``trace`` (foxglove.SceneUpdate): the robot's path over the last ``trace_steps`` steps, as line strips of
  ``segment_steps`` steps each (entity ``trace/<n>``): a step updates one small segment, and a segment that has
  left the window is deleted by id, so the trace is the last minute whatever the clock the viewer shows.
- ``tf`` (foxglove.FrameTransforms): frame ``base_link`` (the robot, on the ground under its centre) in ``world``
  (the arena), so a 3D panel follows the robot and draws its body at the pose.
"""
from __future__ import annotations

import math
from collections import OrderedDict

from foxglove.messages import (
    ArrowPrimitive,
    Color,
    CubePrimitive,
    CylinderPrimitive,
    FrameTransform,
    FrameTransforms,
    LinePrimitive,
    LinePrimitiveLineType,
    Point3,
    Pose,
    Quaternion,
    SceneEntity,
    SceneEntityDeletion,
    SceneUpdate,
    TextPrimitive,
    Timestamp,
    Vector3,
)

from hk_common.task import TaskConfig
from hk_sim.bodies import Part, body_class
from hk_sim.config import SimConfig

SCENE, TRACE, TF = "scene", "trace", "tf"
SCHEMAS = {SCENE: SceneUpdate, TRACE: SceneUpdate, TF: FrameTransforms}     # topic -> its Foxglove message type
WORLD_FRAME, ROBOT_FRAME = "world", "base_link"

# The scene's colours (r, g, b, a): what the Foxglove messages carry and hk_view.picture's legend names.
RGBA = {"wall": (0.55, 0.55, 0.6, 1.0), "goal": (0.45, 0.45, 0.45, 0.25), "active goal": (0.1, 0.75, 0.25, 0.45),
        "body": (0.85, 0.45, 0.1, 1.0), "limb": (0.15, 0.15, 0.15, 1.0), "path": (0.15, 0.35, 0.9, 1.0),
        "text": (0.0, 0.0, 0.0, 1.0)}
WALL, GOAL, ACTIVE_GOAL, BODY, LIMB, PATH, TEXT = (Color(r=r, g=g, b=b, a=a) for r, g, b, a in RGBA.values())
NO_TURN = Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)


# A cylinder's axis is its z: the turn that lays it along x, y or z.
AXES = {"x": Quaternion(x=0.0, y=math.sqrt(0.5), z=0.0, w=math.sqrt(0.5)),
        "y": Quaternion(x=math.sqrt(0.5), y=0.0, z=0.0, w=math.sqrt(0.5)), "z": NO_TURN}


def robot_parts(name: str) -> dict:
    """The primitives that draw robot ``name`` (the `robot` key) in its own frame, joints at zero: its body's
    parts (hk_sim.bodies.Part), and the height of its top."""
    body = body_class(name)
    out = {"cubes": [], "cylinders": [], "top": body.TOP}
    for part in body.parts():
        out["cubes" if part.shape == "box" else "cylinders"].append(_primitive(part))
    return out


def _primitive(part: Part):
    colour = BODY if part.role == "body" else LIMB
    x, y, z = part.size
    if part.shape == "box":
        return CubePrimitive(pose=_pose(*part.centre), size=Vector3(x=x, y=y, z=z), color=colour)
    return CylinderPrimitive(pose=_pose(*part.centre, AXES[part.axis]), size=Vector3(x=x, y=y, z=z),
                             bottom_scale=1.0, top_scale=1.0, color=colour)


def schema_of(topic: str):
    """(name, encoding, data) of a scene topic's schema, as MCAP and the WebSocket protocol take it."""
    schema = SCHEMAS[topic].get_schema()
    return schema.name, schema.encoding, schema.data


def yaw_quaternion(yaw: float) -> Quaternion:
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))


def stamp(ns: int) -> Timestamp:
    return Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def _pose(x: float, y: float, z: float, rotation: Quaternion = NO_TURN) -> Pose:
    return Pose(position=Vector3(x=x, y=y, z=z), orientation=rotation)


class SceneBuilder:
    """Follows a run's poses and active goal and says, at each ``flush``, what the three topics must send.

    ``add`` takes poses in step order (a live viewer may skip steps; a repeated or older step is ignored)."""

    def __init__(self, sim: SimConfig, task: TaskConfig, trace_steps: int = 600, segment_steps: int = 10,
                 refresh_steps: int = 100):
        if trace_steps < 1 or segment_steps < 1 or refresh_steps < 1:
            raise ValueError("trace_steps, segment_steps and refresh_steps must be positive")
        self.sim, self.task = sim, task
        self.trace_steps, self.segment_steps, self.refresh_steps = trace_steps, segment_steps, refresh_steps
        self.segments: OrderedDict[int, list[tuple[int, float, float]]] = OrderedDict()
        self.dirty: set[int] = set()
        self.deleted: list[int] = []
        self.pose: tuple[int, float, float, float] | None = None
        self.pose_sent = True
        self.active = 0
        self.world_due = True
        self.world_sent_at = None

    @property
    def step(self) -> int | None:
        """The step of the newest pose, None before the first."""
        return None if self.pose is None else self.pose[0]

    def configure(self, task: TaskConfig) -> None:
        """A changed task (the reach radius can change during a run): the goals are drawn again."""
        self.task, self.world_due = task, True

    def refresh(self) -> None:
        """Send the world and the whole trace again at the next flush (a viewer has just subscribed)."""
        self.world_due = True
        self.dirty = set(self.segments)

    def set_active(self, goal: int) -> None:
        if goal != self.active:
            self.active, self.world_due = goal, True

    def add(self, step: int, x: float, y: float, yaw: float) -> None:
        if self.pose is not None and step <= self.pose[0]:
            return
        n = step // self.segment_steps
        point = (step, x, y)
        if self.segments and next(reversed(self.segments)) != n:
            last = next(reversed(self.segments))
            self.segments[last].append(point)       # a segment ends where the next begins: the line is unbroken
            self.dirty.add(last)
        self.segments.setdefault(n, []).append(point)
        self.dirty.add(n)
        while self.segments and self.segments[next(iter(self.segments))][-1][0] < step - self.trace_steps:
            old, _ = self.segments.popitem(last=False)
            self.dirty.discard(old)
            self.deleted.append(old)
        self.pose, self.pose_sent = (step, x, y, yaw), False
        if self.world_sent_at is not None and step - self.world_sent_at >= self.refresh_steps:
            self.world_due = True

    def flush(self, stamp_ns: int) -> list[tuple[str, bytes]]:
        """(topic, encoded message) for what changed since the last flush, stamped ``stamp_ns``."""
        t = stamp(stamp_ns)
        out = []
        if self.world_due:
            out.append((SCENE, SceneUpdate(entities=self.world_entities(t)).encode()))
            self.world_due = False
            self.world_sent_at = self.pose[0] if self.pose else 0
        if self.dirty or self.deleted:
            entities = [self._segment(n, t) for n in sorted(self.dirty)]
            deletions = [SceneEntityDeletion(timestamp=t, id=f"trace/{n}") for n in self.deleted]
            out.append((TRACE, SceneUpdate(entities=entities, deletions=deletions).encode()))
            self.dirty, self.deleted = set(), []
        if not self.pose_sent:
            _, x, y, yaw = self.pose
            out.append((TF, FrameTransforms(transforms=[FrameTransform(
                timestamp=t, parent_frame_id=WORLD_FRAME, child_frame_id=ROBOT_FRAME,
                translation=Vector3(x=x, y=y, z=0.0), rotation=yaw_quaternion(yaw))]).encode()))
            self.pose_sent = True
        return out

    def _segment(self, n: int, t: Timestamp) -> SceneEntity:
        points = [Point3(x=x, y=y, z=0.03) for _, x, y in self.segments[n]]
        return SceneEntity(timestamp=t, frame_id=WORLD_FRAME, id=f"trace/{n}", lines=[LinePrimitive(
            type=LinePrimitiveLineType.LineStrip, pose=_pose(0, 0, 0), thickness=0.08, scale_invariant=False,
            color=PATH, points=points)])

    def world_entities(self, t: Timestamp) -> list[SceneEntity]:
        arena = SceneEntity(timestamp=t, frame_id=WORLD_FRAME, id="arena", cubes=[
            CubePrimitive(pose=_pose(*centre), size=Vector3(x=2 * hx, y=2 * hy, z=2 * hz), color=WALL)
            for centre, (hx, hy, hz) in self.sim.boxes])
        goals = []
        r = self.task.reach_radius
        for i, (gx, gy) in enumerate(self.task.goal_points):
            active = i == self.active
            goals.append(SceneEntity(
                timestamp=t, frame_id=WORLD_FRAME, id=f"goal/{i}",
                cylinders=[CylinderPrimitive(pose=_pose(gx, gy, 0.01), size=Vector3(x=2 * r, y=2 * r, z=0.02),
                                             bottom_scale=1.0, top_scale=1.0, color=ACTIVE_GOAL if active else GOAL),
                           CylinderPrimitive(pose=_pose(gx, gy, 0.25), size=Vector3(x=0.2, y=0.2, z=0.5),
                                             bottom_scale=1.0, top_scale=1.0, color=TEXT)],
                texts=[TextPrimitive(pose=_pose(gx, gy, 0.9), billboard=True, font_size=14.0, scale_invariant=True,
                                     color=TEXT, text=f"goal {i}" + (" (active)" if active else ""))]))
        parts = robot_parts(self.sim.robot)
        top = parts.pop("top")
        body = SceneEntity(
            timestamp=t, frame_id=ROBOT_FRAME, id="robot", frame_locked=True, **parts,
            arrows=[ArrowPrimitive(pose=_pose(0.0, 0.0, top + 0.05), shaft_length=0.6, shaft_diameter=0.08,
                                   head_length=0.25, head_diameter=0.2, color=PATH)])
        return [arena, *goals, body]
