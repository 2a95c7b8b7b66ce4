"""MJCF models of wheeled robots on a capsule chassis with sphere wheels, in a square arena with walls. Imports no
rclpy, and nothing of the project's graph: the MuJoCo robot node and the project's MuJoCo engine (hk_sim.mujoco)
build their models here, the robot from FOUR_WHEELER (the Nimm4's dimensions and masses: a capsule chassis of
radius 0.25 m and length 0.4 m, 8 kg, on four sphere wheels of radius 1/6 m, 1 kg each, 0.2 m ahead of or behind
its centre and 0.3 m to its sides, riding 0.3 m high), the engine from the body it simulates.

Its wheels are hinge joints driven by MuJoCo velocity actuators (torque kv * (target - rate), limited to
max_torque), which is how MuJoCo models a velocity-controlled motor. Two contact settings:

- ``mujoco``: MuJoCo's own friction (sliding, torsional, rolling per geom; a contact takes the larger of its two
  geoms' values, where ODE and Bullet multiply them), pyramidal cones: the MuJoCo robot's.
- ``slip``: ODE's force-dependent slip as LpzRobots gives the Nimm4, made with MuJoCo's means: each wheel's contact
  with the floor an explicit pair of friction ``slip_mu`` whose friction dimensions have a reference acceleration
  in MuJoCo's direct form with damping ``slip_damping`` (solreffriction="-1 -b", elliptic cones, where that
  attribute acts): a friction force that grows with the sliding speed, up to mu times the normal force.
"""
from __future__ import annotations

from dataclasses import dataclass

CONTACTS = ("mujoco", "slip")


@dataclass(frozen=True)
class Wheel:
    joint: str                      # the joint's name (the body's is the name without "_joint")
    x: float                        # the wheel's centre from the chassis' centre, m (x forward, y left, z up)
    y: float
    z: float


@dataclass(frozen=True)
class Geometry:
    wheels: tuple[Wheel, ...]
    body_radius: float              # the chassis capsule's radius and cylinder length, m
    body_length: float
    body_mass: float                # kg
    wheel_radius: float
    wheel_mass: float
    ride_height: float              # the chassis' centre above the ground at the start, m

    @property
    def joints(self) -> tuple[str, ...]:
        return tuple(w.joint for w in self.wheels)


# The joint names are this robot's own, as a URDF or a ros2_control configuration would name them.
WHEELS = {"front_left_wheel_joint": (0.2, 0.3), "front_right_wheel_joint": (0.2, -0.3),
          "rear_left_wheel_joint": (-0.2, 0.3), "rear_right_wheel_joint": (-0.2, -0.3)}
BODY_RADIUS, BODY_LENGTH, BODY_MASS = 0.25, 0.4, 8.0
WHEEL_RADIUS, WHEEL_MASS = 1.0 / 6.0, 1.0
RIDE_HEIGHT = 0.3                   # the chassis' centre above the ground
WHEEL_Z = WHEEL_RADIUS - RIDE_HEIGHT
FOUR_WHEELER = Geometry(tuple(Wheel(j, x, y, WHEEL_Z) for j, (x, y) in WHEELS.items()), BODY_RADIUS, BODY_LENGTH,
                        BODY_MASS, WHEEL_RADIUS, WHEEL_MASS, RIDE_HEIGHT)


@dataclass(frozen=True)
class ModelParams:
    arena_size: float = 32.0        # inner side of the square arena, m
    wall_height: float = 0.5
    wall_thickness: float = 0.2
    timestep: float = 0.005         # s
    kv: float = 5.0                 # the velocity actuators' gain, N m per rad/s
    max_torque: float = 1.5         # N m
    contact: str = "mujoco"         # CONTACTS
    # Sliding friction (contact mujoco): a contact takes the larger of its geoms', so the wheels' 0.6 holds on the
    # floor (0.3). A four-wheeled robot turns by skidding, which MuJoCo's friction (no force-dependent slip, as
    # ODE's has) allows with 1.5 N m motors only below about 0.7: at 0.6 the half-speed side gives 0.88 rad/s of
    # yaw (the Nimm4 in hk_sim: 0.67), and the wheels still grip for the full torque.
    wheel_friction: float = 0.6
    floor_friction: float = 0.3
    slip_mu: float = 2.4            # contact slip: the wheels' friction on the floor (LpzRobots: 3 x 0.8)
    slip_damping: float = 1.8       # contact slip: the friction dimensions' direct-form damping, 1/s
    obstacles: tuple = ()           # ((cx, cy, cz), (hx, hy, hz)) boxes besides the walls, m

    def __post_init__(self):
        if self.contact not in CONTACTS:
            raise ValueError(f"contact must be one of {', '.join(CONTACTS)}, got {self.contact!r}")


