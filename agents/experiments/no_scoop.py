"""The no-scoop reference of Exp 3: the hand without a scoop, grasping from an optimized pose.

Per object, :func:`optimize_pose` searches the hand pose ``[x, y, z, γ]``
(:class:`scoop_gym.control.pose_grasp.HandPose`) for the best measured success of dynamic trials,
on search scenes drawn apart from the test scenes (another seed), so the pose is not fitted to the
trials it is judged on. A pose that puts the open hand into the wall in a scene ends that trial as
``hand_in_wall``. Candidates are drawn so that none does: a draw that leaves the open hand less
than :data:`SCREEN_MARGIN` from the wall in any search scene is rejected before any trial (the
margin covers the trials' redraws of gap and yaw), and a candidate that still meets the wall in a
trial is discarded. The search is a seeded random search in two rounds: ``candidates`` poses (the
object under the hand's grasp centre, the hand turned 0 and 90°, first, where they clear the wall; then the
object anywhere under the open hand) on ``trials`` trials each, then
the best ``finalists`` on ``extra_trials`` more; the best rate over all its trials wins (ties: the
earlier candidate).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from scoop_gym.control.pose_grasp import (
    POSE_BOUNDS,
    HandPose,
    grasp_centre,
    hand_footprint,
    pose_for_object_at,
    wall_clearance,
)
from scoop_gym.hands import get_hand
from scoop_gym.hands.base import HandSpec
from scoop_gym.objects import ObjectSpec
from scoop_gym.trials import TrialSpec, run_specs

from ..design.runner import name_entropy
from ..selector.collect import make_entries

NO_SCOOP_POSE = "none@pose"  # the scoop name of these trials in logs and reports
SCREEN_MARGIN = 0.01  # m: clearance to the wall a drawn pose must keep in every search scene
MAX_DRAWS = 200  # draws per candidate asked for, before giving up on an object


@dataclass(frozen=True)
class PoseSearchSettings:
    """Sizes of the pose search (per object)."""

    scenes: int = 3  # search scenes (wall direction and object yaw uniform, as in collect)
    candidates: int = 24
    trials: int = 3  # per candidate in round one, spread over the search scenes
    finalists: int = 4
    extra_trials: int = 6
    seed: int = 0
    gap: float | None = None  # m: object-to-wall distance of the search scenes; None: the scenes' own (6–16 mm)
    engine: str = "pybullet"  # the physics engine of the search's trials

    def check(self) -> None:
        for name in ("scenes", "candidates", "trials", "finalists"):
            if getattr(self, name) < 1:
                raise ValueError(f"pose search: {name} must be >= 1, got {getattr(self, name)}")
        if self.extra_trials < 0:
            raise ValueError(f"pose search: extra_trials must be >= 0, got {self.extra_trials}")
        if self.gap is not None and not 0.0 <= self.gap <= 0.1:
            raise ValueError(f"pose search: gap must be in [0, 0.1] m or None, got {self.gap}")


@dataclass(frozen=True)
class PoseSearchResult:
    """The chosen pose of one object and what the search measured."""

    object: str
    pose: HandPose
    successes: int
    trials: int
    candidates: int
    discarded: int  # draws rejected or candidates discarded for putting the hand into the wall

    def to_dict(self) -> dict:
        return {"object": self.object, "pose": self.pose.to_dict(), "successes": self.successes,
                "trials": self.trials, "candidates": self.candidates, "discarded": self.discarded}


def candidate_poses(spec: HandSpec, obj: ObjectSpec, count: int, seed: int,
                    accept=None) -> tuple[list[HandPose], int]:
    """``count`` poses of hand ``spec`` that ``accept(pose)`` (default: all): the object under the hand's grasp
    centre (:func:`grasp_centre`), the hand turned 0 and 90°, then uniform draws: the object's centre anywhere
    under the open hand (:func:`hand_footprint`), the height and turn in :data:`POSE_BOUNDS`. Returns the poses
    and the number of rejected draws."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, name_entropy(obj.name), 7]))
    accept = accept or (lambda pose: True)
    footprint = hand_footprint(spec)
    poses, rejected = [], 0
    centre = grasp_centre(spec)
    for pose in (pose_for_object_at(centre, 0.0, 0.0), pose_for_object_at(centre, 0.0, math.pi / 2))[:count]:
        if accept(pose):
            poses.append(pose)
        else:
            rejected += 1
    while len(poses) < count:
        if rejected > MAX_DRAWS * count:
            raise ValueError(f"no-scoop pose search: only {len(poses)} of {count} poses for {obj.name} clear the "
                             f"wall by {SCREEN_MARGIN * 1e3:.0f} mm after {rejected} draws")
        x_h, y_h = (rng.uniform(*span) for span in footprint)
        z, yaw = (rng.uniform(*POSE_BOUNDS[k]) for k in ("z", "yaw"))
        pose = pose_for_object_at((x_h, y_h), z, yaw)
        if accept(pose):
            poses.append(pose)
        else:
            rejected += 1
    return poses, rejected


