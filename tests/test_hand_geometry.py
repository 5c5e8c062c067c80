"""The SoftHand's palm, finger bases and {H} follow the URDF's palm link (docs/modelling.md, hands)."""

from __future__ import annotations

import numpy as np
import pytest

from scoop_gym.design import CATALOGS
from scoop_gym.hands import get_hand

SOFTHAND = get_hand("softhand")
BASES = {f.name: np.array(f.base) * 1e3 for f in SOFTHAND.fingers}  # mm in {H}


def test_finger_axes_lie_behind_the_palm_face_as_in_the_urdf():
    """URDF palm link: finger origins at x = −3.3 mm, the thumb's at 5.67 mm, the palm mesh's face at 10.6 mm."""
    for name in ("index", "middle", "ring", "little"):
        assert BASES[name][2] == pytest.approx(-13.9, abs=0.01)
    assert BASES["thumb"][2] == pytest.approx(-4.93, abs=0.01)


def test_finger_and_thumb_bases_keep_the_urdf_offsets():
    """URDF (mm): index (−3.3, 19.5, 93.70), middle (…, 0, 100.70), ring (…, −19.5, 93.70), little (…, −39, 83.70),
    thumb (5.67, 29.62, 55.31); finger direction z -> −x_H, index side y -> +y_H."""
    urdf = {"index": (19.5, 93.6994), "middle": (0.0, 100.699), "ring": (-19.5, 93.6994),
            "little": (-39.0, 83.6994), "thumb": (29.616, 55.314)}
    for name, (y, z) in urdf.items():
        d = BASES[name] - BASES["index"]
        np.testing.assert_allclose(d[:2], [-(z - 93.6994), y - 19.5], atol=0.01, err_msg=name)


def test_palm_covers_the_mesh_face_and_its_heel_clears_the_catalog_plates():
    """The palm box spans the mesh face's 100.7 mm from the heel to 7 mm past the index base; the heel lies short of
    every SoftHand plate's back face (δx − t/2), so a plate meets the wall before the palm."""
    length = SOFTHAND.palm_size[0] * 1e3
    heel = SOFTHAND.palm_center_x * 1e3 + length / 2
    assert length == pytest.approx(100.7)
    assert heel - length == pytest.approx(BASES["index"][0] - 7.0, abs=0.01)
    for name, plate in CATALOGS["softhand"].items():
        assert (plate.dx - plate.thickness / 2) * 1e3 > heel, name


# -- one finger shape for the evaluator and both engines (physics version 5) ---------------------------------------
def _engine_capsules(engine: str, hand: str) -> tuple[list[tuple[np.ndarray, np.ndarray, float]], dict]:
    """Close ``hand`` freely (no scoop, in the air, z_H down) on ``engine`` and read every phalanx's capsule from
    the engine's own shape data: its segment's two ends in {H} (m) and its radius (m), in spec order; and the
    joint angles each finger came to rest at (rad), by finger."""
    import math

    from scoop_gym.sim import make_world
    from scoop_gym.sim.transforms import matrix_from_quaternion, quaternion_from_euler

    spec = get_hand(hand)
    world = make_world(engine)
    try:
        orientation = quaternion_from_euler([math.pi, 0.0, 0.0])
        h = world.add_hand(spec, None, [0.0, 0.0, 0.5], orientation)
        h.set_closure(1.0)
        h.hold(int(round((spec.closure_time + 0.5) / world.settings.time_step)), world.physics_step)
        R_h, o_h = matrix_from_quaternion(orientation), h.position()
        to_hand = lambda p: R_h.T @ (np.asarray(p) - o_h)  # noqa: E731
        capsules, angles = [], {}
        if engine == "pybullet":
            pb = world.client
            states = pb.getJointStates(h.id, h.body.finger_joints)
            links = iter(h.body.finger_joints)
            for finger in spec.fingers:
                angles[finger.name] = np.array([s[0] for s in states[:len(finger.joints)]])
                states = states[len(finger.joints):]
                for j in finger.joints:
                    link = next(links)
                    if j.length == 0:
                        continue
                    (shape,) = pb.getCollisionShapeData(h.id, link)
                    assert shape[2] == pb.GEOM_CAPSULE
                    height, radius = shape[3][0], shape[3][1]
                    # PyBullet gives a link's shape frame in the link's inertial frame (getLinkState's first two).
                    frame = pb.getLinkState(h.id, link, computeForwardKinematics=True)
                    R = matrix_from_quaternion(frame[1])
                    centre = np.asarray(frame[0]) + R @ np.asarray(shape[5])
                    axis = R @ matrix_from_quaternion(shape[6])[:, 2]
                    capsules.append((to_hand(centre - axis * height / 2), to_hand(centre + axis * height / 2),
                                     radius))
        else:
            import mujoco

            m, d = world.model, world.data
            for finger in spec.fingers:
                angles[finger.name] = np.array([d.qpos[m.jnt_qposadr[m.joint(f"{finger.name}{k}").id]]
                                                for k in range(len(finger.joints))])
                for k, j in enumerate(finger.joints):
                    if j.length == 0:
                        continue
                    g = m.geom(f"{finger.name}{k}").id
                    assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE
                    radius, half = m.geom_size[g][:2]
                    axis = d.geom_xmat[g].reshape(3, 3)[:, 2]
                    centre = d.geom_xpos[g]
                    capsules.append((to_hand(centre - axis * half), to_hand(centre + axis * half), float(radius)))
        return capsules, angles
    finally:
        world.close()


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
@pytest.mark.parametrize("hand", ["ssg", "softhand"])
def test_the_evaluators_closed_fingers_are_the_engines_capsules(engine, hand):
    """Closed freely, each engine's phalanges are capsules whose ends and radius are the evaluator's (its forward
    kinematics at the angles the joints came to rest at) to 1 mm, and the evaluator's spheres cover each capsule
    to within the kinematics' tolerance: the design objective scores the fingers the trials simulate."""
    if engine == "mujoco":
        pytest.importorskip("mujoco")
    from scoop_gym.hands.kinematics import ENVELOPE_TOLERANCE, finger_chains

    capsules, angles = _engine_capsules(engine, hand)
    expected = []
    for finger, chain in zip(get_hand(hand).fingers, finger_chains(get_hand(hand)), strict=True):
        q = angles[finger.name]
        reference = np.clip(chain.closed, [j.lower for j in finger.joints], [j.upper for j in finger.joints])
        assert np.all(np.abs(q - reference) < 0.12), "the fingers should have closed"
        points, link, radius = chain.phalanx_points(q[None])
        for j in sorted(set(link.tolist())):
            ours = points[0][link == j]
            expected.append((ours[0], ours[-1], float(radius[link == j][0]), ours))
    assert len(capsules) == len(expected)
    for (a, b, r), (ea, eb, er, spheres) in zip(capsules, expected, strict=True):
        assert r == pytest.approx(er, abs=1e-9)
        np.testing.assert_allclose(a, ea, atol=1e-3)
        np.testing.assert_allclose(b, eb, atol=1e-3)
        # The spheres' envelope: every point of the capsule's surface within the tolerance of a sphere's.
        t = np.linspace(0.0, 1.0, 200)[:, None]
        axis_points = ea + t * (eb - ea)
        gaps = np.linalg.norm(axis_points[:, None, :] - spheres[None], axis=2).min(axis=1)
        depth = er - np.sqrt(np.maximum(er * er - gaps * gaps, 0.0))  # how far the envelope dips there
        assert depth.max() <= ENVELOPE_TOLERANCE + 1e-9
