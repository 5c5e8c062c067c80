"""Physics behaviour a user would notice: scoops matter, failures are named, blow-ups are caught.

Each comparison runs the scripted controller on a fixed wall angle with the env's full
randomization (gap, yaw, friction, mass), a handful of seeds per condition.
"""

from __future__ import annotations

import numpy as np
import pytest
from resting import rest_drift

from scoop_gym import ScoopGraspController, run_trials
from scoop_gym.control.action import encode_action
from scoop_gym.envs.scoop_grasp import ScoopGraspEnv
from scoop_gym.objects import ObjectSpec

TRIALS = 5
# A thin flat object lying on the table, 30 mm tall.
FLAT_BOX = ObjectSpec(name="flat_box", mass=0.15, shape="box", params={"size": [0.08, 0.15, 0.03]})


def _rate(hand: str, scoop, obj, angle: float = 0.4) -> float:
    outcomes = run_trials(hand, scoop, obj, trials=TRIALS, seed=100, wall_angles=angle, workers=1)
    return sum(o.success for o in outcomes) / len(outcomes)


@pytest.mark.parametrize("obj", ["pringles_standing", "cereal_bowl"])
def test_softhand_needs_a_scoop_against_the_wall(obj):
    """Without a scoop the SoftHand pushes the object into the wall and cannot lift it; 2C can."""
    assert _rate("softhand", "none", obj) <= 0.2
    assert _rate("softhand", "2C", obj) >= 0.6


def test_softhand_box_against_the_wall_needs_a_scoop():
    """The 75 x 135 x 65 mm tea box lying against the wall: the hand alone cannot hold its flat faces, a scoop
    between box and wall gives the fingers something to press it onto."""
    assert _rate("softhand", "none", "tea_box") <= 0.2
    assert _rate("softhand", "2C", "tea_box") >= 0.6


def test_softhand_large_box_needs_a_scoop():
    """The 120 x 160 x 70 mm box lying against the wall: without a scoop the fingers only push it into the wall;
    with 2C the hand lifts it."""
    assert _rate("softhand", "none", "large_box") <= 0.2
    assert _rate("softhand", "2C", "large_box") >= 0.6


def test_ssg_designed_scoop_beats_original_on_a_bowl():
    """The longer, offset 1C scoop holds a cereal bowl against the wall that the original scoop drops (physics
    version 5: 5 of 5 against 2 of 5 at wall angle 0.4; over the training table's 20 trials 100 % against 25 %)."""
    assert _rate("ssg", "1C", "cereal_bowl") >= _rate("ssg", "OS", "cereal_bowl") + 0.4


def test_ssg_thin_flat_object_needs_scoop_length():
    """A 30 mm flat box: the 101 mm original scoop gets under the fingers' reach, the 65 mm 1A does not."""
    assert _rate("ssg", "OS", [FLAT_BOX]) >= 0.6
    assert _rate("ssg", "1A", [FLAT_BOX]) <= 0.2


def test_an_object_too_deep_for_the_hand_fails_with_a_named_reason():
    """A box 200 mm deep does not fit between the SSG's fingers and its original scoop (the open fingers, 58° out,
    end about 165 mm from the plate; the training set's 120 mm large box fits since physics version 5)."""
    deep = ObjectSpec("deep_box", 0.3, "box", {"size": [0.20, 0.16, 0.07]})
    outcomes = run_trials("ssg", "OS", [deep], trials=3, seed=0, wall_angles=0.4, workers=1)
    assert not any(o.success for o in outcomes)
    assert {o.failure_reason for o in outcomes} <= {"scoop_did_not_fit", "slip_during_lift", "dropped"}


def test_success_rates_depend_on_the_scoop_within_an_object():
    """On one object, the catalog scoops do not all score alike (the benchmark discriminates)."""
    outcomes = run_trials("softhand", "none,2A,2B,2C", "tea_box", trials=3, seed=0, wall_angles=0.4,
                          workers=1)
    rates = {}
    for o in outcomes:
        rates.setdefault(o.scoop, []).append(o.success)
    means = [np.mean(v) for v in rates.values()]
    assert max(means) - min(means) >= 0.5


