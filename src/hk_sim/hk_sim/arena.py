"""The square arena: ground, walls, obstacle boxes and goal markers (visual only)."""
from __future__ import annotations

from .bullet import p
from .config import SimConfig

GOAL_MARKER_RADIUS = 0.5


def build_arena(client: int, cfg: SimConfig, goals=()) -> int:
    """Create ground, walls, obstacles and markers at ``goals`` ((x, y) pairs) in ``client``; return the ground's id.

    Every box is a body of its own: one compound body would span the whole arena, so the broad phase would pair
    it with the robot at every step and the narrow phase would test all its boxes (several times slower).
    """
    ground_shape = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client)
    ground = p.createMultiBody(0, ground_shape, physicsClientId=client)
    for centre, half in cfg.boxes:
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client)
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=(0.55, 0.55, 0.6, 1),
                                     physicsClientId=client)
        p.createMultiBody(0, shape, visual, basePosition=centre, physicsClientId=client)
    marker = p.createVisualShape(p.GEOM_SPHERE, radius=GOAL_MARKER_RADIUS, rgbaColor=(0.1, 0.7, 0.2, 0.8),
                                 physicsClientId=client)
    for gx, gy in goals:
        p.createMultiBody(0, -1, marker, basePosition=(gx, gy, GOAL_MARKER_RADIUS), physicsClientId=client)
    return ground
