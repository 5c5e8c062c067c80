"""The quasi-static design evaluator: kinematics, convex geometry, feasibility, closure, contacts, quality."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pybullet
import pytest

from scoop_gym.design import CATALOGS
from scoop_gym.design.space import SPACE_DIM, from_unit_cube, scoop_of, to_unit_cube
from scoop_gym.grasp.convex import ConvexBody
from scoop_gym.grasp.quality import QUALITY_METRICS, gii, grasp_matrix
from scoop_gym.grasp.topgrasp import INFEASIBLE_SCORE, MAX_RISE, TopGraspEvaluator, _hand_rotation
from scoop_gym.hands import FingerSpec, HandSpec, JointSpec, get_hand
from scoop_gym.hands.kinematics import finger_chains
from scoop_gym.objects import ObjectSpec, get_object
from scoop_gym.sim.bullet import BulletWorld
from scoop_gym.sim.bullet.hand import build_hand

# The SSG of physics version 4: open fingers 20° from z_H (their capsules reach 101 mm below the palm), closed
# angles 0.95 / 0.60 / 0.30 rad that bring the free fingertips past OS's face. A hand whose free fingers reach
# the plate, for the tests of the evaluator's mechanics that the version-5 SSG (fingers that stop short of the
# plate, open fingers ending above 1A's tip; docs/modelling.md) cannot show. The dynamic checks quoted in
# these tests were made with it, at version 4.
REACHING_SSG = dataclasses.replace(get_hand("ssg"), fingers=tuple(
    dataclasses.replace(f, base_rpy=(0.0, -0.35, 0.0), joints=tuple(
        dataclasses.replace(j, closed=c, stiffness=None) for j, c in zip(f.joints, (0.95, 0.60, 0.30), strict=True)))
    for f in get_hand("ssg").fingers))


def _aligned(design, wall_angle: float) -> np.ndarray:
    """Design vector of a catalog scoop with the hand turned so the plate is parallel to the wall."""
    return np.r_[design.to_vector(), wall_angle + design.gamma_s]


@pytest.mark.parametrize("hand", ["ssg", "softhand"])
def test_finger_kinematics_match_pybullet(hand):
    spec = get_hand(hand)
    sim = BulletWorld()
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
    # This hand's open fingers hang ~100 mm below the palm: a 65 mm scoop (1A) ends high beside a
    # 120 mm can, as in the dynamic trials' scoop_did_not_fit; a 130 mm plate reaches down.
    can = get_object("pringles_standing")
    evaluator = TopGraspEvaluator(REACHING_SSG, can, 0.0)
    short = evaluator.evaluate(_aligned(CATALOGS["ssg"]["1A"], 0.0))
    long = evaluator.evaluate(np.array([0.05, 0.0, 0.13, 0.07, 0.0, 0.0]))
    assert long.feasible
    assert long.tip_height < short.tip_height if short.feasible else short.reason == "scoop_did_not_fit"
    box = get_object("large_box")  # 70 mm tall and 160 mm wide: the SSG's fingers land on it
    assert all(not TopGraspEvaluator(REACHING_SSG, box, 0.0).evaluate(_aligned(d, 0.0)).feasible
               for d in CATALOGS["ssg"].values() if d is not None)


def test_objective_is_invariant_to_turning_a_round_object_with_its_wall():
    can = get_object("drink_can")  # rotationally symmetric
    x = _aligned(CATALOGS["softhand"]["2C"], 0.0)
    a = TopGraspEvaluator("softhand", can, 0.0).evaluate(x)
    b = TopGraspEvaluator("softhand", can, 1.3).evaluate(x + [0, 0, 0, 0, 0, 1.3])
    # The 48-gon hull is not exactly round: contacts shift by a fraction of a millimetre.
    assert a.feasible and b.feasible
    assert b.quality == pytest.approx(a.quality, abs=0.03)


@pytest.mark.parametrize("quality", ["min_singular_value", "ferrari_canny", "force_margin"])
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
    short = [TopGraspEvaluator(REACHING_SSG, wrench, a).evaluate(_aligned(CATALOGS["ssg"]["OS"], a))
             for a in (0.0, 2.0)]
    assert all(r.reason == "scoop_did_not_fit" for r in short)
    long = [TopGraspEvaluator(REACHING_SSG, wrench, a).evaluate(np.array([0.05, 0.0, 0.12, 0.07, 0.0, a]))
            for a in (0.0, 2.0)]
    assert all(r.feasible and r.tip_height <= max_tip_height(wrench.height) for r in long)


def _probe_hand(side: float) -> HandSpec:
    """One finger in the plane across the wall, at y_H = ``side``, pointing away from the object when open.

    Closing swings its long proximal phalanx down onto the table beside the object while the two distal
    phalanges curl back toward the object (joint angles 0 -> (-1.2, 2.5, 1.5) rad).
    """
    joints = (
        JointSpec(0.06, 0.02, 0.016, 0.01, axis=(1.0, 0.0, 0.0), closed=-1.2, lower=-3.0, upper=3.0, max_torque=0.4),
        JointSpec(0.03, 0.02, 0.016, 0.01, axis=(1.0, 0.0, 0.0), closed=2.5, lower=-3.0, upper=4.0, max_torque=0.3),
        JointSpec(0.035, 0.02, 0.016, 0.01, axis=(1.0, 0.0, 0.0), closed=1.5, lower=-3.0, upper=4.0, max_torque=0.2),
    )
    finger = FingerSpec("probe", base=(0.025, side, 0.0), base_rpy=(1.2, 0.0, 0.0), joints=joints)
    return HandSpec("probe", palm_size=(0.09, 0.075, 0.03), palm_mass=0.2, palm_center_x=0.0, fingers=(finger,))


PROBE_BOX = ObjectSpec("probe_box", 0.1, "box", {"size": [0.03, 0.04, 0.05]})
PROBE_DESIGN = np.array([0.05, 0.0, 0.07, 0.07, 0.0, 0.0])  # a 70 mm plate parallel to the wall (γc = 0)


def test_fingertips_closing_into_the_table_lift_the_wrist_and_close_on_the_object():
    # OS beside a soup can: this hand's open fingers lean 20° away from the plate, so closing first swings their
    # tips 5.6 mm lower, into the table the slide ended on. In dynamic trials the wrist rises (the controller
    # yields to the push), the tips slide along the table, and both fingers close on the can (joint angles
    # 0.34 / 0.21 / 0.19 rad) and lift it; the evaluator used to stop them at the first closure step.
    can = get_object("tomato_soup_can")
    verdict = TopGraspEvaluator(REACHING_SSG, can, 0.0).evaluate(_aligned(CATALOGS["ssg"]["OS"], 0.0))
    assert verdict.feasible
    assert verdict.rise == pytest.approx(0.0056, abs=5e-4)
    assert 0.0 < verdict.rise <= MAX_RISE
    assert {"left", "right"} <= set(verdict.contact_sources) and verdict.quality > 0.0
    closed = np.array([j.closed for j in REACHING_SSG.fingers[0].joints])
    for q in verdict.finger_angles:  # well past the first closure step (σ = 1/24), short of full closure
        assert np.all(q > 0.15 * closed) and np.all(q < closed)
    # The fingers end on (not in) the table.
    for chain, q in zip(finger_chains(REACHING_SSG), verdict.finger_angles, strict=True):
        points, _, radius = chain.phalanx_points(q[None])
        world = points[0] @ _hand_rotation(0.0).T + verdict.hand_position + [0.0, 0.0, verdict.rise]
        assert np.all(world[:, 2] >= radius - 1e-9)


def test_a_finger_on_the_table_slides_along_it_and_the_wrist_rises_at_most_max_rise():
    # The probe finger swings its long proximal phalanx down onto the table beside the box: the wrist rises by
    # what keeps it on the table, and the table does not stop it (it slides along it); it closes fully in the
    # air beside the box, making no finger contact.
    hand = _probe_hand(-0.06)
    verdict = TopGraspEvaluator(hand, PROBE_BOX, 0.0).evaluate(PROBE_DESIGN)
    assert verdict.feasible
    chain = finger_chains(hand)[0]
    sigma = np.linspace(0.0, 1.0, 25)
    free, _, radius = chain.phalanx_points(sigma[:, None] * chain.closed)
    dive = float((free[..., 2] + radius).max())  # the freely closing finger's deepest reach below the palm
    assert verdict.rise == pytest.approx(dive - verdict.hand_position[2]) and 0.0 < verdict.rise < MAX_RISE
    np.testing.assert_allclose(verdict.finger_angles[0], chain.closed)  # not stopped by the table
    assert verdict.finger_contacts == 0
    # Nearer the box, the same finger sweeps over the table onto the box.
    near = TopGraspEvaluator(_probe_hand(-0.025), PROBE_BOX, 0.0).evaluate(PROBE_DESIGN)
    assert near.finger_contacts >= 1
    # The SoftHand's straight fingers swing 64 mm down as they close: with 2A's short plate the hand ends low
    # beside a tuna can, the wrist rises only MAX_RISE (9.5 mm in a dynamic trial), and the fingers sweep
    # the table onto the can.
    can = get_object("tuna_fish_can")
    low = TopGraspEvaluator("softhand", can, 0.0).evaluate(_aligned(CATALOGS["softhand"]["2A"], 0.0))
    assert low.feasible and low.rise == pytest.approx(MAX_RISE)
    assert len({s for s in low.contact_sources if s != "plate"}) >= 3 and low.quality > 0.0


@pytest.mark.parametrize(("depth", "dx", "pressed"), [(0.02, 0.05, True), (0.02, 0.08, False),
                                                     (0.012, 0.05, True), (0.012, 0.07, False)])
def test_fingers_close_on_the_object_pushed_onto_the_plate(depth, dx, pressed, monkeypatch):
    # A slab 60 mm tall and wide, `depth` thick, against the wall; a 101 mm plate at δx. This hand's closed fingers
    # reach 8 mm past OS's face (δx 50 mm): they push the slab onto a plate there, not onto one 20–30 mm
    # farther. Dynamic trials (3 seeds each) agree: 3/3 successes where pressed, 3/3 slips with the fingers
    # fully closed and touching nothing where not.
    slab = ObjectSpec("slab", 0.1, "box", {"size": [depth, 0.06, 0.06]})
    design = np.array([dx, 0.0, 0.101, 0.07, 0.0, 0.0])
    verdict = TopGraspEvaluator(REACHING_SSG, slab, 0.0).evaluate(design)
    assert verdict.feasible and "plate" in verdict.contact_sources
    assert (verdict.finger_contacts > 0 and verdict.quality > 0.0) == pressed
    if not pressed:
        assert verdict.quality == 0.0
        # Where the slab stood, before it is pushed, the fingers would have touched it.
        monkeypatch.setattr(TopGraspEvaluator, "squeeze", False)
        assert TopGraspEvaluator(REACHING_SSG, slab, 0.0).evaluate(design).finger_contacts >= 2


def test_a_grasp_without_a_finger_contact_scores_zero_on_every_index():
    # Set 35 mm farther out, the finger sweeps over the table and curls into the air: only the plate touches.
    evaluator = TopGraspEvaluator(_probe_hand(-0.06), PROBE_BOX, 0.0)
    verdict = evaluator.evaluate(PROBE_DESIGN)
    assert verdict.feasible and verdict.finger_contacts == 0
    assert set(verdict.contact_sources) == {"plate"} and len(verdict.contact_sources) >= 3
    assert verdict.quality == 0.0
    assert verdict.objective == pytest.approx(1.0)  # the alignment term alone: the design stays feasible
    for metric in QUALITY_METRICS:
        assert evaluator.quality_of(verdict, metric) == 0.0, metric
    # The geometric index alone would have scored the plate's three non-collinear contacts.
    assert gii(grasp_matrix(verdict.contact_points, None, evaluator.com, evaluator.char_length)) > 0


def test_force_margin_in_the_evaluator_uses_friction_mass_and_the_drives():
    x = _aligned(CATALOGS["ssg"]["OS"], 0.0)
    can = get_object("drink_can")
    evaluator = TopGraspEvaluator(REACHING_SSG, can, 0.0, quality="force_margin")
    verdict = evaluator.evaluate(x)
    assert verdict.feasible and verdict.finger_contacts >= 2
    ctx = verdict.context
    spec = REACHING_SSG
    plate = np.array([s == "plate" for s in verdict.contact_sources])
    np.testing.assert_allclose(ctx.mu[plate], spec.scoop_friction * can.friction)
    np.testing.assert_allclose(ctx.mu[~plate], spec.finger_friction * can.friction)
    assert ctx.mass == can.mass
    # Plate contacts load only the hinge (its yield torque); finger contacts only their own finger's joints.
    assert np.all(ctx.levers[:-1, plate] == 0) and np.all(ctx.levers[-1, ~plate] == 0)
    assert ctx.torque_limits[-1] == spec.hinge_yield
    assert np.all(ctx.torque_limits[:-1] <= [j.max_torque for f in spec.fingers for j in f.joints])
    assert verdict.quality > 0.0
    assert verdict.objective == pytest.approx(verdict.quality + 1.0)
    # The same contacts on a heavier can: a smaller margin.
    margins = []
    for mass in (0.05, 0.2, 0.8):
        heavier = TopGraspEvaluator(REACHING_SSG, dataclasses.replace(can, mass=mass), 0.0, quality="force_margin")
        result = heavier.evaluate(x)
        np.testing.assert_allclose(result.contact_points, verdict.contact_points)
        margins.append(result.quality)
    assert margins[0] > margins[1] > margins[2] >= 0.0
    # A GII evaluator gives the same margin for the same contacts.
    gii_evaluator = TopGraspEvaluator(REACHING_SSG, can, 0.0)
    assert gii_evaluator.quality_of(gii_evaluator.evaluate(x), "force_margin") == pytest.approx(verdict.quality)


# -- the fidelity study's selection / held-out halves (no dynamics: fake outcomes) -----------------------------
def _combination(pair: str, obj: str, source: str, feasible: bool, index: float, success: int, trials: int = 4):
    from scoop_gym.agents.design.fidelity import Combination

    indices = {"gii": index, "force_margin": 2 * index, "plate_contacts": 2}
    return Combination(pair, obj, 0.0, source, {"length": 0.1}, feasible, (index + 1.0) if feasible else 0.0,
                       index, success, trials, indices, index)


def test_fidelity_summary_splits_pairs_by_object_and_reports_the_held_out_rho():
    from scoop_gym.agents.design.fidelity import summarize

    combos = []
    # Objects a, c (selection): the index ranks success; objects b, d (held out): it ranks it backwards.
    for obj, sign in (("a", 1), ("b", -1), ("c", 1), ("d", -1)):
        for k in range(2):
            pair = f"{obj}#{k}"
            for j, value in enumerate((0.1, 0.2, 0.3, 0.4)):
                combos.append(_combination(pair, obj, f"s{j}", True, value, 1 + j if sign > 0 else 4 - j))
            combos.append(_combination(pair, obj, "OS", False, 0.0, 0))
    summary = summarize(combos, "force_margin")
    split = summary["split"]
    assert split["selection"] == ["a#0", "a#1", "c#0", "c#1"] and split["held_out"] == ["b#0", "b#1", "d#0", "d#1"]
    assert split["n_feasible"] == {"selection": 16, "held_out": 16}
    assert summary["quality"] == "force_margin"
    assert summary["spearman_objective_success_feasible_selection"] == pytest.approx(1.0)
    assert summary["spearman_objective_success_feasible"] == pytest.approx(-1.0)  # the held-out half
    by_half = summary["spearman_feasible_by_index_split"]
    assert by_half["selection"]["gii"] == pytest.approx(1.0) and by_half["held_out"]["gii"] == pytest.approx(-1.0)
    assert by_half["selection"]["plate_contacts"] is None  # constant: undefined
    # The keys that were there before stay.
    for key in ("spearman_objective_success", "spearman_gii_success_feasible", "spearman_feasible_by_index",
                "spearman_within_pair_mean", "success_feasible", "by_source"):
        assert key in summary


def test_fidelity_study_scores_the_chosen_quality_and_records_the_split(tmp_path, monkeypatch):
    import json
    from types import SimpleNamespace

    import scoop_gym.agents.design.fidelity as fidelity

    os_ = CATALOGS["ssg"]["OS"]
    run = tmp_path / "run"
    run.mkdir()
    rows = [{"pair": f"{name}#0", "index": i, "object": name, "wall_angle": 0.3 * i, "hand": "ssg",
             **dict(zip(("dx", "dy", "length", "width", "gamma_s"), os_.to_vector(), strict=True)),
             "quality": "gii"} for i, name in enumerate(("drink_can", "tea_box", "plush_toy"))]
    (run / "designs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    calls = []

    def fake_trials(specs, path, **_):  # dynamics stand-in: long plates succeed on even seeds
        calls.append(len(specs))
        return [SimpleNamespace(success=spec.scoop.length > 0.08 and spec.seed % 2 == 0) for spec in specs]

    monkeypatch.setattr(fidelity, "run_logged", fake_trials)
    summary = fidelity.run_fidelity(run, pairs=3, random_designs=1, trials=2, objects="training",
                                    quality="force_margin")
    assert calls == [3 * 6 * 2]  # 3 pairs × (design + 4 catalog + 1 random) × 2 trials
    saved = json.loads((run / "fidelity" / "fidelity.json").read_text())
    assert saved["summary"] == summary
    assert summary["quality"] == "force_margin"
    assert summary["split"]["selection"] == ["drink_can#0", "plush_toy#0"]
    assert summary["split"]["held_out"] == ["tea_box#0"]
    assert "spearman_objective_success_feasible" in summary
    assert set(summary["spearman_feasible_by_index_split"]["held_out"]) >= set(QUALITY_METRICS)
    combos = saved["combinations"]
    # The objective is the force margin's: quality + alignment (γh is aligned, so the alignment term is 1).
    for c in combos:
        assert c["quality"] == pytest.approx(c["indices"]["force_margin"])
        if c["feasible"]:
            assert c["objective"] == pytest.approx(c["quality"] + 1.0)
    assert "held-out half" in (run / "fidelity" / "fidelity.md").read_text()
    with pytest.raises(ValueError, match="unknown quality"):
        fidelity.run_fidelity(run, pairs=1, trials=1, objects="training", quality="volume")
