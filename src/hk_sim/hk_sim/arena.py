"""The square arena: ground, walls, obstacle boxes and goal markers (visual only)."""
from __future__ import annotations

from .bullet import p
from .config import SimConfig

GOAL_MARKER_RADIUS = 0.5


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


def build_arena(client: int, cfg: SimConfig, goals=()) -> int:
    """Create ground, walls, obstacles and markers at ``goals`` ((x, y) pairs) in ``client``; return the ground's id.

    Every box is a body of its own: one compound body would span the whole arena, so the broad phase would pair
    it with the robot at every step and the narrow phase would test all its boxes (several times slower).
    """
    ground_shape = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client)
    ground = p.createMultiBody(0, ground_shape, physicsClientId=client)
    for centre, half in _boxes(cfg):
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client)
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=(0.55, 0.55, 0.6, 1),
                                     physicsClientId=client)
        p.createMultiBody(0, shape, visual, basePosition=centre, physicsClientId=client)
    marker = p.createVisualShape(p.GEOM_SPHERE, radius=GOAL_MARKER_RADIUS, rgbaColor=(0.1, 0.7, 0.2, 0.8),
                                 physicsClientId=client)
    for gx, gy in goals:
        p.createMultiBody(0, -1, marker, basePosition=(gx, gy, GOAL_MARKER_RADIUS), physicsClientId=client)
    return ground