def _box(name: str, centre, half, friction: float) -> str:
    return (f'    <geom name="{name}" type="box" pos="{centre[0]:g} {centre[1]:g} {centre[2]:g}" '
            f'size="{half[0]:g} {half[1]:g} {half[2]:g}" friction="{friction:g} 0.005 0.0001" '
            f'rgba="0.55 0.55 0.6 1"/>')


def mjcf(p: ModelParams = ModelParams(), g: Geometry = FOUR_WHEELER) -> str:
    """The model as MJCF text: geoms named floor, wall0..3, box0.., chassis and each wheel's body name."""
    half, t, h = p.arena_size / 2, p.wall_thickness, p.wall_height
    along, across = (half + t, t / 2, h / 2), (t / 2, half, h / 2)          # half extents
    walls = [((0.0, half + t / 2, h / 2), along), ((0.0, -half - t / 2, h / 2), along),
             ((half + t / 2, 0.0, h / 2), across), ((-half - t / 2, 0.0, h / 2), across)]
    boxes = "\n".join([_box(f"wall{i}", c, s, p.floor_friction) for i, (c, s) in enumerate(walls)]
                      + [_box(f"box{i}", c, s, p.floor_friction) for i, (c, s) in enumerate(p.obstacles)])
    wheels = "\n".join(
        f'      <body name="{w.joint.removesuffix("_joint")}" pos="{w.x:g} {w.y:g} {w.z:g}">\n'
        f'        <joint name="{w.joint}" type="hinge" axis="0 1 0" damping="0.001"/>\n'
        f'        <geom name="{w.joint.removesuffix("_joint")}" type="sphere" size="{g.wheel_radius:g}" '
        f'mass="{g.wheel_mass:g}" friction="{p.wheel_friction:g} 0.005 0.0001" rgba="0.15 0.15 0.15 1"/>\n'
        f'      </body>' for w in g.wheels)
    actuators = "\n".join(
        f'    <velocity name="{j.removesuffix("_joint")}_motor" joint="{j}" kv="{p.kv:g}" '
        f'forcelimited="true" forcerange="{-p.max_torque:g} {p.max_torque:g}"/>' for j in g.joints)
    pairs = "" if p.contact == "mujoco" else "".join(
        f'<pair geom1="{j.removesuffix("_joint")}" geom2="floor" condim="3" '
        f'friction="{p.slip_mu:g} {p.slip_mu:g} 0.005 0.0001 0.0001" solreffriction="-1 {-p.slip_damping:g}"/>'
        for j in g.joints)
    cone = ' cone="elliptic"' if p.contact == "slip" else ""
    return f"""<mujoco model="wheeled_robot">
  <option timestep="{p.timestep:g}" integrator="implicitfast"{cone}/>
  <worldbody>
    <geom name="floor" type="plane" size="{half + 2:g} {half + 2:g} 0.1" friction="{p.floor_friction:g} 0.005 0.0001"/>
{boxes}
    <body name="base_link" pos="0 0 {g.ride_height:g}">
      <freejoint name="base"/>
      <geom name="chassis" type="capsule" fromto="{-g.body_length / 2:g} 0 0 {g.body_length / 2:g} 0 0"
            size="{g.body_radius:g}" mass="{g.body_mass:g}" friction="{p.floor_friction:g} 0.005 0.0001"
            rgba="0.85 0.45 0.1 1"/>
{wheels}
    </body>
  </worldbody>
  <contact>
    {pairs}{''.join(f'<exclude body1="base_link" body2="{j.removesuffix("_joint")}"/>' for j in g.joints)}
  </contact>
  <actuator>
{actuators}
  </actuator>
</mujoco>
"""
