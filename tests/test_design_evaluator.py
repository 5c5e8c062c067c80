"""The quasi-static design evaluator: kinematics, convex geometry, feasibility and contacts."""

from __future__ import annotations

import math

import numpy as np
import pybullet
import pytest

from scoop_gym.design import CATALOGS
from scoop_gym.design.space import SPACE_DIM, from_unit_cube, scoop_of, to_unit_cube
from scoop_gym.grasp.convex import ConvexBody
from scoop_gym.grasp.topgrasp import INFEASIBLE_SCORE, TopGraspEvaluator
from scoop_gym.hands import get_hand
from scoop_gym.hands.base import build_hand
from scoop_gym.hands.kinematics import finger_chains
from scoop_gym.objects import ObjectSpec, get_object
from scoop_gym.sim.bullet import Sim


def _aligned(design, wall_angle: float) -> np.ndarray:
    """Design vector of a catalog scoop with the hand turned so the plate is parallel to the wall."""
    return np.r_[design.to_vector(), wall_angle + design.gamma_s]


@pytest.mark.parametrize("hand", ["ssg", "softhand"])
def test_finger_kinematics_match_pybullet(hand):
    spec = get_hand(hand)
    sim = Sim()
    try:
        pb = sim.client
        position, orientation = [0.1, -0.2, 0.3], pybullet.getQuaternionFromEuler([3.1, 0.2, 0.7])
        body = build_hand(pb, spec, None, position, orientation)
        R = np.asarray(pybullet.getMatrixFromQuaternion(orientation)).reshape(3, 3)
        rng = np.random.default_rng(0)
        index = 0
        for chain in finger_chains(spec):
            q = rng.uniform(-0.3, 1.0, chain.n_joints)
            for j in range(chain.n_joints):
                pb.resetJointState(body.body, body.finger_joints[index + j], q[j])
            origins, rotations = chain.link_frames(q[None])
            for j in range(chain.n_joints):
                state = pb.getLinkState(body.body, body.finger_joints[index + j], computeForwardKinematics=1)
                link_rotation = np.asarray(pybullet.getMatrixFromQuaternion(state[5])).reshape(3, 3)
                np.testing.assert_allclose(R @ origins[0, j] + position, state[4], atol=1e-6)
                np.testing.assert_allclose(R @ rotations[0, j], link_rotation, atol=1e-6)
            index += chain.n_joints
    finally:
        sim.close()


def test_convex_body_of_a_box():
    box = ObjectSpec("box", 0.2, "box", {"size": [0.1, 0.2, 0.3]})
    body = ConvexBody(box.hull_points())
    assert len(body.normals) == 6  # coplanar triangles merged
    assert body.signed_distance(np.array([0.0, 0.0, 0.15])) == pytest.approx(-0.05)  # 5 cm from the x faces
    assert body.signed_distance(np.array([0.06, 0.0, 0.15])) == pytest.approx(0.01)
    assert body.signed_distance(np.array([1.0, 0.0, 0.15])) > 0.5  # far: the bounding-sphere bound
    t, hit = body.ray_entry(np.array([[0.2, 0.05, 0.1], [0.2, 0.5, 0.1]]), np.array([-1.0, 0.0, 0.0]))
    assert hit.tolist() == [True, False]
    assert t[0] == pytest.approx(0.15)
    top, over = body.top_height(np.array([[0.0, 0.0], [0.3, 0.0]]))
    assert over.tolist() == [True, False] and top[0] == pytest.approx(0.3)


def test_design_space_round_trip():
    u = np.random.default_rng(0).random((20, SPACE_DIM))
    np.testing.assert_allclose(to_unit_cube(from_unit_cube(u)), u, atol=1e-12)
    with pytest.raises(ValueError, match="6 entries"):
        from_unit_cube(np.zeros(5))


@pytest.mark.parametrize("wall_angle", [0.0, 2.1])
def test_catalog_scoop_grasps_a_can_with_plate_and_fingers(wall_angle):
    can = get_object("drink_can")
    evaluator = TopGraspEvaluator("ssg", can, wall_angle)
    result = evaluator.evaluate(_aligned(CATALOGS["ssg"]["OS"], wall_angle))
    assert result.feasible and result.reason is None
    assert result.alignment == pytest.approx(0.0, abs=1e-9)
    assert 0.0 < result.quality <= 1.0
    assert result.objective == pytest.approx(result.quality + 1.0)
    u = np.array([math.cos(wall_angle), math.sin(wall_angle), 0.0])
    sources = np.array(result.contact_sources)
    plate, fingers = result.contact_normals[sources == "plate"], result.contact_normals[sources != "plate"]
    assert len(plate) >= 1 and len(fingers) >= 2
    np.testing.assert_allclose(plate, np.tile(-u, (len(plate), 1)), atol=1e-9)  # the plate pushes off the wall
    assert np.all(fingers @ u > 0.3)  # fingers push the can toward the plate and the wall
    # Contacts lie on the can's surface (the hull of a 48-gon cylinder: within a millimetre).
    assert np.all(np.abs(evaluator.body.signed_distance(result.contact_points)) < 1e-3)
    # The plate ends against the wall, its tip low beside the can.
    assert result.tip_height < can.height / 2


