"""The engine boundary: what the envs ask of a physics engine.

One :class:`World` per env holds one engine's scene; :func:`scoop_gym.sim.make_world` picks the engine
(``"pybullet"``, the default, or ``"mujoco"``). Everything above this boundary — the task, the controller,
observations, rewards, ``info`` — is the same code for both. A world is built per episode in a fixed order:
:meth:`World.reset_world`, :meth:`World.add_scene`, optionally :meth:`World.capture_depth` (the camera looks
before the hand is in view), :meth:`World.add_hand`; then the env steps it and reads it.

Frames and units: world frame z up, the table at z = 0; metres, kilograms, seconds, newtons; quaternions
(x, y, z, w).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from scoop_gym.sim.settings import SolverSettings


@dataclass(frozen=True)
class ContactReading:
    """The hand's and the object's contacts after one physics step.

    Attributes:
        hand_wall: summed normal force between hand (scoop included) and wall, N.
        hand_object: summed normal force between hand (scoop included) and object, N.
        scoop_object: the part of ``hand_object`` on the scoop plate, N; None without a scoop.
        object_table: summed normal force between object and table, N.
        object_wall: summed normal force between object and wall, N.
        touching_wall: the hand touches the wall (any contact point, even at zero force).
        touching_object: the hand touches the object.
        wrench: the external wrench on the hand through its contacts, (6,): force (N) and torque about
            {H}'s origin (N·m), world axes — the reading of a gravity-compensated wrist F/T sensor in
            quasi-static motion (docs/modelling.md).
    """

    hand_wall: float
    hand_object: float
    scoop_object: float | None
    object_table: float
    object_wall: float
    touching_wall: bool
    touching_object: bool
    wrench: np.ndarray

    def forces(self) -> dict[str, float]:
        """The normal forces as ``info["contact_forces"]`` reports them."""
        forces = {"hand_wall": self.hand_wall, "hand_object": self.hand_object,
                  "object_table": self.object_table, "object_wall": self.object_wall}
        if self.scoop_object is not None:
            forces["scoop_object"] = self.scoop_object
        return forces


class Hand(ABC):
    """A hand with its scoop on a floating wrist, as the env drives it; written once for both engines.

    The wrist target moves every physics step (:meth:`glide_wrist`); the fingers follow a tendon (synergy)
    motor that tracks the commanded closure at finite speed (``HandSpec.closure_time``, :meth:`drive_step`).
    Each engine fills in the hooks: :meth:`_wrist_path` and :meth:`_move_wrist` (the wrist's servo),
    :meth:`_drive_fingers` (the finger springs' references), and the readings.

    Attributes:
        spec: the :class:`~scoop_gym.hands.base.HandSpec`.
        scoop: the :class:`~scoop_gym.design.scoop.ScoopDesign`, or None.
        orientation: {H}'s orientation, quaternion xyzw (world); the wrist keeps it.
        target: the wrist target, {H} origin, m (world).
        sigma: the commanded closure ∈ [0, 1].
        tendon: the tendon motor's state ∈ [0, 1], which follows ``sigma`` at ``1 / closure_time`` per second.
    """

    spec: object
    scoop: object
    orientation: tuple
    target: np.ndarray
    sigma: float
    tendon: float

    def _start_drives(self, spec, scoop, position, orientation, time_step: float) -> None:
        """The state every hand starts in: wrist target at ``position`` (m, world), fingers open."""
        self.spec = spec
        self.scoop = scoop
        self.orientation = tuple(orientation)
        self.target = np.asarray(position, dtype=float)
        self.sigma = 0.0
        self.tendon = 0.0
        self._tendon_rate = time_step / spec.closure_time  # the tendon's largest change per physics step

    # -- commands --------------------------------------------------------------------------------
    def set_closure(self, sigma: float) -> None:
        """Command closure ``sigma`` ∈ [0, 1] (0 open, 1 closed); the tendon motor moves toward it."""
        self.sigma = min(max(float(sigma), 0.0), 1.0)

    def drive_step(self) -> None:
        """Before one physics step: move the tendon motor toward the command by at most one step of its speed
        (``1 / closure_time`` per second), then set the finger springs' references for this step."""
        error = self.sigma - self.tendon
        moved = error != 0.0
        if moved:
            rate = self._tendon_rate
            self.tendon = self.sigma if abs(error) <= rate else self.tendon + (rate if error > 0 else -rate)
        self._drive_fingers(moved)

    def glide_wrist(self, end, substeps: int, step) -> None:
        """Move the wrist target to ``end`` (m, world) in ``substeps`` ≥ 1 equal increments, calling ``step()``
        (one physics step) after each, the drives set before each: a target that jumped once per control
        step would make the hand accelerate in pulses that the F/T sensor reads as contacts."""
        move, drive = self._move_wrist, self.drive_step
        path = self._wrist_path(end, substeps)
        last = len(path) - 1
        for k, command in enumerate(path):
            move(command)
            drive()
            if k == last:
                self._before_last_step()
            step()
        self.target = self._target_of(command)

    def hold(self, steps: int, step) -> None:
        """``steps`` physics steps (``step()`` each) with the wrist target and the closure command unchanged,
        the drives set before each (the settle before an episode, the close)."""
        drive = self.drive_step
        for k in range(steps):
            drive()
            if k == steps - 1:
                self._before_last_step()
            step()

    # -- the engine's hooks ------------------------------------------------------------------------
    @abstractmethod
    def _wrist_path(self, end, substeps: int):
        """The wrist's ``substeps`` commands from :attr:`target` to ``end``, in the engine's own terms (each
        ``target + (end − target)·k/substeps``, k = 1…substeps), as a sequence."""

    @abstractmethod
    def _move_wrist(self, command) -> None:
        """Send one command of :meth:`_wrist_path` to the wrist's servo."""

    @abstractmethod
    def _target_of(self, command) -> np.ndarray:
        """The wrist target, m (world), that ``command`` stands for."""

    def _before_last_step(self) -> None:  # noqa: B027 (a hook with a default: MuJoCo needs nothing here)
        """Called before the last physics step of a glide or hold, whose result the env reads next (PyBullet's
        F/T reading takes the hand's momenta there); nothing by default."""

    @abstractmethod
    def _drive_fingers(self, moved: bool) -> None:
        """Set the finger drives for the tendon state :attr:`tendon` before a physics step; ``moved``: it
        changed since the last step."""

    # -- readings -------------------------------------------------------------------------------
    @abstractmethod
    def position(self) -> np.ndarray:
        """{H} origin, m (world)."""

    @abstractmethod
    def velocity(self) -> np.ndarray:
        """Linear velocity of {H}'s origin, m/s (world)."""

    @abstractmethod
    def closure_and_hinge(self) -> tuple[float, float]:
        """Measured closure (mean over the driven joints of angle / closed angle) and the scoop hinge's
        deflection, rad (0 without a scoop)."""

    @abstractmethod
    def scoop_tip(self) -> np.ndarray | None:
        """World position of the centre of the scoop's free edge, m, or None without a scoop."""


class World(ABC):
    """One engine's world: a table, a wall, an object and a hand.

    Attributes:
        engine: the engine's name (``"pybullet"`` or ``"mujoco"``).
        settings: the :class:`~scoop_gym.sim.settings.SolverSettings` (physics step, control rate).
        hand: the hand :meth:`add_hand` added, None before.
    """

    engine: str
    settings: SolverSettings
    hand: Hand | None

    @abstractmethod
    def reset_world(self) -> None:
        """Remove everything: the next episode starts from an empty world (a deterministic reset)."""

    @abstractmethod
    def add_scene(self, obj, layout) -> None:
        """Add the table, the wall of ``layout`` (a :class:`~scoop_gym.scene.scene.SceneLayout`) and the object
        ``obj`` (an :class:`~scoop_gym.objects.ObjectSpec`) at its resting pose, with the layout's mass and
        friction. Once per episode, before :meth:`add_hand` (MuJoCo compiles the two into one model)."""

    @abstractmethod
    def add_hand(self, spec, scoop, position, orientation) -> Hand:
        """Add the hand ``spec`` (a :class:`~scoop_gym.hands.base.HandSpec`) with ``scoop`` (a
        :class:`~scoop_gym.design.scoop.ScoopDesign` or None), {H} at ``position`` (m) and ``orientation``
        (quaternion), fingers open, the wrist target there; it becomes :attr:`hand`. One hand per world:
        :meth:`reset_world` first to add another."""

    @property
    @abstractmethod
    def physics_step(self):
        """A callable without arguments that advances one physics step."""

    @abstractmethod
    def read_contacts(self, origin) -> ContactReading:
        """This step's contacts of the scene and of :attr:`hand`; ``origin`` is {H}'s origin (m, world) for the
        wrench's torques."""

    @abstractmethod
    def object_pose(self) -> tuple:
        """The object's centre of mass (m) and the orientation of its principal axes (quaternion), world."""

    @abstractmethod
    def object_velocity(self) -> tuple:
        """Linear velocity of the object's centre of mass, m/s (world)."""

    @abstractmethod
    def capture_depth(self, camera, eye, target, up=(0.0, 0.0, 1.0)):
        """One depth image (a :class:`~scoop_gym.perception.camera.DepthFrame`) of what is in the world."""

    @abstractmethod
    def render_rgb(self, layout) -> np.ndarray:
        """A 240×320×3 uint8 image: a side view along the wall, a little from the room side."""

    @abstractmethod
    def close(self) -> None:
        """Free the engine's resources; safe to call twice."""
