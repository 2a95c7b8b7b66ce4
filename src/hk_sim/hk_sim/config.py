"""Configuration of the simulated robot and arena (defaults: the authors' experiment). Imports no rclpy and no
pybullet.

SimConfig holds what every body shares (physics, arena, noise, defect, start); the body that `robot` names adds
its own parameters (its Params, hk_sim.bodies). A configuration is of the class that joins the two,
``sim_config_class(robot)``: ``SimConfig(robot="hexapod", servo_torque=12.0)`` and ``build(SimConfig, {...})`` give
one, so a parameters file keeps the body's keys in the simulator's section beside the others.
"""
from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

from hk_common.config import ConfigError, as_dict, build, param
from hk_common.node_params import NodeParams

from .bodies import BODIES, body_class
from .defects import DEFECTS, PAPER_DEFECT
from .defects import check as check_defect
from .engines import CONTACTS, ENGINES

# The boxes of the authors' archived code, a variant (the paper's arena is open, docs/physics.md): centre x,
# centre y, size x, size y of each box; the boxes at (+-10, 0) block the side legs 1->2 and 3->0.
PAPER_OBSTACLES = (-10.0, 0.0, 3.0, 2.0, 10.0, 0.0, 3.0, 2.0, 0.0, -10.0, 2.0, 3.0, 0.0, 10.0, 2.0, 3.0)


DEFAULT_ROBOT = "nimm4"          # the paper's


@dataclass(frozen=True)
class SimConfig:
    robot: str = param(DEFAULT_ROBOT, "the simulated body (hk_sim.bodies; nimm4: the paper's)", choices=tuple(BODIES),
                       read_only=True)
    physics_dt: float = param(0.01, "physics step in s", lo=1e-4, hi=0.1)
    substeps: int = param(10, "physics steps per control step", lo=1, hi=1000)
    arena_size: float = param(32.0, "inner side of the square arena in m", lo=2.0, hi=1000.0)
    wall_thickness: float = param(0.2, "wall thickness in m", lo=0.01, hi=10.0)
    wall_height: float = param(0.5, "wall height in m", lo=0.05, hi=10.0)
    obstacles_on: bool = param(False, "place the obstacle boxes of the authors' archived code (the paper's arena "
                               "is open)")
    obstacles: tuple[float, ...] = param(PAPER_OBSTACLES, "obstacle boxes cx, cy, sx, sy, ... in m",
                                         multiple_of=4)
    obstacle_height: float = param(1.0, "obstacle height in m", lo=0.05, hi=10.0)
    start_x: float = param(0.0, "start position x in m")
    start_y: float = param(0.0, "start position y in m")
    start_yaw: float = param(0.0, "start heading in rad (0 = facing +x)", lo=-3.2, hi=3.2)
    # Contact friction as LpzRobots sets it (docs/physics.md): mu = roughness_1 * roughness_2 and
    # slip = slip_1 + slip_2 for each pair; chassis, ground and walls are the default substance.
    surface_roughness: float = param(0.8, "roughness of chassis, ground and walls (LpzRobots default: 0.8)",
                                     lo=0.0, hi=100.0)
    surface_slip: float = param(0.01, "force-dependent slip of chassis, ground and walls in m/s per N "
                                "(LpzRobots default: 0.01)", lo=0.0, hi=10.0, lo_open=True)
    noise_strength: float = param(0.05, "coloured sensor noise strength sigma (0 = exact)", lo=0.0, hi=10.0)
    noise_tau: float = param(0.1, "noise colour: n += sqrt(tau) sigma U(-1,1) - tau n", lo=0.0, hi=1.0,
                             lo_open=True)
    defect_time: float = param(-1.0, "time in s from which the defect is in force; negative = never")
    defect: str = param(PAPER_DEFECT, "the defect (hk_sim.defects, docs/defects.md; invert: the paper's, the "
                        "defect_motor's command and reading inverted)", choices=tuple(DEFECTS), read_only=True)
    defect_motor: int = param(1, "index of the motor the defect acts on (or whose side it acts on), in the body's "
                              "motor order (nimm4: 1 FR; hexapod: 1 the front right leg's swing)", lo=0)
    defect_strength: float = param(0.0, "the defect's strength where it has one (weak_motor, encoder_scaled, "
                                   "floor_friction: a fraction; heavy_chassis, sensor_noise: a factor); 0 = the "
                                   "defect's own (0.5, 3, 5)", lo=0.0)
    engine: str = param("pybullet", "the physics engine (hk_sim.engines): pybullet, ODE's contacts modelled in "
                        "Python (the paper's runs, every body); mujoco, the wheeled bodies in MuJoCo (docs/engines.md)",
                        choices=tuple(ENGINES), read_only=True)
    contact: str = param("slip", "engine mujoco: slip, ODE's force-dependent slip made with MuJoCo's means (the "
                         "wheels' friction roughness x roughness, mujoco_slip_damping); mujoco, MuJoCo's own "
                         "friction (mujoco_wheel_friction, mujoco_floor_friction)", choices=CONTACTS, read_only=True)
    mujoco_slip_damping: float = param(1.8, "engine mujoco, contact slip: the direct-form damping (1/s) of the "
                                       "wheel-floor contacts' friction dimensions, fitted to ODE's steady turn "
                                       "(docs/engines.md)", lo=0.0, hi=1000.0, lo_open=True, read_only=True)
    mujoco_wheel_friction: float = param(0.6, "engine mujoco, contact mujoco: the wheels' sliding friction (a "
                                         "contact takes the larger of its two geoms')", lo=0.0, hi=10.0,
                                         lo_open=True, read_only=True)
    mujoco_floor_friction: float = param(0.3, "engine mujoco: the sliding friction of floor, walls, boxes and "
                                         "chassis", lo=0.0, hi=10.0, lo_open=True, read_only=True)

    DISCRIMINATOR = "robot"         # the key that chooses the class (hk_common.config.build)

    def __new__(cls, *args, **kwargs):
        return super().__new__(cls.resolve(kwargs) if cls is SimConfig else cls)

    @classmethod
    def resolve(cls, values) -> type:
        """The class of a configuration with these values: SimConfig joined with the named body's Params."""
        return sim_config_class(values.get("robot", DEFAULT_ROBOT))

    def __reduce__(self):
        # The joined classes are made at run time: a copy or a pickle is rebuilt from the values.
        return _rebuilt, (as_dict(self),)

    @property
    def control_dt(self) -> float:
        return self.physics_dt * self.substeps

    @property
    def obstacle_boxes(self) -> list[tuple[float, float, float, float]]:
        if not self.obstacles_on:
            return []
        o = self.obstacles
        return [tuple(o[i:i + 4]) for i in range(0, len(o), 4)]

    @property
    def boxes(self) -> list[tuple[tuple[float, float, float], tuple[float, float, float]]]:
        """(centre, half extents) of every wall and obstacle box, in m: what the world builds and viewers draw."""
        half, t, h = self.arena_size / 2, self.wall_thickness, self.wall_height
        outer = half + t
        walls = [((0.0, half + t / 2, h / 2), (outer, t / 2, h / 2)),
                 ((0.0, -half - t / 2, h / 2), (outer, t / 2, h / 2)),
                 ((half + t / 2, 0.0, h / 2), (t / 2, half, h / 2)),
                 ((-half - t / 2, 0.0, h / 2), (t / 2, half, h / 2))]
        oh = self.obstacle_height
        return walls + [((cx, cy, oh / 2), (sx / 2, sy / 2, oh / 2)) for cx, cy, sx, sy in self.obstacle_boxes]

    @property
    def motors(self) -> tuple[str, ...]:
        """The robot's motor names, as its body defines them."""
        return body_class(self.robot).MOTORS

    def validate(self) -> None:
        if type(self) is not sim_config_class(self.robot):
            raise ConfigError(f"'robot' = {self.robot!r} is not the body of a {type(self).__name__}")
        if self.defect_motor >= len(self.motors):
            raise ConfigError(f"'defect_motor' = {self.defect_motor} is no motor of the {self.robot} (0.."
                              f"{len(self.motors) - 1})")
        check_defect(self.defect, self.defect_motor, self.defect_strength, self.motors)
        if self.engine == "mujoco":
            from .mujoco_world import geometry
            geometry(body_class(self.robot))            # (ConfigError for a body MuJoCo does not build here)
        lacking = DEFECTS[self.defect].physical - body_class(self.robot).DEGRADABLE
        if lacking:
            raise ConfigError(f"'defect' = {self.defect!r} changes the body's {', '.join(sorted(lacking))}, which "
                              f"the {self.robot} does not model")
        half = self.arena_size / 2
        if abs(self.start_x) >= half or abs(self.start_y) >= half:
            raise ConfigError(f"'start_x/start_y': the start at ({self.start_x:g}, {self.start_y:g}) lies outside "
                              f"the arena (inner half-size {half:g} m)")
        for i, (cx, cy, sx, sy) in enumerate(self.obstacle_boxes):
            if sx <= 0 or sy <= 0:
                raise ConfigError(f"'obstacles': box {i} has a non-positive size ({sx:g} x {sy:g})")
            if abs(cx) + sx / 2 > half or abs(cy) + sy / 2 > half:
                raise ConfigError(f"'obstacles': box {i} at ({cx:g}, {cy:g}) reaches outside the arena")
            if abs(self.start_x - cx) < sx / 2 + 0.5 and abs(self.start_y - cy) < sy / 2 + 0.5:
                raise ConfigError(f"'obstacles': box {i} overlaps the start position")


