"""A compiled scene kept for the next episode with the same object, hand and scoop.

Compiling a scene costs 0.2 ms with a primitive object and 1.3-2.6 ms with a concave one (MuJoCo processes each
convex part's mesh at every compile), more than the rest of a reset. Between two episodes with the same object,
hand and scoop only a few values of the model change: the wall's pose, the object's yaw, mass and friction, and
the hand's start pose. :class:`CompiledScene` writes those into the kept model and then recomputes what the
compiler derives from them, MuJoCo's own ``mj_setConst`` (the inverse weights, the mass matrix at ``qpos0``, the
bounds) and the model statistics, which ``mj_setConst`` leaves alone but the solver reads
(``stat.meaninertia`` scales Newton's tolerance): :func:`model_statistics` computes them as MuJoCo's compiler does
(``setStat`` in ``engine_setconst.c``). The result is the model a fresh compile gives, bit for bit:
``tests/test_mujoco_reuse.py`` compares every field over many scenes, and the rollout fingerprints check the
episodes.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from scoop_gym.sim.mujoco.contacts import Surface, pair_parameters

KEPT_SCENES = 16
"""How many compiled scenes a world keeps (least recently used dropped first): the training objects with one
scoop, or a few objects with every catalog scoop."""


def normalized(q) -> list[float]:
    """A quaternion scaled to unit length as MuJoCo's compiler does it (``mjuu_normvec``: each component over the
    norm, the squares summed in order)."""
    w, x, y, z = (float(v) for v in q)
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    return [w / norm, x / norm, y / norm, z / norm]


def _distance(a, b) -> float:
    """``mju_dist3``: the square root of the squared differences summed in order."""
    dx, dy, dz = a[0] - b[0], a[1] - b[1], a[2] - b[2]
    return math.sqrt(dx * dx + dy * dy + dz * dz)


def model_statistics(model, data) -> None:
    """Set ``model.stat`` (center, extent, meansize, meanmass, meaninertia) from ``data`` at ``qpos0`` after
    ``mj_forward``, by the compiler's rules (``setStat``): the bounding box of the bodies, joint anchors, sites and
    geoms (each geom padded by its bounding radius, a plane by a tenth of its size or 1 cm), each body's size (the
    farthest joint anchor of it or of a child, or far side of a geom, from its centre of mass, at least
    10 µm), the bodies' mean mass, and the mean diagonal of the mass matrix. Flexes and height fields, which
    the compiler also counts, are not in scoop_gym's scenes (checked)."""
    m, d = model, data
    if m.nflex or np.any(m.geom_type == mujoco.mjtGeom.mjGEOM_HFIELD):
        raise ValueError("model_statistics: flexes and height fields are not handled")
    low = np.full(3, 1e10)
    high = np.full(3, -1e10)
    points = [d.xpos[1:], d.xipos[1:], d.xanchor, d.site_xpos]
    radius = np.where(m.geom_rbound > 0, m.geom_rbound, 0.0)
    planes = (m.geom_rbound <= 0) & (m.geom_type == mujoco.mjtGeom.mjGEOM_PLANE)
    for g in np.flatnonzero(planes):
        sx, sy = m.geom_size[g, 0], m.geom_size[g, 1]
        radius[g] = max(sx, sy) * 0.1 if (sx or sy) else 0.01
    for p in points:
        if len(p):
            low = np.minimum(low, p.min(axis=0))
            high = np.maximum(high, p.max(axis=0))
    if m.ngeom:
        low = np.minimum(low, (d.geom_xpos - radius[:, None]).min(axis=0))
        high = np.maximum(high, (d.geom_xpos + radius[:, None]).max(axis=0))
    m.stat.center[:] = (low + high) * 0.5
    lo, hi = low.tolist(), high.tolist()
    if hi[0] > lo[0]:
        m.stat.extent = max(1e-5, max(hi[0] - lo[0], max(hi[1] - lo[1], hi[2] - lo[2])))
    if m.nbody > 1:
        sizes = _body_sizes(m, d)
        meansize = 0.0
        for size in sizes[1:]:
            meansize += size / (m.nbody - 1)
        m.stat.meansize = meansize
    m.stat.extent = max(float(m.stat.extent), 2 * float(m.stat.meansize))
    if m.nbody > 1:
        meanmass = 0.0
        for mass in m.body_mass[1:].tolist():
            meanmass += mass
        m.stat.meanmass = meanmass / (m.nbody - 1)
    if m.nv:
        diagonal = d.M[m.M_rowadr + m.M_rownnz - 1].tolist()
        meaninertia = 0.0
        for value in diagonal:
            meaninertia += value
        m.stat.meaninertia = meaninertia / m.nv


