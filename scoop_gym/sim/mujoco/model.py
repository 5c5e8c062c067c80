"""The scene, the object and the hand built in code with ``mujoco.MjSpec``, from the same descriptions as
PyBullet's bodies (``HandSpec``, ``ScoopDesign``, ``ObjectSpec``, ``SceneLayout``).

Frames are PyBullet's: the hand's root body is {H} (its inertial frame at {H}, as PyBullet's base), each
finger link's frame sits at its joint with the phalanx along +z, the scoop body's frame at the hinge with the
plate along +z, the object's body frame is its resting frame. MuJoCo quaternions are (w, x, y, z); the
descriptions' are (x, y, z, w).

Equivalences (docs/engines.md):
- *finger joints*: τ = k·(σ·q_closed − q) − c·q̇ with c = k·t_d, a position actuator (gain k) on a joint with
  damping c, which MuJoCo's discrete integrator takes without the step-size limit that made PyBullet need a
  velocity-servo motor for the same law (:func:`new_spec` says why that integrator);
- *the scoop hinge*: holds its rest angle until the yield torque, then swings: a stiff spring on the rest angle
  whose torque is clamped to ±``hinge_yield``, and a joint damper with PyBullet's motor's time constant;
- *the wrist*: six force-limited position servos (three slides, three hinges) on {H}, with the PyBullet
  constraint's force limit and time constant;
- *contacts*: explicit pairs with PyBullet's combination rules and soft-contact law
  (:mod:`~scoop_gym.sim.mujoco.contacts`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from scoop_gym.hands.base import REFERENCE_STEP, SCOOP_COLOR, HandSpec, box_inertia
from scoop_gym.sim.mujoco.contacts import FRICTION_IMPRATIO, Surface
from scoop_gym.sim.settings import GRAVITY, SolverSettings
from scoop_gym.sim.transforms import quaternion_from_euler

WALL_RGBA = (0.8, 0.8, 0.75, 1.0)
TABLE_RGBA = (0.55, 0.55, 0.6, 1.0)
HINGE_HOLD = 0.01  # rad the scoop hinge gives under its yield torque before it swings (a stiff flexure)
ABDUCTION_INERTIA = 2e-6  # kg·m², the shapeless abduction links' (as in PyBullet's build)


def wxyz(q_xyzw) -> list[float]:
    """A quaternion (x, y, z, w) as MuJoCo's (w, x, y, z)."""
    x, y, z, w = q_xyzw
    return [w, x, y, z]


def rate_of(gain: float) -> float:
    """The per-second rate, 1/s, of a per-step gain quoted at 240 Hz (``hands.base.gain_for``'s rule)."""
    return -math.log(1.0 - gain) / REFERENCE_STEP


def new_spec(settings: SolverSettings) -> mujoco.MjSpec:
    """An empty spec with the solver settings: the step, the discrete integrator, Newton's solver, the elliptic
    friction cone with stiff friction rows (``impratio``; contacts.py says why not the pyramid: MuJoCo's
    pyramid cannot keep friction stiff under a soft normal). ``settings.cone_friction`` picks PyBullet's cone
    and has no effect here.

    The integrator is MuJoCo's ``discrete`` one, whose constraint solve runs in the effective metric
    M + h·D + h²·K (the joint dampers, the actuators' gains and dampers), not ``implicitfast``, which sizes
    the contact forces with M alone and then integrates the dampers implicitly. The finger joints' dampers
    are large next to their links' inertia at this step (h·c/I ≈ 4-90 on the SSG's phalanges and 45 on its
    scoop hinge, up to 580 on the SoftHand's hinge): under ``implicitfast`` most of a contact impulse sized to
    stop a fingertip or the plate goes into its damper instead (14-41 % of the planned velocity change is made
    at 360 Hz), so the object sinks millimetres into plate and pads and rattles, an error that shrinks only
    with h. The discrete solve makes the contact forces and the damped motion one implicit step."""
    spec = mujoco.MjSpec()
    spec.modelname = "scoop_gym"
    opt = spec.option
    opt.timestep = settings.time_step
    opt.gravity = [0.0, 0.0, -GRAVITY]
    opt.integrator = mujoco.mjtIntegrator.mjINT_DISCRETE
    opt.solver = mujoco.mjtSolver.mjSOL_NEWTON
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    opt.impratio = FRICTION_IMPRATIO
    # MuJoCo's libccd collider (MPR) rather than its native one: on a finger's box edge against a cylinder's
    # side the native collider returned the box face's normal (along the phalanx's width, at right angles to
    # its closing motion: fingertips slid past a drink can under 100 N), where the true normal and Bullet's
    # (GJK/EPA) are radial; libccd gives the radial normal.
    opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_NATIVECCD)
    spec.compiler.autolimits = True
    spec.compiler.degree = False  # angles in rad, as everywhere in scoop_gym
    spec.visual.global_.offwidth = 640
    spec.visual.global_.offheight = 480
    # Lit from the camera (the headlight) and softly from above, like PyBullet's TinyRenderer views.
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.55, 0.55, 0.55]
    spec.worldbody.add_light(pos=[0.0, 0.0, 2.0], dir=[0.0, 0.0, -1.0], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                             castshadow=0, diffuse=[0.3, 0.3, 0.3])
    return spec