def test_turning_the_hand_costs_alignment_and_facing_away_is_infeasible():
    evaluator = TopGraspEvaluator("softhand", get_object("tea_box"), 0.0)
    x = _aligned(CATALOGS["softhand"]["2B"], 0.0)
    aligned = evaluator.evaluate(x)
    turned = evaluator.evaluate(x + [0, 0, 0, 0, 0, 0.05])  # the plate's far edge 4 mm off the wall
    assert aligned.feasible and turned.feasible
    assert turned.alignment == pytest.approx(0.05)
    assert turned.objective - turned.quality == pytest.approx(1 / 1.05)
    # Turned 0.3 rad, the 80 mm plate's far edge stands 24 mm off the wall: it lands on the box.
    assert evaluator.evaluate(x + [0, 0, 0, 0, 0, 0.3]).reason == "scoop_did_not_fit"
    away = evaluator.evaluate(x + [0, 0, 0, 0, 0, math.pi])
    assert not away.feasible and away.reason == "plate_faces_away" and away.objective == INFEASIBLE_SCORE


def test_short_scoop_does_not_fit_beside_a_tall_object_a_long_one_does():
    # The SSG's open fingers hang ~93 mm below the palm: a 65 mm scoop (1A) ends high beside a
    # 120 mm can, as in the dynamic trials' scoop_did_not_fit; a 130 mm plate reaches down.
    can = get_object("pringles_standing")
    evaluator = TopGraspEvaluator("ssg", can, 0.0)
    short = evaluator.evaluate(_aligned(CATALOGS["ssg"]["1A"], 0.0))
    long = evaluator.evaluate(np.array([0.05, 0.0, 0.13, 0.07, 0.0, 0.0]))
    assert long.feasible
    assert long.tip_height < short.tip_height if short.feasible else short.reason == "scoop_did_not_fit"
    box = get_object("large_box")  # 70 mm tall and 160 mm wide: the SSG's fingers land on it
    assert all(not TopGraspEvaluator("ssg", box, 0.0).evaluate(_aligned(d, 0.0)).feasible
               for d in CATALOGS["ssg"].values() if d is not None)


def test_objective_is_invariant_to_turning_a_round_object_with_its_wall():
    can = get_object("drink_can")  # rotationally symmetric
    x = _aligned(CATALOGS["softhand"]["2C"], 0.0)
    a = TopGraspEvaluator("softhand", can, 0.0).evaluate(x)
    b = TopGraspEvaluator("softhand", can, 1.3).evaluate(x + [0, 0, 0, 0, 0, 1.3])
    # The 48-gon hull is not exactly round: contacts shift by a fraction of a millimetre.
    assert a.feasible and b.feasible
    assert b.quality == pytest.approx(a.quality, abs=0.03)


@pytest.mark.parametrize("quality", ["min_singular_value", "ferrari_canny"])
def test_other_quality_indices_plug_in(quality):
    evaluator = TopGraspEvaluator("ssg", get_object("tea_box"), 0.0, quality=quality)
    result = evaluator.evaluate(_aligned(CATALOGS["ssg"]["1B"], 0.0))
    assert result.feasible and result.quality >= 0.0
    with pytest.raises(ValueError, match="unknown grasp quality"):
        TopGraspEvaluator("ssg", get_object("tea_box"), 0.0, quality="volume")
    # The same index from a GII evaluator's contacts (the geometry does not depend on the index).
    gii_evaluator = TopGraspEvaluator("ssg", get_object("tea_box"), 0.0)
    verdict = gii_evaluator.evaluate(_aligned(CATALOGS["ssg"]["1B"], 0.0))
    assert gii_evaluator.quality_of(verdict, quality) == pytest.approx(result.quality, rel=1e-12)
    assert gii_evaluator.quality_of(verdict, "gii") == pytest.approx(verdict.quality, rel=1e-12)


def test_evaluate_batch_matches_single_evaluations():
    evaluator = TopGraspEvaluator("ssg", get_object("plush_toy"), 4.0)
    X = from_unit_cube(np.random.default_rng(3).random((40, SPACE_DIM)))
    scores, feasible = evaluator.evaluate_batch(X)
    singles = [evaluator.evaluate(x) for x in X]
    np.testing.assert_array_equal(scores, [r.objective for r in singles])
    np.testing.assert_array_equal(feasible, [r.feasible for r in singles])
    assert 0 < feasible.sum() < len(X)  # random designs: some fit, some do not
    assert np.all(scores[~feasible] == INFEASIBLE_SCORE) and np.all(scores[feasible] > INFEASIBLE_SCORE)
    assert scoop_of(X[0]).length == pytest.approx(X[0, 2])


def test_thin_objects_can_be_scooped():
    from scoop_gym.scene.task import max_tip_height

    assert max_tip_height(0.10) == pytest.approx(0.09)  # 1 cm below the top...
    assert max_tip_height(0.006) == pytest.approx(0.003)  # ...but never above half the height
    wrench = get_object("adjustable_wrench")  # 6 mm thick, lying flat
    # OS's tip ends 5 mm up (the open fingertips reach the table first): not under the wrench.
    # A 120 mm plate reaches past the fingertips, down to the table.
    short = [TopGraspEvaluator("ssg", wrench, a).evaluate(_aligned(CATALOGS["ssg"]["OS"], a)) for a in (0.0, 2.0)]
    assert all(r.reason == "scoop_did_not_fit" for r in short)
    long = [TopGraspEvaluator("ssg", wrench, a).evaluate(np.array([0.05, 0.0, 0.12, 0.07, 0.0, a]))
            for a in (0.0, 2.0)]
    assert all(r.feasible and r.tip_height <= max_tip_height(wrench.height) for r in long)
