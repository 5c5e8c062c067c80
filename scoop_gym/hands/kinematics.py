"""Finger forward kinematics in the hand frame {H}, in numpy, for the quasi-static design evaluator.

It mirrors the engines' hands (``sim/bullet/hand.py``, ``sim/mujoco/model.py``): a finger's first joint
frame sits at ``base`` with orientation ``base_rpy`` in {H}; every joint turns its link about ``axis``
(link frame), and a phalanx of length ``l`` spans its link's z axis from 0 to ``l``, so the
next joint sits at ``(0, 0, l)``. ``tests/test_design_evaluator.py`` checks it against
PyBullet's own link poses.

A phalanx's shape is a capsule on both engines and here (physics version 5): the segment from its joint to
the next, of radius half the phalanx thickness (the pad's depth), so a closed fingertip reaches one radius past
the chain's tip. The evaluator sees it as spheres along the segment (:func:`phalanx_fractions`), spaced so
that their envelope is within :data:`ENVELOPE_TOLERANCE` of the capsule's (``tests/test_hand_geometry.py``
compares it with both engines' shapes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from scoop_gym.hands.base import FingerSpec, HandSpec
from scoop_gym.sim.transforms import matrix_from_quaternion, quaternion_from_euler

ENVELOPE_TOLERANCE = 0.0005
"""m: how far the spheres' envelope may dip inside the phalanx's capsule between two samples."""


def phalanx_fractions(length: float, radius: float) -> np.ndarray:
    """Where a phalanx's spheres sit along its segment, as fractions of ``length`` (m): both ends and evenly
    between, spaced at most ``2·√(r² − (r − tol)²)``, so that the spheres of radius ``radius`` (m) cover the
    capsule to within :data:`ENVELOPE_TOLERANCE`."""
    dip = min(ENVELOPE_TOLERANCE, radius)
    spacing = 2.0 * math.sqrt(max(radius * radius - (radius - dip) ** 2, 1e-12))
    return np.linspace(0.0, 1.0, max(2, math.ceil(length / spacing) + 1))


def _axis_rotations(axis: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Rotation matrices (K, 3, 3) about the unit ``axis`` by ``angles`` (K,), rad (Rodrigues)."""
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    s, c = np.sin(angles)[:, None, None], np.cos(angles)[:, None, None]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