def _no_collision(geom) -> None:
    """Collisions come from explicit pairs only (contacts.py)."""
    geom.contype = 0
    geom.conaffinity = 0


def add_table_and_wall(spec: mujoco.MjSpec, layout, wall_half, wall_centre, table_friction: float,
                       wall_friction: float) -> list[Surface]:
    """A static table plane (z = 0) and the wall box of ``layout``; bodies ``table`` and ``wall``."""
    table = spec.worldbody.add_body(name="table")
    geom = table.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 0.05],
                          rgba=list(TABLE_RGBA))
    _no_collision(geom)
    wall = spec.worldbody.add_body(name="wall", pos=list(map(float, wall_centre)),
                                   quat=wxyz(quaternion_from_euler([0.0, 0.0, layout.wall_angle])))
    geom = wall.add_geom(name="wall", type=mujoco.mjtGeom.mjGEOM_BOX, size=list(wall_half), rgba=list(WALL_RGBA))
    _no_collision(geom)
    return [Surface("table", "table", table_friction), Surface("wall", "wall", wall_friction)]


def object_parts(obj) -> list[np.ndarray] | None:
    """The convex parts of a concave object, (n, 3) vertex arrays in its resting frame, m; None for one convex
    shape. They are PyBullet's parts (shipped for built-in objects, else V-HACD's, cached)."""
    from scoop_gym.objects import geometry
    from scoop_gym.objects.decomposition import convex_parts_file, read_parts

    if obj.shape in ("sphere", "cylinder", "box") or not obj.is_concave:
        return None
    path = convex_parts_file(geometry.shape_mesh(obj.shape, obj.params), _vhacd)
    return read_parts(Path(path).read_text(), np.ones(3))


def _vhacd(source, target, log, **params) -> None:
    """PyBullet's V-HACD, imported only when a concave object ships no parts and none are cached (a user's
    object): built-in objects need no PyBullet on this engine."""
    try:
        from scoop_gym.sim.bullet.vhacd import vhacd
    except ModuleNotFoundError as error:
        if error.name not in ("pybullet", "pybullet_utils"):
            raise
        raise ImportError("a concave object outside the built-in sets needs its convex parts computed by "
                          "PyBullet's V-HACD once (they are cached): pip install pybullet") from error
    vhacd(source, target, log, **params)


def add_object(spec: mujoco.MjSpec, obj, layout, rolling: float, spinning: float) -> list[Surface]:
    """The object as a free body ``object`` at its resting pose (yaw ``layout.object_yaw``), with the layout's mass
    (inertia scaled with it) and friction."""
    from scoop_gym.objects.body import object_rgba, principal_inertia
    from scoop_gym.objects.decomposition import COLLISION_MARGIN

    body = spec.worldbody.add_body(name="object", pos=[0.0, 0.0, 0.0],
                                   quat=wxyz(quaternion_from_euler([0.0, 0.0, layout.object_yaw])))
    body.add_freejoint(name="object")
    moments, axes = principal_inertia(obj.inertia)
    body.explicitinertial = True
    body.mass = layout.object_mass
    body.ipos = obj.com.tolist()
    body.iquat = wxyz(axes)
    body.inertia = (np.asarray(moments) * (layout.object_mass / obj.mass)).tolist()
    rgba = list(object_rgba(obj))
    p, com = obj.params, obj.com.tolist()
    shapes = []
    if obj.shape == "sphere":
        shapes.append(dict(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[p["radius"], 0.0, 0.0], pos=com))
    elif obj.shape == "cylinder":
        lying = [math.sqrt(0.5), 0.0, math.sqrt(0.5), 0.0] if p["pose"] == "lying" else [1.0, 0.0, 0.0, 0.0]
        shapes.append(dict(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[p["radius"], p["height"] / 2, 0.0],
                           pos=com, quat=lying))
    elif obj.shape == "box":
        shapes.append(dict(type=mujoco.mjtGeom.mjGEOM_BOX, size=[s / 2.0 for s in p["size"]], pos=com))
    else:
        parts = object_parts(obj)
        for i, vertices in enumerate(parts if parts is not None else [obj.hull_points()]):
            name = f"object_part{i}"
            spec.add_mesh(name=name, uservert=np.asarray(vertices, dtype=float).ravel().tolist())
            shapes.append(dict(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=name))
    # Concave objects' parts are PyBullet's, shrunk by its collision margin; convex ones are the true hull.
    margin = COLLISION_MARGIN if obj.shape not in ("sphere", "cylinder", "box") and obj.is_concave else 0.0
    surfaces = []
    for i, shape in enumerate(shapes):
        name = f"object{i}"
        geom = body.add_geom(name=name, rgba=rgba, **shape)
        _no_collision(geom)
        surfaces.append(Surface(name, "object", layout.object_friction, spinning, rolling, margin=margin))
    return surfaces


