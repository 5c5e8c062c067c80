"""The MuJoCo engine beside PyBullet: one description, the same scene, the same readings; clear errors.

The env contract on both engines (check_env, determinism, pickling, rendering) is in test_envs.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from scoop_gym.envs.scoop_grasp import ScoopGraspEnv
from scoop_gym.sim import ENGINES, check_engine, make_world


def _env(engine: str, **kwargs) -> ScoopGraspEnv:
    kwargs = {"hand": "ssg", "scoop": "OS", "object": "cracker_box", "wall_angle": 0.3, "randomize": False,
              **kwargs}
    return ScoopGraspEnv(engine=engine, **kwargs)


def test_bad_engines_are_refused_with_the_choices():
    with pytest.raises(ValueError, match="engine must be one of 'pybullet', 'mujoco'"):
        check_engine("bullet")
    with pytest.raises(ValueError, match="engine must be one of"):
        ScoopGraspEnv(engine="physx")
    with pytest.raises(ValueError, match="render_mode='human'.*rgb_array"):
        make_world("mujoco", gui=True)
    assert check_engine("MuJoCo") == "mujoco"


def test_both_engines_place_the_same_scene():
    """The layout's draws are engine-independent: same seed, same wall, object pose and hand start."""
    states = {}
    for engine in ENGINES:
        env = _env(engine, randomize=True, wall_angle=None)
        try:
            env.reset(seed=5)
            states[engine] = (env.layout.wall_angle, env.layout.gap, env.layout.object_mass,
                              np.asarray(env.world.object_pose()[0]), env.hand.position())
        finally:
            env.close()
    (angle_pb, gap_pb, mass_pb, obj_pb, hand_pb), (angle_mj, gap_mj, mass_mj, obj_mj, hand_mj) = states.values()
    assert (angle_pb, gap_pb, mass_pb) == (angle_mj, gap_mj, mass_mj)
    assert np.allclose(obj_pb, obj_mj, atol=1e-3)  # settled for 0.2 s on each engine's own contacts
    assert np.allclose(hand_pb, hand_mj, atol=5e-4)  # held by each engine's wrist, which sags < 0.5 mm


def test_the_open_fingers_close_alike_on_both_engines():
    """Held in the air, the fingers follow the same spring law to the same angles (within 0.03 rad)."""
    angles = {}
    for engine in ENGINES:
        env = _env(engine, gap=0.1)
        try:
            env.reset(seed=0)
            hand, step = env.hand, env.world.physics_step
            hand.glide_wrist(hand.target + np.array([0.0, 0.0, 0.2]), 360, step)  # well clear of everything
            hand.set_closure(1.0)
            hand.hold(int(1.5 / env.world.settings.time_step), step)
            angles[engine] = hand.closure_and_hinge()
        finally:
            env.close()
    (closure_pb, hinge_pb), (closure_mj, hinge_mj) = angles.values()
    assert closure_pb > 0.9 and abs(closure_pb - closure_mj) < 0.03
    assert abs(hinge_pb - hinge_mj) < 0.01  # the plate stays at its rest angle


def test_the_mujoco_pairs_follow_pybullets_combination_rules():
    from scoop_gym.hands import get_hand
    from scoop_gym.objects import get_object

    env = _env("mujoco")
    try:
        env.reset(seed=0)
        m = env.world.model
        names = [(m.geom(int(a)).name, m.geom(int(b)).name) for a, b in zip(m.pair_geom1, m.pair_geom2, strict=True)]
        pad, obj = get_hand("ssg").finger_friction, get_object("cracker_box").friction
        by_name = dict(zip(names, m.pair_friction, strict=True))
        assert by_name[("object0", "left2")][0] == pytest.approx(pad * obj)  # the product, not MuJoCo's max
        owner = env.world._owner  # per geom: 1 hand, 2 object, 3 table, 4 wall
        pairs = [(owner[a], owner[b]) for a, b in zip(m.pair_geom1, m.pair_geom2, strict=True)]
        assert (1, 1) not in pairs and {3, 4} not in [set(p) for p in pairs]  # no hand-hand, no table-wall pairs
        hand_geoms = int((owner == 1).sum())
        assert pairs.count((1, 2)) + pairs.count((2, 1)) == hand_geoms  # every hand geom meets the (one-part) box
        assert ("table", "object0") in names and ("wall", "object0") in names
        # Every collision comes from a pair: no geom collides by contype/conaffinity.
        assert not (m.geom_contype.any() or m.geom_conaffinity.any())
    finally:
        env.close()