def scene_geometry(hand: str, scenes, gap: float | None = None) -> list[tuple[np.ndarray, float]]:
    """Object centre in {W} (m) and object height (m) of each scene's first trial (its seed), the object ``gap``
    (m; None: the scene's own) from the wall."""
    from scoop_gym.envs.scoop_grasp import ScoopGraspEnv

    env = ScoopGraspEnv(hand=hand, scoop=None)
    try:
        out = []
        for e in scenes:
            env.reset(seed=e.seed, options={"object": e.obj, "wall_angle": e.wall_angle, "object_yaw": e.object_yaw,
                                            "gap": gap})
            layout = env.layout
            out.append((layout.to_wall(layout.object_position), float(layout.object_height)))
        return out
    finally:
        env.close()


def _specs(hand: str, obj: ObjectSpec, pose: HandPose, scenes, trials: int, first: int,
           gap: float | None, engine: str = "pybullet") -> list[TrialSpec]:
    """Trials ``first .. first + trials - 1`` of a pose, taking the search scenes in turn."""
    specs = []
    for t in range(first, first + trials):
        scene = scenes[t % len(scenes)]
        specs.append(TrialSpec(hand, NO_SCOOP_POSE, None, obj, scene.seed + t // len(scenes), scene.wall_angle,
                               gap, object_yaw=scene.object_yaw, hand_pose=pose, engine=engine))
    return specs


def optimize_pose(hand: str, objects: Sequence[ObjectSpec], settings: PoseSearchSettings = PoseSearchSettings(),
                  workers: int = 1, progress: bool = False) -> list[PoseSearchResult]:
    """The best no-scoop hand pose per object (module doc)."""
    settings.check()
    # Search scenes: collect's scene draws under another seed than any dataset's (seed + 1000).
    scenes = make_entries(objects, settings.scenes, settings.seed + 1000)
    by_object = {o.name: [e for e in scenes if e.obj.name == o.name] for o in objects}
    spec = get_hand(hand)
    where = dict(zip((e.key for e in scenes), scene_geometry(hand, scenes, settings.gap), strict=True))
    candidates, rejected = {}, {}
    for o in objects:
        geometry = [where[e.key] for e in by_object[o.name]]

        def clears(pose, geometry=geometry):
            return all(wall_clearance(spec, pose, c, h) >= SCREEN_MARGIN for c, h in geometry)

        candidates[o.name], rejected[o.name] = candidate_poses(spec, o, settings.candidates, settings.seed,
                                                               clears)
    wins: dict[tuple[str, int], list[bool]] = {}
    in_wall: dict[tuple[str, int], int] = {}

    def run(batch: list[tuple[str, int, int, int]], desc: str) -> None:
        specs, owners = [], []
        for name, i, trials, first in batch:
            obj = next(o for o in objects if o.name == name)
            new = _specs(hand, obj, candidates[name][i], by_object[name], trials, first, settings.gap,
                         settings.engine)
            specs += new
            owners += [(name, i)] * len(new)
        for owner, outcome in zip(owners, run_specs(specs, workers=workers, progress=progress, desc=desc),
                                  strict=True):
            wins.setdefault(owner, []).append(outcome.success)
            in_wall[owner] = in_wall.get(owner, 0) + (outcome.failure_reason == "hand_in_wall")

    run([(o.name, i, settings.trials, 0) for o in objects for i in range(settings.candidates)],
        f"{hand} pose search")

    def rank(name: str, i: int):
        return (-float(np.mean(wins[(name, i)])), i)

    finalists = {o.name: sorted((i for i in range(settings.candidates) if in_wall[(o.name, i)] == 0),
                                key=lambda i, n=o.name: rank(n, i))[: settings.finalists] for o in objects}
    if settings.extra_trials:
        run([(name, i, settings.extra_trials, settings.trials) for name, ids in finalists.items() for i in ids],
            f"{hand} pose finalists")
    results = []
    for o in objects:
        feasible = [i for i in range(settings.candidates) if in_wall[(o.name, i)] == 0]
        pool = finalists[o.name] or list(range(settings.candidates))  # every candidate hit the wall: report it
        best = min(pool, key=lambda i, n=o.name: rank(n, i))
        w = wins[(o.name, best)]
        results.append(PoseSearchResult(o.name, candidates[o.name][best], int(sum(w)), len(w),
                                        settings.candidates,
                                        rejected[o.name] + settings.candidates - len(feasible)))
    return results


def pose_trials(hand: str, poses: dict[str, HandPose], scenes: Sequence[dict], objects: dict[str, ObjectSpec],
                trials: int, gap: float | None = None, engine: str = "pybullet") -> list[TrialSpec]:
    """No-scoop trials from each object's pose on dataset scenes (rows of ``entries.jsonl``): trial ``t`` of a
    scene is seeded ``seed + t``, as ``collect`` seeds the scoops' trials of that scene; the object ``gap`` (m)
    from the wall, None: the scene's randomized gap; on ``engine``."""
    return [TrialSpec(hand, NO_SCOOP_POSE, None, objects[row["object"]], int(row["seed"]) + t,
                      float(row["wall_angle"]), gap, object_yaw=float(row["object_yaw"]),
                      hand_pose=poses[row["object"]], engine=engine)
            for row in scenes for t in range(trials)]