WRIST_AXES = ("x", "y", "z")
WRIST_CARRIER_MASS = 1e-4  # kg: the massless carriers of the wrist's slides, made just heavy enough to compile


def _wrist(spec: mujoco.MjSpec, pos, quat):
    """The wrist (:mod:`scoop_gym.hands.wrist`): three world-aligned slides (``wrist_x``/``_y``/``_z``) carry
    the hand body ``hand`` ({H}), which turns on three hinges about its own axes (``wrist_rx``/``_ry``/
    ``_rz``); each joint has a position servo (its ``ctrl`` is the target displacement from the start pose, m,
    or rotation, rad) whose force is clamped to ``WRIST_MAX_FORCE`` and whose damper, implicit, gives PyBullet's
    wrist time constant. A weld to a mocap body would push without limit."""
    parent = spec.worldbody
    for i, axis in enumerate(WRIST_AXES):
        direction = [0.0, 0.0, 0.0]
        direction[i] = 1.0
        parent = parent.add_body(name=f"wrist_{axis}", pos=pos if i == 0 else [0.0, 0.0, 0.0])
        parent.explicitinertial = True
        parent.mass = WRIST_CARRIER_MASS
        parent.inertia = [WRIST_CARRIER_MASS * 1e-4] * 3
        parent.add_joint(name=f"wrist_{axis}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=direction)
    palm = parent.add_body(name="hand", quat=quat)
    for i, axis in enumerate(WRIST_AXES):
        direction = [0.0, 0.0, 0.0]
        direction[i] = 1.0
        palm.add_joint(name=f"wrist_r{axis}", type=mujoco.mjtJoint.mjJNT_HINGE, axis=direction)
    return palm


def _add_wrist_servos(spec: mujoco.MjSpec) -> None:
    """The six wrist servos: stiffness ``WRIST_STIFFNESS`` (per m, and per rad), damping stiffness × PyBullet's
    constraint time constant, force (torque) clamped to ``WRIST_MAX_FORCE``."""
    from scoop_gym.hands.wrist import WRIST_ERP, WRIST_MAX_FORCE, WRIST_STIFFNESS

    tau = 1.0 / rate_of(WRIST_ERP)
    for name in [f"wrist_{a}" for a in WRIST_AXES] + [f"wrist_r{a}" for a in WRIST_AXES]:
        actuator = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        actuator.set_to_position(kp=WRIST_STIFFNESS, kv=WRIST_STIFFNESS * tau)
        actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        actuator.forcerange = [-WRIST_MAX_FORCE, WRIST_MAX_FORCE]


@dataclass
class HandModel:
    """Names and parameters of a hand added to a spec.

    Attributes:
        joints: the finger joints' names, in spec order.
        actuators: their spring actuators' names.
        closed: each joint's reference at σ = 1, rad (0 for passive joints).
        passive: mask of passive (abduction) joints.
        hinge: the scoop hinge joint's name, or None.
        plate_body: the scoop body's name, or None.
        surfaces: the hand's contact surfaces.
    """

    joints: list[str] = field(default_factory=list)
    actuators: list[str] = field(default_factory=list)
    closed: list[float] = field(default_factory=list)
    passive: list[bool] = field(default_factory=list)
    hinge: str | None = None
    plate_body: str | None = None
    surfaces: list[Surface] = field(default_factory=list)


def add_hand(spec: mujoco.MjSpec, hand: HandSpec, scoop, position, orientation) -> HandModel:
    """The hand body ``hand`` ({H}) on the wrist's servos, with its fingers, their spring actuators, and the scoop
    on its hinge."""
    out = HandModel()
    pos, quat = list(map(float, position)), wxyz(orientation)
    palm = _wrist(spec, pos, quat)
    px, py, pz = hand.palm_size
    palm.explicitinertial = True
    palm.mass = hand.palm_mass
    palm.ipos = [0.0, 0.0, 0.0]  # the inertial frame at {H}, as PyBullet's base (hands/base.py)
    palm.inertia = box_inertia(hand.palm_mass, hand.palm_size)
    rgba = list(hand.color)
    geom = palm.add_geom(name="palm", type=mujoco.mjtGeom.mjGEOM_BOX, size=[px / 2, py / 2, pz / 2],
                         pos=[hand.palm_center_x, 0.0, -pz / 2], rgba=rgba)
    _no_collision(geom)
    a = hand.pad_contact_radius
    pad = dict(friction=hand.finger_friction, spinning=3.0 * math.pi / 16.0 * a * hand.finger_friction,
               rolling=hand.pad_loss_factor * a * hand.finger_friction, stiffness=hand.pad_stiffness,
               damping=hand.pad_damping)
    out.surfaces.append(Surface("palm", "hand", **pad))

    if scoop is not None:
        t, w, length = scoop.thickness, scoop.width, scoop.length
        body = palm.add_body(name="scoop", pos=[scoop.dx, scoop.dy, hand.scoop_mount_z],
                             quat=wxyz(quaternion_from_euler([0.0, 0.0, scoop.gamma_s])))
        body.explicitinertial = True
        body.mass = scoop.mass
        body.ipos = [0.0, 0.0, length / 2]
        body.inertia = box_inertia(scoop.mass, (t, w, length))
        joint = body.add_joint(name="hinge", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0.0, 1.0, 0.0],
                               range=[-hand.hinge_range, 2 * hand.hinge_stop])
        joint.solref_limit = [2.0 * spec.option.timestep, 1.0]
        geom = body.add_geom(name="plate", type=mujoco.mjtGeom.mjGEOM_BOX, size=[t / 2, w / 2, length / 2],
                             pos=[0.0, 0.0, length / 2], rgba=list(SCOOP_COLOR))
        _no_collision(geom)
        out.surfaces.append(Surface("plate", "hand", hand.scoop_friction, stiffness=hand.plate_stiffness,
                                    damping=hand.plate_damping, plate=True))
        # The flexure: a spring on the rest angle whose torque is limited to the yield torque, and a damper with
        # the time constant of PyBullet's hinge motor (hinge_gain per 240 Hz step). The damper is the joint's
        # (implicit): a clamped servo on a 20-30 g plate is explicit and chatters at the step rate.
        stiffness = hand.hinge_yield / HINGE_HOLD
        joint.damping = [stiffness / rate_of(hand.hinge_gain), 0.0, 0.0]
        actuator = spec.add_actuator(name="hinge", target="hinge", trntype=mujoco.mjtTrn.mjTRN_JOINT)
        actuator.set_to_position(kp=stiffness, kv=0.0)
        actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        actuator.forcerange = [-hand.hinge_yield, hand.hinge_yield]
        out.hinge, out.plate_body = "hinge", "scoop"

    for finger in hand.fingers:
        parent, link_pos, link_quat = palm, list(finger.base), wxyz(quaternion_from_euler(finger.base_rpy))
        for k, j in enumerate(finger.joints):
            name = f"{finger.name}{k}"
            body = parent.add_body(name=name, pos=link_pos, quat=link_quat)
            body.explicitinertial = True
            body.mass = j.mass
            body.ipos = [0.0, 0.0, j.length / 2]
            body.inertia = box_inertia(j.mass, (j.thickness, j.width, j.length)) if j.length > 0 \
                else [ABDUCTION_INERTIA] * 3
            joint = body.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_HINGE, axis=list(j.axis),
                                   range=[j.lower, j.upper], damping=j.spring * hand.joint_damping_time)
            joint.solref_limit = [2.0 * spec.option.timestep, 1.0]
            if j.length > 0:  # a capsule from the joint to the next, radius half the thickness (hands/kinematics.py)
                geom = body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                                     size=[j.thickness / 2, j.length / 2, 0.0], pos=[0.0, 0.0, j.length / 2],
                                     rgba=rgba)
                _no_collision(geom)
                out.surfaces.append(Surface(name, "hand", **pad))
            actuator = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
            actuator.set_to_position(kp=j.spring, kv=0.0)  # the spring; its damper is the joint's
            out.joints.append(name)
            out.actuators.append(name)
            out.closed.append(0.0 if j.passive else j.closed)
            out.passive.append(j.passive)
            parent, link_pos, link_quat = body, [0.0, 0.0, j.length], [1.0, 0.0, 0.0, 0.0]
    _add_wrist_servos(spec)
    return out
