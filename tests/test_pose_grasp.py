"""The no-scoop grasp from a chosen hand pose: frames, the wall rule, physics and determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest

from scoop_gym.control.pose_grasp import HandPose, wall_clearance
from scoop_gym.envs.scoop_grasp import START_WALL_DISTANCE, ScoopGraspEnv
from scoop_gym.hands import get_hand
from scoop_gym.objects import get_object
from scoop_gym.scene.task import SuccessCriteria
from scoop_gym.trials import TrialSpec, run_one


@pytest.mark.parametrize("hand", ["ssg", "softhand"])
def test_wall_clearance_matches_the_env_start_pose(hand):
    # The env puts the hand's front-most point START_WALL_DISTANCE from the wall for any yaw: the pose
    # geometry must see the same hand in the same frame.
    env = ScoopGraspEnv(hand=hand, scoop=None, object="large_box", wall_angle=0.7,
                        criteria=SuccessCriteria(require_wall_contact=False))
    try:
        for yaw in (0.0, 0.8, -2.0):
            env.reset(seed=0, options={"hand_yaw": yaw})
            layout = env.layout
            center = layout.to_wall(layout.object_position)
            hand_w = layout.to_wall(env.hand.pose()[0])
            pose = HandPose(hand_w[0] - center[0], hand_w[1] - center[1], hand_w[2] - layout.object_height, yaw)
            assert wall_clearance(env.hand_spec, pose, center, layout.object_height) == \
                pytest.approx(START_WALL_DISTANCE, abs=1e-4)  # the wrist settles by micrometres
    finally:
        env.close()


def test_a_pose_in_the_wall_is_refused_without_stepping():
    # 6 cm toward the wall from the centre of a box 2.5 cm from the wall: the palm is in the wall.
    spec = TrialSpec("softhand", "none@pose", None, get_object("large_box"), 0, 0.0, None,
                     hand_pose=HandPose(0.06, 0.0, 0.0, 0.0))
    out = run_one(spec)
    assert not out.success and out.failure_reason == "hand_in_wall" and out.steps == 0


def test_softhand_without_scoop_grasps_a_ball_from_the_top_but_not_a_box_at_the_wall():
    # The palm's centre over the ball ({H} lies 20 mm from it toward the heel, the wall side; hands/softhand.py).
    centred = HandPose(-get_hand("softhand").palm_center_x, 0.0, 0.0, 0.0)
    ball = [run_one(TrialSpec("softhand", "none@pose", None, get_object("foam_ball"), s, 1.0, None,
                              hand_pose=centred)) for s in range(2)]
    assert all(o.success for o in ball), [o.failure_reason for o in ball]
    # A large flat box against the wall: from the top the fingers cannot get behind it (SPEC §5).
    away = HandPose(-0.02, 0.0, 0.01, 0.0)  # clear of the wall
    box = [run_one(TrialSpec("softhand", "none@pose", None, get_object("large_box"), s, 1.0, None,
                             hand_pose=away)) for s in range(2)]
    assert not any(o.success for o in box)
    assert all(o.failure_reason in ("dropped", "slip_during_lift", "not_lifted_enough") for o in box)


def test_pose_trials_are_deterministic_and_keyed_by_pose():
    obj = get_object("foam_ball")
    a = TrialSpec("softhand", "none@pose", None, obj, 3, 1.0, None, hand_pose=HandPose(0.0, 0.01, 0.0, 0.5))
    b = TrialSpec("softhand", "none@pose", None, obj, 3, 1.0, None, hand_pose=HandPose(0.0, 0.01, 0.0, 0.6))
    assert a.key() != b.key()
    assert TrialSpec("softhand", "none", None, obj, 3, 1.0, None).key() != a.key()
    assert run_one(a) == run_one(a)


def test_hand_pose_and_hand_yaw_checks():
    with pytest.raises(ValueError, match="HandPose.z"):
        HandPose(0.0, 0.0, math.nan, 0.0)
    with pytest.raises(ValueError, match="hand_yaw"):
        ScoopGraspEnv(hand="ssg", hand_yaw=np.inf)