@dataclass(frozen=True)
class FingerChain:
    """One finger's joints, ready for vectorized forward kinematics.

    Attributes:
        name: finger name.
        base: first joint position in {H}, m.
        base_rotation: first joint frame orientation in {H}, 3×3.
        axes: joint axes in their link frames, (n, 3).
        lengths: phalanx lengths, (n,), m (0 for a shapeless abduction link).
        radii: half thickness of each phalanx (its pad depth), (n,), m.
        closed: joint reference at full closure σ = 1, (n,), rad (0 for passive joints).
    """

    name: str
    base: np.ndarray
    base_rotation: np.ndarray
    axes: np.ndarray
    lengths: np.ndarray
    radii: np.ndarray
    closed: np.ndarray

    @staticmethod
    def from_spec(finger: FingerSpec) -> FingerChain:
        R = matrix_from_quaternion(quaternion_from_euler(finger.base_rpy))
        return FingerChain(
            name=finger.name,
            base=np.asarray(finger.base, dtype=float),
            base_rotation=R,
            axes=np.array([j.axis for j in finger.joints], dtype=float),
            lengths=np.array([j.length for j in finger.joints], dtype=float),
            radii=np.array([j.thickness / 2 for j in finger.joints], dtype=float),
            closed=np.array([0.0 if j.passive else j.closed for j in finger.joints], dtype=float),
        )

    @property
    def n_joints(self) -> int:
        return len(self.lengths)

    def link_frames(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Link frames for joint angles ``q`` (K, n), rad.

        Returns:
            ``(origins (K, n, 3), rotations (K, n, 3, 3))`` of every link frame in {H}.
        """
        q = np.atleast_2d(np.asarray(q, dtype=float))
        n_k = len(q)
        origins = np.empty((n_k, self.n_joints, 3))
        rotations = np.empty((n_k, self.n_joints, 3, 3))
        p = np.broadcast_to(self.base, (n_k, 3)).copy()
        R = np.broadcast_to(self.base_rotation, (n_k, 3, 3)).copy()
        for j in range(self.n_joints):
            R = R @ _axis_rotations(self.axes[j], q[:, j])
            origins[:, j] = p
            rotations[:, j] = R
            p = p + R[:, :, 2] * self.lengths[j]
        return origins, rotations

    def phalanx_points(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Sphere centres along the phalanx segments for joint angles ``q`` (K, n) (:func:`phalanx_fractions`).

        Returns:
            ``(points (K, m, 3) in {H}, m; link index (m,); radius (m,), m)``: shapeless links
            contribute no points.
        """
        origins, rotations = self.link_frames(q)
        links = [j for j in range(self.n_joints) if self.lengths[j] > 0]
        fractions = [phalanx_fractions(self.lengths[j], self.radii[j]) for j in links]
        pts = [origins[:, j, None, :] + f[None, :, None] * self.lengths[j] * rotations[:, j, None, :, 2]
               for j, f in zip(links, fractions, strict=True)]
        points = np.concatenate(pts, axis=1)
        link_index = np.concatenate([np.full(len(f), j) for j, f in zip(links, fractions, strict=True)])
        return points, link_index, self.radii[link_index]


@dataclass(frozen=True)
class ClosureTable:
    """A finger's phalanx points along its closure path, precomputed for a grid of σ.

    ``stages[f]`` describes the finger with joints ``[0, f)`` stopped (by a contact) and the
    others still closing as ``σ · closed``: the points and link frames of links ``≥ f``, in
    the frame of link ``f − 1`` (in {H} for ``f = 0``), for every σ of the grid. They do not
    depend on where the stopped joints stopped, so a kinematic closure needs only matrix
    products at run time.

    Attributes:
        sigma: the grid, (K,).
        stages: per ``f``, ``(points (K, m, 3), link (m,), radius (m,), origins (K, n − f, 3),
            rotations (K, n − f, 3, 3))``.
    """

    sigma: np.ndarray
    stages: tuple[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray], ...]

    @staticmethod
    def build(chain: FingerChain, sigma: np.ndarray) -> ClosureTable:
        q = sigma[:, None] * chain.closed
        origins, rotations = chain.link_frames(q)
        points, link, radius = chain.phalanx_points(q)
        stages = []
        for f in range(chain.n_joints):
            if f == 0:
                o0, R0 = np.zeros((len(sigma), 3)), np.broadcast_to(np.eye(3), (len(sigma), 3, 3))
            else:
                # The frame at the end of link f - 1, where joint f sits.
                o0 = origins[:, f - 1] + rotations[:, f - 1, :, 2] * chain.lengths[f - 1]
                R0 = rotations[:, f - 1]
            Rt = np.swapaxes(R0, 1, 2)
            moving = link >= f
            rel_points = np.einsum("kij,kmj->kmi", Rt, points[:, moving] - o0[:, None])
            rel_origins = np.einsum("kij,kmj->kmi", Rt, origins[:, f:] - o0[:, None])
            rel_rotations = np.einsum("kij,kmjl->kmil", Rt, rotations[:, f:])
            stages.append((rel_points, link[moving], radius[moving], rel_origins, rel_rotations))
        return ClosureTable(np.asarray(sigma, dtype=float), tuple(stages))


def finger_chains(spec: HandSpec) -> tuple[FingerChain, ...]:
    """The hand's fingers as kinematic chains, in spec order."""
    return tuple(FingerChain.from_spec(f) for f in spec.fingers)