@functools.cache
def sim_config_class(robot: str) -> type[SimConfig]:
    """SimConfig with the fields of body ``robot``'s parameters after its own; ConfigError for an unknown body."""
    params = body_class(robot).Params
    overlap = {f.name for f in dataclasses.fields(params)} & {f.name for f in dataclasses.fields(SimConfig)}
    if overlap:
        raise TypeError(f"body {robot!r}: its parameters {sorted(overlap)} clash with SimConfig's")
    name = f"{robot.capitalize()}SimConfig"
    return dataclasses.make_dataclass(name, [], bases=(params, SimConfig), frozen=True,
                                      namespace={"__module__": __name__, "__qualname__": name})


def all_sim_keys() -> set[str]:
    """Every key a simulator section may hold, for any body."""
    return {f.name for robot in BODIES for f in dataclasses.fields(sim_config_class(robot))}


def _rebuilt(values: dict) -> SimConfig:
    return build(SimConfig, values)


@dataclass(frozen=True)
class SteppingParams(NodeParams):
    """What the node in the simulator's place has, whatever drives the body (the simulator, a robot's bridge)."""
    max_steps: int = param(0, "stop stepping after this many control steps (0: never)", lo=0, read_only=True)


@dataclass(frozen=True)
class SimNodeParams(SteppingParams):
    """The simulator node's parameters beyond SimConfig."""
    realtime_factor: float = param(1.0, "real-time stepping: simulated seconds per wall-clock second", lo=1e-3,
                                   hi=1e6)
    gui: bool = param(False, "open the pybullet window (needs a display)", read_only=True)
    standard_views: bool = param(True, "publish joint_states, odom, markers and robot_description beside the "
                                 "topic contract (hk_sim.views)", read_only=True)
