"""The square arena: ground, walls, obstacle boxes (one static body) and goal markers (visual only)."""
from __future__ import annotations

import pybullet as p

from .config import SimConfig

GOAL_MARKER_RADIUS = 0.5
WALL_FRICTION = 0.2


def _boxes(cfg: SimConfig) -> list[tuple[tuple[float, float, float], tuple[float, float, float]]]:
    """(centre, half extents) of every wall and obstacle box."""
    half, t, h = cfg.arena_size / 2, cfg.wall_thickness, cfg.wall_height
    outer = half + t
    walls = [((0.0, half + t / 2, h / 2), (outer, t / 2, h / 2)),
             ((0.0, -half - t / 2, h / 2), (outer, t / 2, h / 2)),
             ((half + t / 2, 0.0, h / 2), (t / 2, half, h / 2)),
             ((-half - t / 2, 0.0, h / 2), (t / 2, half, h / 2))]
    oh = cfg.obstacle_height
    obstacles = [((cx, cy, oh / 2), (sx / 2, sy / 2, oh / 2)) for cx, cy, sx, sy in cfg.obstacle_boxes]
    return walls + obstacles


def build_arena(client: int, cfg: SimConfig) -> tuple[int, int]:
    """Create ground and arena in ``client``; return (ground id, arena id). The arena is one static body so that
    a single contact query tells whether the robot touches any wall or obstacle."""
    ground_shape = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client)
    ground = p.createMultiBody(0, ground_shape, physicsClientId=client)
    p.changeDynamics(ground, -1, lateralFriction=1.0, physicsClientId=client)
    boxes = _boxes(cfg)
    shape = p.createCollisionShapeArray([p.GEOM_BOX] * len(boxes), halfExtents=[b[1] for b in boxes],
                                        collisionFramePositions=[b[0] for b in boxes], physicsClientId=client)
    visual = p.createVisualShapeArray([p.GEOM_BOX] * len(boxes), halfExtents=[b[1] for b in boxes],
                                      visualFramePositions=[b[0] for b in boxes],
                                      rgbaColors=[(0.55, 0.55, 0.6, 1)] * len(boxes), physicsClientId=client)
    arena = p.createMultiBody(0, shape, visual, physicsClientId=client)
    # Smooth walls: a robot pressed against one can still turn away or slide along it.
    p.changeDynamics(arena, -1, lateralFriction=WALL_FRICTION, physicsClientId=client)
    marker = p.createVisualShape(p.GEOM_SPHERE, radius=GOAL_MARKER_RADIUS, rgbaColor=(0.1, 0.7, 0.2, 0.8),
                                 physicsClientId=client)
    for gx, gy in cfg.goal_points:
        p.createMultiBody(0, -1, marker, basePosition=(gx, gy, GOAL_MARKER_RADIUS), physicsClientId=client)
    return ground, arena