@pytest.mark.parametrize("hand", ["ssg", "softhand"])
def test_the_mujoco_wrist_pushes_with_at_most_its_force_limit(hand):
    """Driven into the wall, the hand presses with the wrist's 60 N at most (a weld would push without limit)."""
    from scoop_gym.hands.wrist import WRIST_MAX_FORCE

    env = _env("mujoco", hand=hand, scoop=None if hand == "softhand" else "OS")
    try:
        env.reset(seed=0)
        push = np.array([1.0, 0.0, 0.0, -1.0], dtype=np.float32)  # full speed into the wall, fingers open
        peak = 0.0
        for _ in range(40):
            _, _, terminated, truncated, info = env.step(push)
            peak = max(peak, info["contact_forces"]["hand_wall"])
            if terminated or truncated:
                break
        assert info["failure_reason"] != "unstable"
    finally:
        env.close()
    assert 1.0 < peak < WRIST_MAX_FORCE + 15.0  # the hand's own momentum on top of the servo's limit


def test_a_resting_object_stays_put_on_mujoco():
    from scoop_gym.objects import get_object
    from scoop_gym.scene.scene import Randomization, draw_layout

    world = make_world("mujoco")
    try:
        for name in ("tea_box", "coffee_mug", "wooden_ball"):
            world.reset_world()
            obj = get_object(name)
            world.add_scene(obj, draw_layout(obj, 0.0, 0.02, np.random.default_rng(0), Randomization.none()))
            start = np.asarray(world.object_pose()[0])
            for _ in range(int(2.0 / world.settings.time_step)):
                world.physics_step()
            assert np.linalg.norm(np.asarray(world.object_pose()[0]) - start) < 1e-3, name
    finally:
        world.close()


def test_the_ray_cast_camera_sees_what_tinyrenderer_sees():
    """The same scene through both engines' depth cameras: the same depth where both see something."""
    from scoop_gym.objects import get_object
    from scoop_gym.perception import DepthCamera, place_camera
    from scoop_gym.scene.scene import Randomization, draw_layout

    frames = {}
    mug = get_object("coffee_mug")
    for engine in ENGINES:
        world = make_world(engine)
        try:
            layout = draw_layout(mug, 0.7, 0.01, np.random.default_rng(0), Randomization.none())
            world.add_scene(mug, layout)
            frames[engine] = world.capture_depth(DepthCamera(), *place_camera(layout))
        finally:
            world.close()
    a, b = frames["pybullet"].depth, frames["mujoco"].depth
    both = (a > 0) & (b > 0)
    assert both.mean() > 0.9  # table, wall and object fill the view
    assert np.median(np.abs(a[both] - b[both])) < 1e-3
    assert (np.abs(a[both] - b[both]) < 0.01).mean() > 0.97  # object edges may fall on either side of a pixel
    assert np.allclose(frames["pybullet"].camera_pose, frames["mujoco"].camera_pose, atol=1e-6)


def test_mujoco_voxel_grids_match_pybullets():
    grids = {}
    for engine in ENGINES:
        env = _env(engine, obs_mode="voxel", object="drink_can")
        try:
            obs, _ = env.reset(seed=3)
            grids[engine] = obs["voxels"][0] > 0.5
        finally:
            env.close()
    a, b = grids.values()
    assert a.sum() > 50
    assert (a & b).sum() / (a | b).sum() > 0.8


def test_trials_keep_the_engines_apart():
    from scoop_gym.objects import get_object
    from scoop_gym.stats import summarize
    from scoop_gym.trials import TrialSpec, run_trials

    spec = TrialSpec("ssg", "OS", None, get_object("foam_ball"), 0, 0.3, None)
    assert spec.key() != TrialSpec(**{**spec.__dict__, "engine": "mujoco"}).key()
    outcomes = run_trials("ssg", "OS", "foam_ball", trials=1, wall_angles=0.3, engine="mujoco")
    assert [o.engine for o in outcomes] == ["mujoco"]
    assert summarize(outcomes)[0]["engine"] == "mujoco"


