"""Bullet's soft-contact law on the MuJoCo world's soft pairs (the pads, the palm, the scoop plate).

MuJoCo regularises a contact row by R = (1 − d)/d · Â, with d the pair's impedance and Â MuJoCo's estimate of
the row's inverse weight; Bullet's soft contact has R = 1/(h·E) whatever the bodies weigh
(:func:`~scoop_gym.sim.mujoco.contacts.bullet_spring`). So d must follow Â, which MuJoCo computes inside its
step, in the discrete integrator's metric M + h·D + h²·K, where the finger dampers and the wrist servos make a
phalanx or the plate weigh tens of times its mass. :class:`SoftPairs` sets d twice:

- at compile time, from an estimate: the soft link's inverse weight along the normal of its broad faces at its
  geom's centre in the starting pose (:func:`effective_metric`), plus the other body's translational one;
- once per control period, from MuJoCo's own Â of the pair's rows in that step (read back from the row's R,
  d and reference: R·(1 + h·B + h²·K_m·d)·d/(1 − d), the discrete integrator reporting R over the implicit
  spring's factor). Â changes little from step to step, so the next control step's contacts of that pair get
  Bullet's R: a pad held against an object then sinks F/K (docs/engines.md measures it).
"""

from __future__ import annotations

import mujoco
import numpy as np

from scoop_gym.sim.mujoco.contacts import Surface, bullet_spring, pair_compliance


def effective_metric(model, data, diagonal: np.ndarray | None = None) -> np.ndarray:
    """The discrete integrator's metric M + h·D + h²·K at ``data``'s pose, (nv, nv), kg (kg·m²): the mass
    matrix, and on its diagonal ``diagonal`` (default :func:`damper_diagonal`, which does not change with the
    pose)."""
    metric = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, metric)
    metric[np.diag_indices(model.nv)] += damper_diagonal(model) if diagonal is None else diagonal
    return metric


def damper_diagonal(model) -> np.ndarray:
    """h·D + h²·K of the discrete metric, (nv,): the joints' dampers, and the position servos' dampers (kv) and
    gains (kp) on their joints."""
    h = model.opt.timestep
    diagonal = model.dof_damping * h
    for i in range(model.nu):
        if model.actuator_trntype[i] == mujoco.mjtTrn.mjTRN_JOINT:
            dof = model.jnt_dofadr[model.actuator_trnid[i, 0]]
            gear = model.actuator_gear[i, 0]
            kp, kv = -model.actuator_biasprm[i, 1], -model.actuator_biasprm[i, 2]
            diagonal[dof] += gear * gear * (h * kv + h * h * kp)
    return diagonal


class SoftPairs:
    """The soft pairs of a compiled model and their Bullet springs.

    Args:
        model: the compiled model (its ``pair_solref`` and ``pair_solimp`` are written).
        data: its data at the starting pose, after ``mj_forward`` (read, not changed).
        surfaces: every geom's :class:`~scoop_gym.sim.mujoco.contacts.Surface` (their stiffness and damping).
    """

    def __init__(self, model, data, surfaces: list[Surface]):
        self.model = model
        self._h = model.opt.timestep
        self._solref, self._solimp = model.pair_solref, model.pair_solimp  # views of the model's arrays
        by_geom = {model.geom(s.geom).id: s for s in surfaces}
        # (geom1, geom2) either way round -> (pair index, K, C)
        self._pairs: dict[tuple[int, int], tuple[int, float, float]] = {}
        self._soft_pairs = []
        for i, (g1, g2) in enumerate(zip(model.pair_geom1.tolist(), model.pair_geom2.tolist(), strict=True)):
            compliance = pair_compliance(by_geom[g1], by_geom[g2])
            if compliance is not None:
                self._pairs[(g1, g2)] = self._pairs[(g2, g1)] = (i, *compliance)
                soft, other = (g1, g2) if by_geom[g1].stiffness is not None else (g2, g1)
                # The other body's translational inverse weight enters the pair's (start): its row, by body.
                self._soft_pairs.append((i, compliance, soft, int(model.geom_bodyid[other])))
        self._diagonal = damper_diagonal(model)  # the metric's dampers and gains: the same in every pose
        self.start(data)

    def start(self, data) -> None:
        """Set every soft pair's spring for the starting pose of ``data`` (after ``mj_forward``): at construction,
        and again when the world rewrites this model for another episode (:mod:`~scoop_gym.sim.mujoco.reuse`)."""
        if self._soft_pairs:  # a scene without the hand has none
            links = self._link_weights(data, {soft for _, _, soft, _ in self._soft_pairs})
            translational = self.model.body_invweight0[:, 0].tolist()
            for i, (stiffness, damping), soft, other_body in self._soft_pairs:
                # The pair's inverse weight before any contact: the soft link's, plus the other body's
                # translational body_invweight0 (the object is a free body without dampers; the world's is 0).
                self._set(i, stiffness, damping, links[soft] + translational[other_body])

    def _link_weights(self, data, geoms: set[int]) -> dict[int, float]:
        """Each soft geom's link's inverse weight, 1/kg: along the geom's thinnest axis (the normal of its broad
        faces) at its centre, in the discrete metric at the starting pose."""
        m = self.model
        metric = effective_metric(m, data, self._diagonal)
        out, jac = {}, np.zeros((3, m.nv))
        for g in sorted(geoms):
            mujoco.mj_jac(m, data, jac, None, data.geom_xpos[g], m.geom_bodyid[g])
            row = data.geom_xmat[g].reshape(3, 3)[:, int(np.argmin(m.geom_size[g]))] @ jac
            out[g] = float(row @ np.linalg.solve(metric, row))
        return out

    def _set(self, pair: int, stiffness: float, damping: float, inverse_weight: float) -> None:
        self._solref[pair], self._solimp[pair] = bullet_spring(stiffness, damping, self._h, inverse_weight)

    def track(self, data) -> None:
        """Once per control period, after a physics step: each soft pair in contact gets d from MuJoCo's own
        inverse weights of its rows in that step. A pair touching at several points (the plate under a can and
        at its edge) has one d for rows whose weights can differ twentyfold; their harmonic mean gives the rows
        stiffnesses K·Â/Â_i that sum to the pair's n·K, as n of Bullet's springs in parallel.

        Args:
            data: the world's ``MjData`` after the step.
        """
        n = data.ncon
        if not n:
            return
        h, seen, pairs = self._h, {}, self._pairs
        contacts = data.contact
        kbip = regulariser = None
        for (g1, g2), row in zip(contacts.geom[:n].tolist(), contacts.efc_address[:n].tolist(), strict=True):
            pair = pairs.get((g1, g2))
            if pair is None or row < 0:
                continue
            if kbip is None:  # this step's constraint rows, read once
                kbip, regulariser = data.efc_KBIP, data.efc_R
            k, b, d, _ = kbip[row].tolist()
            weight = float(regulariser[row]) * (1.0 + h * b + h * h * k * d) * d / (1.0 - d)
            seen.setdefault(pair, []).append(1.0 / weight)
        for (i, stiffness, damping), inverse in seen.items():
            self._set(i, stiffness, damping, len(inverse) / sum(inverse))
