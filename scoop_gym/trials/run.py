"""One trial in this process: a ``ScoopGrasp-v0`` episode of the reference controller, on an env reused across
trials (one per hand, solver, randomization, wall-contact rule and engine, per process)."""

from __future__ import annotations

from scoop_gym.design import ScoopDesign
from scoop_gym.objects import ObjectSpec
from scoop_gym.rollout import run_episode
from scoop_gym.sim import DEFAULT_ENGINE
from scoop_gym.trials.spec import TrialOutcome, TrialSpec, hand_name

_WORKER_ENVS: dict = {}


def _env_for(hand, solver, randomize, wall_contact: bool = True, engine: str = DEFAULT_ENGINE):
    """One env per (hand, solver, randomize, wall-contact rule, engine) per process, reused across trials via
    reset options."""
    from scoop_gym.envs.scoop_grasp import ScoopGraspEnv
    from scoop_gym.scene.task import SuccessCriteria

    key = (hand, solver, randomize, wall_contact, engine)
    env = _WORKER_ENVS.get(key)
    if env is None:
        env = ScoopGraspEnv(hand=hand, scoop=None, randomize=randomize, solver=solver,
                            criteria=SuccessCriteria(require_wall_contact=wall_contact), engine=engine)
        _WORKER_ENVS[key] = env
    return env


def run_one(spec: TrialSpec) -> TrialOutcome:
    """Run one trial in this process."""
    from scoop_gym.control.scripted import ScoopGraspController

    pose = spec.hand_pose
    env = _env_for(spec.hand, spec.solver, spec.randomize, wall_contact=pose is None, engine=spec.engine)
    obs, info = env.reset(seed=spec.seed, options={"scoop": spec.scoop, "object": spec.obj,
                                                   "wall_angle": spec.wall_angle, "gap": spec.gap,
                                                   "object_yaw": spec.object_yaw,
                                                   "hand_yaw": 0.0 if pose is None else pose.yaw})
    if pose is None:
        controller = ScoopGraspController(env.control_dt)
    else:
        from scoop_gym.control.pose_grasp import PoseGraspController, wall_clearance

        layout = env.layout
        center_w = layout.to_wall(layout.object_position)
        if wall_clearance(env.hand_spec, pose, center_w, layout.object_height) < 0.0:
            # The pose puts the open hand into the wall in this scene: not a pose the arm could take.
            return TrialOutcome(hand_name(spec.hand), spec.scoop_name, spec.obj.name, spec.seed,
                                float(info["wall_angle"]), float(info["gap"]), False, "hand_in_wall", 0, info["phase"],
                                spec.engine)
        controller = PoseGraspController(env.control_dt, pose.target_w(center_w, layout.object_height))
    end = run_episode(env, controller, start=(obs, info))
    info = end.info
    return TrialOutcome(hand_name(spec.hand), spec.scoop_name, spec.obj.name, spec.seed, float(info["wall_angle"]),
                        float(info["gap"]), end.success, info["failure_reason"], end.steps, info["phase"],
                        spec.engine)


def pair_success_rate(hand: str, design: ScoopDesign | None, obj: ObjectSpec, wall_angle: float,
                      trials: int = 3, seed: int = 0, engine: str = DEFAULT_ENGINE) -> float:
    """Success rate of ``trials`` scripted trials (seeds ``seed + k``) on an object–wall pair, in this process.

    The pair is replayed as the design run defines it: object yaw 0, wall at ``wall_angle``
    (rad) in the object's frame, the env's usual randomization, on ``engine``.
    """
    if trials < 1:
        raise ValueError(f"trials must be >= 1, got {trials}")
    wins = sum(run_one(TrialSpec(hand, "candidate", design, obj, seed + k, float(wall_angle), None,
                                 object_yaw=0.0, engine=engine)).success for k in range(trials))
    return wins / trials