def test_the_engine_study_compares_cells_and_conclusions():
    from scoop_gym.validation import engine_agreement, engine_table

    r = engine_agreement(hands=("ssg",), objects="foam_ball", trials=1, wall_angles=2)
    cells = r["cells"]
    assert r["trials_per_cell"] == 2 and r["seeds_per_cell"] == 1
    assert set(r["angle_consistency"]) == {"pybullet", "mujoco"}
    assert all(0.0 <= v <= 1.0 for v in r["angle_consistency"].values())
    assert {c["scoop"] for c in cells} == {"1A", "1B", "1C", "OS", "none"}
    for c in cells:
        assert c["gap"] == pytest.approx(abs(c["pybullet"] - c["mujoco"]))
        assert c["agree"] == (c["gap"] <= r["tolerance"])
    assert r["agreement"] == pytest.approx(np.mean([c["agree"] for c in cells]))
    assert "| foam_ball |" in engine_table(r)
    summary = r["hands"]["ssg"]
    assert set(summary["pybullet"]["beat_none"]) <= {"1A", "1B", "1C", "OS"}


def test_a_scene_repeats_when_every_wall_angle_ends_alike():
    from scoop_gym.trials import TrialOutcome
    from scoop_gym.validation import repeats_across_angles

    def outcome(seed, angle, success):
        return TrialOutcome("ssg", "OS", "foam_ball", seed, angle, 0.01, success, None, 100, "lift")

    runs = [outcome(0, 0.0, True), outcome(0, 3.1, True), outcome(1, 0.0, True), outcome(1, 3.1, False)]
    assert repeats_across_angles(runs) == [True, False]


def test_bench_measures_the_mujoco_env_against_raw_mj_step():
    from scoop_gym.bench import bench_env_overhead

    r = bench_env_overhead("ssg", "OS", control_steps=10, repeats=1, engine="mujoco")
    assert r["engine"] == "mujoco" and r["raw_seconds"] > 0 and r["overhead_ratio"] > 0.5


@pytest.mark.parametrize("hand", ["ssg", "softhand"])
def test_the_mujoco_reading_sums_every_contact_force_on_the_hand(hand):
    """The F/T wrench (MuJoCo's cfrc_ext) and the normal forces (the elliptic contacts' normal rows) equal the
    contacts' forces one by one (mj_contactForce), through a whole scripted grasp."""
    import mujoco

    from scoop_gym.control.scripted import ScoopGraspController
    from scoop_gym.rollout import run_episode

    env = _env("mujoco", hand=hand, scoop="OS" if hand == "ssg" else "2A")
    world = env.world
    checked = []

    def check(steps, action, obs, reward, info):
        m, d = world.model, world.data
        origin = env.hand.position()
        reading = world.read_contacts(origin)
        wrench, hand_object = np.zeros(6), 0.0
        force = np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            mujoco.mj_contactForce(m, d, i, force)
            owners = [world._owner[c.geom[0]], world._owner[c.geom[1]]]
            if 1 not in owners:  # not the hand's
                continue
            sign = 1.0 if owners[1] == 1 else -1.0  # a contact's force acts on its second geom
            f, torque = (c.frame.reshape(3, 3).T @ force[:3]) * sign, (c.frame.reshape(3, 3).T @ force[3:]) * sign
            wrench[:3] += f
            wrench[3:] += np.cross(c.pos - origin, f) + torque  # soft pads' torsional and rolling friction too
            hand_object += force[0] if 2 in owners else 0.0
        assert np.allclose(reading.wrench, wrench, atol=1e-6 + 1e-6 * np.abs(wrench).max())
        assert reading.hand_object == pytest.approx(hand_object, abs=1e-6)
        checked.append(d.ncon)

    try:
        run_episode(env, ScoopGraspController(env.control_dt), seed=1, on_step=check)
    finally:
        env.close()
    assert max(checked) > 4  # the hand touched wall and object


