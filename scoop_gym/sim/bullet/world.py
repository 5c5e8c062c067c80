"""The PyBullet world behind the envs: one client of its own, bodies addressed by name.

Nothing in scoop_gym touches the global ``pybullet`` connection: the world owns its client, and the builders of
this package (``bodies.py``, ``hand.py``, ``camera.py``) take it from the world. A reset rebuilds the whole
world with ``resetSimulation`` so that two rollouts from the same seed are bit-for-bit identical (PyBullet
keeps warm-starting caches that ``restoreState`` does not fully clear, see panda-gym#94).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from scoop_gym.objects.spec import ObjectSpec
from scoop_gym.scene.scene import TABLE_FRICTION, WALL_FRICTION, WALL_HALF, SceneLayout, wall_centre
from scoop_gym.sim.bullet import bodies
from scoop_gym.sim.bullet.camera import capture
from scoop_gym.sim.bullet.client import BulletClient, connect, pybullet
from scoop_gym.sim.bullet.hand import BulletHand
from scoop_gym.sim.settings import GRAVITY, SolverSettings
from scoop_gym.sim.world import ContactReading, World


class BulletWorld(World):
    """One PyBullet world (DIRECT or GUI) with named bodies: the PyBullet engine behind the envs.

    Args:
        gui: open a GUI window (``render_mode="human"``) instead of a headless DIRECT client.
        settings: solver settings.
    """

    def __init__(self, gui: bool = False, settings: SolverSettings | None = None):
        self.settings = settings or SolverSettings()
        self.pb: BulletClient | None = connect(gui)
        self.gui = gui
        self.bodies: dict[str, int] = {}
        self.hand: BulletHand | None = None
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
        self.hand = None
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
            raise RuntimeError("this BulletWorld was closed")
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

    def add_scene(self, obj: ObjectSpec, layout: SceneLayout) -> None:
        """Table, wall and object (names ``table``, ``wall``, ``object``) of ``layout``."""
        pb = self.client
        self.add("table", bodies.add_table(pb, TABLE_FRICTION))
        self.add("wall", bodies.add_wall(pb, WALL_HALF, wall_centre(layout).tolist(), layout.wall_angle,
                                         WALL_FRICTION))
        body = bodies.spawn_object(pb, obj, position_xy=(0.0, 0.0), yaw=layout.object_yaw)
        inertia = np.asarray(pb.getDynamicsInfo(body, -1)[2]) * (layout.object_mass / obj.mass)
        pb.changeDynamics(body, -1, mass=layout.object_mass, localInertiaDiagonal=inertia.tolist(),
                          lateralFriction=layout.object_friction)
        self.add("object", body)
        bind = functools.partial(functools.partial, physicsClientId=pb._client)
        self._object_queries = (bind(pybullet.getBasePositionAndOrientation, body),
                                bind(pybullet.getBaseVelocity, body), bind(pybullet.getContactPoints, body))

    def add_hand(self, spec, scoop, position, orientation) -> BulletHand:
        """The hand as a :class:`~scoop_gym.sim.bullet.hand.BulletHand` on a wrist constraint, named ``hand``."""
        if self.hand is not None:
            raise RuntimeError("this world has a hand already; reset_world() first")
        self.hand = BulletHand(self, spec, scoop, position, orientation)
        return self.hand

    def read_contacts(self, origin) -> ContactReading:
        """This step's contacts, from ``getContactPoints`` of the hand and of the object."""
        hand = self.hand
        ids = self.bodies
        obj, wall, table = ids["object"], ids["wall"], ids["table"]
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
        """A depth frame from PyBullet's headless TinyRenderer (:func:`scoop_gym.sim.bullet.camera.capture`)."""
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
