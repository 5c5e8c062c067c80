"""A PyBullet world that owns its own client.

Nothing in scoop_gym touches the global ``pybullet`` connection: every module receives a
:class:`Sim` (or its ``pb`` client) and addresses bodies by name. A reset rebuilds the
whole world with ``resetSimulation`` so that two rollouts from the same seed are
bit-for-bit identical (PyBullet keeps warm-starting caches that ``restoreState`` does
not fully clear, see panda-gym#94).
"""

from __future__ import annotations

import functools
import math
import os
import sys

import numpy as np
import pybullet
from pybullet_utils.bullet_client import BulletClient

from scoop_gym.sim.settings import GRAVITY, SolverSettings
from scoop_gym.sim.world import ContactReading, World


def _connect(gui: bool) -> BulletClient:
    """A new client; in DIRECT mode PyBullet's C-level "argv[0]=" line is kept off stdout."""
    if gui:
        return BulletClient(connection_mode=pybullet.GUI)
    try:
        sys.stdout.flush()
        saved = os.dup(1)
    except (OSError, ValueError):  # no real stdout file descriptor
        return BulletClient(connection_mode=pybullet.DIRECT)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        return BulletClient(connection_mode=pybullet.DIRECT)
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


class Sim(World):
    """One PyBullet world (DIRECT or GUI) with named bodies: the PyBullet engine behind the envs.

    Args:
        gui: open a GUI window (``render_mode="human"``) instead of a headless DIRECT client.
        settings: solver settings.
    """

    def __init__(self, gui: bool = False, settings: SolverSettings | None = None):
        self.settings = settings or SolverSettings()
        self.pb: BulletClient | None = _connect(gui)
        self.gui = gui
        self.bodies: dict[str, int] = {}
        self._step = self._object_queries = None
        self.reset_world()

    engine = "pybullet"

    # -- lifecycle -----------------------------------------------------------------------------
    def reset_world(self) -> None:
        """Remove every body and restore the physics settings (a full, deterministic reset)."""
        pb = self.client
        pb.resetSimulation()
        s = self.settings
        pb.setPhysicsEngineParameter(
            fixedTimeStep=s.time_step,
            numSolverIterations=s.solver_iterations,
            numSubSteps=0,
            deterministicOverlappingPairs=1,
            enableConeFriction=int(s.cone_friction),
        )
        pb.setGravity(0.0, 0.0, -GRAVITY)
        self.bodies.clear()
        # Queries bound once per world: BulletClient builds a new partial on every attribute access.
        self._step = functools.partial(pybullet.stepSimulation, physicsClientId=pb._client)
        self._object_queries = None

    def close(self) -> None:
        """Disconnect the client; safe to call twice."""
        if self.pb is not None:
            try:
                self.pb.disconnect()
            except pybullet.error:
                pass
            self.pb = None

    @property
    def client(self) -> BulletClient:
        """The live client; raises if the world was closed."""
        if self.pb is None:
            raise RuntimeError("this Sim was closed")
        return self.pb

    # -- bodies ---------------------------------------------------------------------------------
    def add(self, name: str, body_id: int) -> int:
        """Register ``body_id`` under a unique ``name``."""
        if name in self.bodies:
            raise ValueError(f"a body named {name!r} already exists")
        self.bodies[name] = body_id
        return body_id

    def remove(self, name: str) -> None:
        """Remove the named body from the world."""
        self.client.removeBody(self.bodies.pop(name))

    def body(self, name: str) -> int:
        """PyBullet id of the named body."""
        return self.bodies[name]

    def get_base_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Base position (m, world) and orientation (quaternion xyzw) of the named body."""
        pos, orn = self.client.getBasePositionAndOrientation(self.bodies[name])
        return np.asarray(pos), np.asarray(orn)

    def get_base_velocity(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Base linear (m/s) and angular (rad/s) velocity, world frame."""
        lin, ang = self.client.getBaseVelocity(self.bodies[name])
        return np.asarray(lin), np.asarray(ang)

    # -- stepping -------------------------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """Advance ``n`` physics steps."""
        step = self.client.stepSimulation
        for _ in range(n):
            step()

    # -- state ----------------------------------------------------------------------------------
    def save_state(self) -> int:
        """Snapshot of the world in memory (``restore_state`` brings it back)."""
        return self.client.saveState()

    def restore_state(self, state_id: int) -> None:
        """Restore a snapshot and refresh the contact cache (stale after restoreState)."""
        self.client.restoreState(stateId=state_id)
        self.client.performCollisionDetection()

    def remove_state(self, state_id: int) -> None:
        """Free a snapshot."""
        self.client.removeState(state_id)

    # -- the World interface (the env's calls) --------------------------------------------------------
    @property
    def physics_step(self):
        """``stepSimulation`` bound to this client (one physics step per call)."""
        return self._step

    def add_scene(self, obj, layout) -> None:
        """Table, wall and object (names ``table``, ``wall``, ``object``) of ``layout``."""
        from scoop_gym.objects import spawn_object
        from scoop_gym.scene.scene import TABLE_FRICTION, WALL_FRICTION, WALL_HALF, wall_centre

        pb = self.client
        table = pb.createMultiBody(0.0, pb.createCollisionShape(pybullet.GEOM_PLANE))
        pb.changeDynamics(table, -1, lateralFriction=TABLE_FRICTION)
        self.add("table", table)
        wall_col = pb.createCollisionShape(pybullet.GEOM_BOX, halfExtents=WALL_HALF)
        wall_vis = pb.createVisualShape(pybullet.GEOM_BOX, halfExtents=WALL_HALF, rgbaColor=(0.8, 0.8, 0.75, 1))
        wall = pb.createMultiBody(0.0, wall_col, wall_vis, wall_centre(layout).tolist(),
                                  pybullet.getQuaternionFromEuler([0.0, 0.0, layout.wall_angle]))
        pb.changeDynamics(wall, -1, lateralFriction=WALL_FRICTION)
        self.add("wall", wall)
        body = spawn_object(pb, obj, position_xy=(0.0, 0.0), yaw=layout.object_yaw)
        inertia = np.asarray(pb.getDynamicsInfo(body, -1)[2]) * (layout.object_mass / obj.mass)
        pb.changeDynamics(body, -1, mass=layout.object_mass, localInertiaDiagonal=inertia.tolist(),
                          lateralFriction=layout.object_friction)
        self.add("object", body)
        bind = functools.partial(functools.partial, physicsClientId=pb._client)
        self._object_queries = (bind(pybullet.getBasePositionAndOrientation, body),
                                bind(pybullet.getBaseVelocity, body), bind(pybullet.getContactPoints, body))

    def add_hand(self, spec, scoop, position, orientation):
        """The hand as a :class:`~scoop_gym.hands.robot.Robot` on a wrist constraint, named ``hand``."""
        from scoop_gym.hands.robot import Robot

        return Robot(self, spec, scoop, position, orientation)

    def read_contacts(self, hand, origin) -> ContactReading:
        """This step's contacts, from ``getContactPoints`` of the hand and of the object."""
        bodies = self.bodies
        obj, wall, table = bodies["object"], bodies["wall"], bodies["table"]
        scoop_link = hand.body.scoop_link
        hand_contacts = hand.contacts()
        hand_wall = hand_object = scoop_object = object_table = object_wall = 0.0
        touching_wall = touching_object = False
        for c in hand_contacts:  # c[2]: the other body, c[3]: the hand's link, c[9]: the normal force
            if c[2] == wall:
                touching_wall = True
                hand_wall += c[9]
            elif c[2] == obj:
                touching_object = True
                hand_object += c[9]
                if c[3] == scoop_link:
                    scoop_object += c[9]
        for c in self._object_queries[2]():
            if c[2] == table:
                object_table += c[9]
            elif c[2] == wall:
                object_wall += c[9]
        return ContactReading(hand_wall, hand_object, scoop_object if scoop_link is not None else None,
                              object_table, object_wall, touching_wall, touching_object,
                              hand.wrench(hand_contacts, origin))

    def object_pose(self) -> tuple:
        """``getBasePositionAndOrientation`` of the object: its inertial frame (centre of mass, principal axes)."""
        return self._object_queries[0]()

    def object_velocity(self) -> tuple:
        """Linear velocity of the object's centre of mass, m/s (world)."""
        return self._object_queries[1]()[0]

    def capture_depth(self, camera, eye, target, up=(0.0, 0.0, 1.0)):
        """A depth frame from PyBullet's headless TinyRenderer (:func:`scoop_gym.perception.camera.capture`)."""
        from scoop_gym.perception.camera import capture

        return capture(self.client, camera, eye, target, up)

    def render_rgb(self, layout) -> np.ndarray:
        """A side view along the wall, a little from the room side (TinyRenderer, 320×240)."""
        pb = self.client
        # The scoop between wall and object stays visible.
        target = layout.from_wall([-0.07, 0.0, 0.08])
        view = pb.computeViewMatrixFromYawPitchRoll(target.tolist(), 0.45, math.degrees(layout.wall_angle) - 20.0,
                                                    -15.0, 0.0, 2)
        proj = pb.computeProjectionMatrixFOV(50.0, 4.0 / 3.0, 0.05, 3.0)
        _, _, rgba, _, _ = pb.getCameraImage(320, 240, view, proj, renderer=pybullet.ER_TINY_RENDERER)
        return np.asarray(rgba, dtype=np.uint8).reshape(240, 320, 4)[:, :, :3]