def _pad_stiffness_samples(env, seed: int) -> list[float]:
    """Per control step of a scripted grasp: each fingertip pad's contact with the object pressed over 20 µm
    deep, as normal force / depth over the pads' contact stiffness K."""
    from scoop_gym.control.scripted import ScoopGraspController
    from scoop_gym.rollout import run_episode

    world, stiffness, out = env.world, env.hand_spec.pad_stiffness, []

    def mujoco_contacts():
        m, d = world.model, world.data
        for i in range(d.ncon):
            c, row = d.contact[i], d.contact[i].efc_address
            names = {m.geom(int(g)).name for g in c.geom}
            if row >= 0 and "object0" in names and names & {"left2", "right2"}:
                yield float(d.efc_force[row]), -(d.efc_pos[row] - d.efc_margin[row])

    def pybullet_contacts():
        pb, hand = world.client, world.body("hand")
        tips = {j for j in range(pb.getNumJoints(hand)) if pb.getJointInfo(hand, j)[12].decode() in ("link4", "link7")}
        for cp in pb.getContactPoints(hand, world.body("object")):
            if cp[3] in tips:
                yield cp[9], -cp[8]

    contacts = mujoco_contacts if world.engine == "mujoco" else pybullet_contacts

    def sample(steps, action, obs, reward, info):
        out.extend(f / depth / stiffness for f, depth in contacts() if depth > 2e-5)

    run_episode(env, ScoopGraspController(env.control_dt), seed=seed, on_step=sample)
    return out


@pytest.mark.parametrize("engine", ENGINES)
def test_a_pressed_pad_sinks_force_over_its_stiffness_on_both_engines(engine):
    """Bullet's soft contact is a spring K behind each contact point; the MuJoCo port gives its soft pairs the
    same law (sim/mujoco/soft.py), so a fingertip holding the can still sinks F/K there too."""
    env = _env(engine, object="drink_can")
    try:
        ratios = _pad_stiffness_samples(env, seed=0)
    finally:
        env.close()
    assert len(ratios) > 20  # the fingers held the can for a good part of the episode
    assert np.median(ratios) == pytest.approx(1.0, abs=0.08)


def test_the_commands_run_on_mujoco(tmp_path, capsys):
    import json

    from scoop_gym.cli import main

    out = tmp_path / "eval" / "results.json"
    assert main(["evaluate", "--hand", "ssg", "--scoops", "OS", "--objects", "foam_ball", "--trials", "1",
                 "--workers", "1", "--engine", "mujoco", "--out", str(out)]) == 0
    assert [row["engine"] for row in json.loads(out.read_text())] == ["mujoco"]
    assert "on mujoco" in capsys.readouterr().out
    study = tmp_path / "engines" / "engines.json"
    assert main(["validate", "--what", "engines", "--hands", "ssg", "--objects", "foam_ball", "--engine-trials",
                 "1", "--workers", "1", "--out", str(study)]) == 0
    result = json.loads(study.read_text())["engines"]
    assert len(result["cells"]) == 5 and result["trials_per_cell"] == 4  # 4 wall angles x 1 trial per cell
    assert {p.name for p in study.parent.iterdir()} >= {"engines.md", "engines.png", "engines.json", "trials"}
    with pytest.raises(SystemExit) as refused:  # argparse names the choices
        main(["evaluate", "--hand", "ssg", "--engine", "physx"])
    assert refused.value.code == 2 and "pybullet" in capsys.readouterr().err


def test_collect_and_eval_run_on_mujoco(tmp_path):
    import json

    from scoop_gym.cli import main

    data = tmp_path / "data"
    assert main(["collect", "--hand", "ssg", "--scoops", "OS", "--objects", "foam_ball", "--entries", "1",
                 "--trials", "1", "--augment", "0", "--workers", "1", "--engine", "mujoco", "--out", str(data)]) == 0
    settings = json.loads((data / "dataset.json").read_text())
    assert settings["engine"] == "mujoco" and "mujoco_model_version" in settings
    # The same folder on the other engine is another dataset: refused, not mixed.
    assert main(["collect", "--hand", "ssg", "--scoops", "OS", "--objects", "foam_ball", "--entries", "1",
                 "--trials", "1", "--augment", "0", "--workers", "1", "--out", str(data)]) == 2
    out = tmp_path / "random.json"
    assert main(["eval", "--baseline", "random", "--env", "ScoopGrasp-v0", "--engine", "mujoco", "--episodes", "1",
                 "--out", str(out)]) == 0
    assert out.is_file()
    assert main(["eval", "--baseline", "random", "--env", "ScoopGrasp-v0", "--engine", "mujoco", "--env-kwargs",
                 "engine=pybullet", "--episodes", "1", "--out", str(out)]) == 2