def _body_sizes(m, d) -> list[float]:
    """The compiler's ``bodySize``, m, per body (the world's 0)."""
    size = [0.0] * m.nbody
    xipos, xanchor, geom_xpos = d.xipos.tolist(), d.xanchor.tolist(), d.geom_xpos.tolist()
    parent = m.body_parentid.tolist()
    for j, body in enumerate(m.jnt_bodyid.tolist()):
        size[body] = max(size[body], _distance(xipos[body], xanchor[j]))
        up = parent[body]
        size[up] = max(size[up], _distance(xipos[up], xanchor[j]))
    size[0] = 0.0
    rbound, first, count = m.geom_rbound.tolist(), m.body_geomadr.tolist(), m.body_geomnum.tolist()
    for body in range(1, m.nbody):
        for g in range(first[body], first[body] + count[body]):
            if rbound[g] > 0:
                size[body] = max(size[body], rbound[g] + _distance(xipos[body], geom_xpos[g]))
    return [0.0] + [max(s, 1e-5) for s in size[1:]]


@dataclasses.dataclass
class CompiledScene:
    """A compiled model of one object, hand and scoop, and where its per-episode values sit.

    Attributes:
        obj, hand_spec, scoop: what it was built from (the object and the hand compared by identity, the scoop
            by value).
        model: the compiled model; :meth:`place` rewrites it for the next episode.
        hand: the :class:`~scoop_gym.sim.mujoco.model.HandModel` of its hand.
        surfaces: every geom's surface, the object's with the friction of the last :meth:`place`.
        moments: the object's principal moments of inertia at its nominal mass, kg·m².
        time_step: the physics step, s.
        data: the model's data, reset by :meth:`place` for the next episode.
        soft: the model's :class:`~scoop_gym.sim.mujoco.soft.SoftPairs`, restarted for the next episode.
    """

    obj: object
    hand_spec: object
    scoop: object
    model: mujoco.MjModel
    hand: object
    surfaces: list[Surface]
    moments: list[float]
    time_step: float
    data: mujoco.MjData
    soft: object

    def __post_init__(self):
        m = self.model
        self._wall = m.body("wall").id
        self._object = m.body("object").id
        self._object_qpos = int(m.jnt_qposadr[m.joint("object").id])
        self._carrier = m.body("wrist_x").id
        self._palm = m.body("hand").id
        geom_surface = {m.geom(s.geom).id: k for k, s in enumerate(self.surfaces)}
        owners = [s.owner for s in self.surfaces]
        # The pairs with the object, whose friction is the layout's: (pair, surface index, surface index).
        self._object_pairs = []
        for i, (g1, g2) in enumerate(zip(m.pair_geom1.tolist(), m.pair_geom2.tolist(), strict=True)):
            a, b = geom_surface[g1], geom_surface[g2]
            if "object" in (owners[a], owners[b]):
                self._object_pairs.append((i, a, b))

    def matches(self, obj, hand_spec, scoop) -> bool:
        return obj is self.obj and hand_spec is self.hand_spec and scoop == self.scoop

    def place(self, layout, wall_centre, position, orientation) -> mujoco.MjData | None:
        """Write the episode's values into the model: the wall at ``wall_centre`` (m, world) turned by the
        layout's wall angle, the object's yaw, mass and friction, the hand's start ``position`` (m) and
        ``orientation`` (xyzw), then MuJoCo's derived constants and the statistics. Returns :attr:`data` reset
        (the state a fresh ``MjData`` has) and after ``mj_forward`` (the scene at rest, the hand open), or None,
        nothing written, if the layout would change the model's structure (a pair's friction dimension), which
        takes a compile. The soft pairs are then restarted by the world (``soft.start``)."""
        from scoop_gym.sim.mujoco.model import wxyz
        from scoop_gym.sim.transforms import quaternion_from_euler

        surfaces = [dataclasses.replace(s, friction=layout.object_friction) if s.owner == "object" else s
                    for s in self.surfaces]
        pairs = [(i, pair_parameters(surfaces[a], surfaces[b], self.time_step)) for i, a, b in self._object_pairs]
        m = self.model
        if any(p["condim"] != int(m.pair_dim[i]) for i, p in pairs):
            return None
        self.surfaces = surfaces
        for i, p in pairs:
            m.pair_friction[i] = p["friction"]
        m.body_pos[self._wall] = [float(v) for v in wall_centre]
        m.body_quat[self._wall] = normalized(wxyz(quaternion_from_euler([0.0, 0.0, layout.wall_angle])))
        yaw = normalized(wxyz(quaternion_from_euler([0.0, 0.0, layout.object_yaw])))
        m.body_quat[self._object] = yaw
        # The free joint's reference and spring pose are the body's pose (at the origin, model.add_object).
        q = self._object_qpos
        m.qpos0[q + 3:q + 7] = yaw
        m.qpos_spring[q + 3:q + 7] = yaw
        m.body_mass[self._object] = layout.object_mass
        m.body_inertia[self._object] = (np.asarray(self.moments) * (layout.object_mass / self.obj.mass)).tolist()
        start = [float(v) for v in position]
        # The carrier's inertial frame sits at its body offset (what the compiler makes of its explicit inertial
        # without ipos).
        m.body_pos[self._carrier] = start
        m.body_ipos[self._carrier] = start
        m.body_quat[self._palm] = normalized(wxyz(orientation))
        data = self.data
        mujoco.mj_setConst(m, data)
        mujoco.mj_resetData(m, data)  # the state a fresh MjData starts in
        mujoco.mj_forward(m, data)
        model_statistics(m, data)
        return data