def test_no_wall_contact_is_reported_when_the_hand_never_reaches_the_wall():
    """An agent that never moves toward the wall fails with ``no_wall_contact``."""
    env = ScoopGraspEnv(hand="ssg", scoop="OS", object="drink_can", wall_angle=0.0, max_episode_steps=40)
    obs, info = env.reset(seed=0)
    for t in range(40):
        obs, _, terminated, truncated, info = env.step(encode_action([0.0, 0.0, 0.0], 1.0 if t > 5 else 0.0))
        if terminated or truncated:
            break
    env.close()
    assert truncated and not info["is_success"]
    assert info["failure_reason"] == "no_wall_contact"


def test_physics_blow_up_ends_the_episode_with_a_reason():
    """A body thrown at 40 m/s is a blow-up: the episode terminates as ``unstable``."""
    env = ScoopGraspEnv(hand="ssg", scoop="OS", object="drink_can", wall_angle=0.0)
    obs, _ = env.reset(seed=0)
    obj = env.world.body("object")
    env.world.client.resetBaseVelocity(obj, [0.0, 0.0, 40.0], [0.0, 0.0, 0.0])
    _, _, terminated, _, info = env.step(encode_action([0.0, 0.0, 0.0], 0.0))
    env.close()
    assert terminated and info["failure_reason"] == "unstable"


def test_scripted_controller_follows_the_phase_sequence():
    """A successful scripted grasp goes through approach, slide, close and lift, in order."""
    env = ScoopGraspEnv(hand="softhand", scoop="2C", object="tea_box", wall_angle=0.4)
    ctrl = ScoopGraspController(env.control_dt)
    obs, info = env.reset(seed=100)
    phases = [info["phase"]]
    while True:
        obs, _, terminated, truncated, info = env.step(ctrl(obs))
        if info["phase"] != phases[-1]:
            phases.append(info["phase"])
        if terminated or truncated:
            break
    env.close()
    assert info["is_success"]
    assert phases == ["approach", "slide", "close", "lift"]


def test_slide_holds_the_normal_force_near_its_set_point():
    """During the slide the PI loop keeps the wall force near 2 N (not the 50–90 N of a rigid plate)."""
    env = ScoopGraspEnv(hand="ssg", scoop="OS", object="drink_can", wall_angle=1.0, randomize=False)
    ctrl = ScoopGraspController(env.control_dt)
    obs, info = env.reset(seed=0)
    forces = []
    while True:
        obs, _, terminated, truncated, info = env.step(ctrl(obs))
        if ctrl.phase.name == "SLIDE" and info["phase"] == "slide":
            forces.append(info["contact_forces"]["hand_wall"])
        if terminated or truncated or ctrl.phase.name == "CLOSE":
            break
    env.close()
    settled = forces[len(forces) // 3:]
    assert len(settled) >= 5
    assert 1.0 <= float(np.median(settled)) <= 3.5


def test_scoop_plate_is_rebuilt_per_design_without_stale_geometry():
    """A new design at reset changes the simulated plate's length (no cached geometry)."""
    env = ScoopGraspEnv(hand="ssg", scoop="1A", object="drink_can", wall_angle=0.0)
    lengths = []
    for scoop in ("1A", "1B", "OS"):
        env.reset(seed=0, options={"scoop": scoop})
        link = env.hand.body.scoop_link
        aabb_lo, aabb_hi = env.world.client.getAABB(env.hand.id, link)
        # The plate hangs along z_H (down): its vertical extent is its length (plus lean).
        lengths.append(aabb_hi[2] - aabb_lo[2])
    env.close()
    np.testing.assert_allclose(lengths, [0.065, 0.110, 0.101], atol=0.006)


@pytest.mark.parametrize("size", [[0.10, 0.15, 0.003], [0.12, 0.17, 0.0045]], ids=["plate-3mm", "flat-box-4.5mm"])
def test_thin_objects_rest_on_the_table_and_take_scoop_grasps(size):
    thin = ObjectSpec(name="thin", mass=0.05, shape="box", params={"size": size})
    assert rest_drift(thin, seconds=5.0) < 1e-3  # 5 s at rest: no tunnelling, no jitter
    # The scoop grasp runs on it and ends with a success or a named failure.
    for hand, scoop in (("ssg", "OS"), ("softhand", "2B")):
        (o,) = run_trials(hand, scoop, [thin], trials=1, seed=0, wall_angles=0.4, workers=1)
        assert o.success or o.failure_reason, (hand, o)
