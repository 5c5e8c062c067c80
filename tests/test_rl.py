"""RL baselines (scoop_gym.agents.rl): hyperparameter files, the tabulated ScoopSelect-v0, the residual wrapper,
the VoxNet features extractor, and a tiny train → eval round trip through the command line."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from scoop_gym.agents.rl.config import ALGOS, load_hyperparams, parse_overrides  # noqa: E402
from scoop_gym.agents.selector.data import pack_grid  # noqa: E402

import scoop_gym  # noqa: E402,F401  (registers the envs)
from scoop_gym import ScoopGraspController  # noqa: E402
from scoop_gym.cli import main  # noqa: E402

SCOOPS = ["1A", "1B", "1C", "OS"]
SIZE = 16


def _dataset(folder, rates, augment=1, size=SIZE):
    """A tiny collect dataset: one scene per row of ``rates`` (one rate per scoop, 4 trials each)."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "dataset.json").write_text(json.dumps({
        "hand": "ssg", "scoops": SCOOPS, "catalog": {}, "objects": ["drink_can", "large_box"], "trials": 4,
        "augment": augment, "seed": 0, "grid": {"size": size, "extent": 0.32}}))
    rng = np.random.default_rng(0)
    with open(folder / "entries.jsonl", "w") as fh:
        for i, rate in enumerate(rates):
            grids = []
            for _ in range(1 + augment):
                g = np.zeros((size,) * 3, dtype=np.uint8)
                g[i % size, :, :] = 1  # each scene looks different
                g[rng.integers(size), rng.integers(size), rng.integers(size)] = 1
                grids.append(pack_grid(g))
            fh.write(json.dumps({"key": f"s{i:03d}", "object": ["drink_can", "large_box"][i % 2],
                                 "wall_angle": 0.1 * i, "object_yaw": 0.0, "seed": i, "trials": 4,
                                 "successes": [int(round(4 * r)) for r in rate], "grids": grids}) + "\n")
    return folder


@pytest.mark.parametrize("env_id", scoop_gym.ENV_IDS)
def test_shipped_hyperparams_load(env_id):
    hp = load_hyperparams(env_id, "ppo")
    assert hp["n_timesteps"] >= 1000 and hp["vec_env"] in ("dummy", "subproc") and hp["n_envs"] >= 1
    if env_id == "ScoopGrasp-v0":
        assert "sac" in ALGOS and load_hyperparams(env_id, "sac")["env_wrapper"]
        assert "ResidualScripted" in next(iter(hp["env_wrapper"][0]))


@pytest.mark.parametrize(("text", "message"), [
    ("ppo: {n_timesteps: 10, n_stepz: 5}\n", "unknown key\\(s\\) n_stepz"),
    ("ppo: {n_timesteps: 10, vec_env: threads}\n", "vec_env must be one of dummy, subproc"),
    ("ppo: {n_timesteps: 10, env_wrapper: [no.such.Wrapper]}\n", "cannot import 'no.such.Wrapper'"),
    ("ppo: {n_timesteps: [1\n", "not valid YAML"),
    ("ppo: {policy: MlpPolicy}\n", "n_timesteps is missing"),
], ids=["unknown-key", "vec-env", "wrapper", "yaml", "no-timesteps"])
def test_bad_hyperparameter_file_gives_a_clear_error(tmp_path, text, message):
    bad = tmp_path / "bad.yml"
    bad.write_text(text)
    with pytest.raises(ValueError, match=message):
        load_hyperparams("ScoopGrasp-v0", "ppo", bad)


def test_bad_hyperparams_give_clear_errors():
    with pytest.raises(ValueError, match="unknown algo 'a2c'"):
        load_hyperparams("ScoopGrasp-v0", "a2c")
    with pytest.raises(ValueError, match="unknown env 'Nope-v0'"):
        load_hyperparams("Nope-v0", "ppo")
    with pytest.raises(ValueError, match="no section 'sac'"):
        load_hyperparams("ScoopSelect-v0", "sac")
    assert parse_overrides(["n_steps=64", "env_wrapper=null"]) == {"n_steps": 64, "env_wrapper": None}
    with pytest.raises(ValueError, match="KEY=VALUE"):
        parse_overrides(["n_steps"])


def test_select_dataset_mode_replays_scenes_and_stored_rates(tmp_path):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    data = _dataset(tmp_path / "data", [[0.0, 1.0, 0.5, 0.0], [1.0, 0.0, 0.25, 1.0]])
    env = gym.make("ScoopSelect-v0", dataset=str(data))
    check_env(env.unwrapped)
    with pytest.warns(UserWarning):  # SB3 only recommends flat observations
        sb3_check_env(env.unwrapped)
    assert env.observation_space.shape == (1, SIZE, SIZE, SIZE) and env.action_space.n == 4
    env.reset(seed=0)
    assert env.unwrapped.scoop_names == SCOOPS
    rewards: dict[tuple[int, int], list[float]] = {}
    for episode in range(800):
        obs, info = env.reset()
        assert obs.dtype == np.float32 and set(np.unique(obs)) <= {0.0, 1.0}
        action = episode % 4
        _, reward, terminated, truncated, step_info = env.step(action)
        # One step is the whole episode: terminated by the env, truncated too by gym.make's TimeLimit (1 step).
        assert terminated and truncated and step_info["is_success"] == bool(reward)
        rewards.setdefault((info["scene"], action), []).append(reward)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)
    rates = [[0.0, 1.0, 0.5, 0.0], [1.0, 0.0, 0.25, 1.0]]
    for (scene, action), r in rewards.items():
        rate = rates[scene][action]
        if rate in (0.0, 1.0):
            assert set(r) == {rate}  # a rate of 0 always fails, 1 always succeeds
        else:
            assert 0.0 < np.mean(r) < 1.0 and abs(np.mean(r) - rate) < 0.2
    # Same seed, same episodes.
    a, b = gym.make("ScoopSelect-v0", dataset=str(data)), gym.make("ScoopSelect-v0", dataset=str(data))
    for env_ in (a, b):
        env_.reset(seed=5)
    seq = [[(e.reset()[1]["scene"], e.step(2)[1]) for _ in range(30)] for e in (a, b)]
    assert seq[0] == seq[1]


def test_select_dataset_mode_refuses_a_mismatch(tmp_path):
    data = _dataset(tmp_path / "data", [[0.0, 1.0, 0.5, 0.0]])
    with pytest.raises(ValueError, match="do not match the dataset's scoops"):
        gym.make("ScoopSelect-v0", dataset=str(data), scoops="1B,1A,1C,OS")
    with pytest.raises(ValueError, match="is for hand 'ssg'"):
        gym.make("ScoopSelect-v0", hand="softhand", dataset=str(data))
    with pytest.raises(FileNotFoundError, match="no dataset.json"):
        gym.make("ScoopSelect-v0", dataset=str(tmp_path / "missing"))


def test_residual_with_zero_action_is_the_scripted_controller():
    from scoop_gym.agents.rl.wrappers import ResidualScripted

    kwargs = dict(hand="ssg", scoop="OS", object="large_box", wall_angle=0.4)
    plain, wrapped = gym.make("ScoopGrasp-v0", **kwargs), ResidualScripted(gym.make("ScoopGrasp-v0", **kwargs), 0.3)
    try:
        obs_p, _ = plain.reset(seed=2)
        obs_w, _ = wrapped.reset(seed=2)
        controller = ScoopGraspController(plain.unwrapped.control_dt)
        steps = 0
        while True:
            np.testing.assert_array_equal(obs_p, obs_w)
            obs_p, r_p, term_p, trunc_p, info_p = plain.step(controller(obs_p))
            obs_w, r_w, term_w, trunc_w, info_w = wrapped.step(np.zeros(4, dtype=np.float32))
            steps += 1
            assert (r_p, term_p, trunc_p) == (r_w, term_w, trunc_w)
            if term_p or trunc_p:
                break
        assert steps > 20 and info_p["is_success"] == info_w["is_success"]
        assert info_p["failure_reason"] == info_w["failure_reason"]
    finally:
        plain.close()
        wrapped.close()
    with pytest.raises(ValueError, match="scale must be in"):
        ResidualScripted(gym.make("ScoopGrasp-v0"), 0.0)


def test_voxnet_extractor_output_shape():
    import torch
    from scoop_gym.agents.rl.extractors import VoxNetExtractor

    for size in (16, 32):
        space = gym.spaces.Box(0.0, 1.0, (1, size, size, size), np.float32)
        extractor = VoxNetExtractor(space, features_dim=64)
        out = extractor(torch.zeros(3, 1, size, size, size))
        assert out.shape == (3, 64) and extractor.features_dim == 64
        with torch.no_grad():
            one = extractor(torch.ones(1, 1, size, size, size))
            two = extractor(torch.ones(2, 1, size, size, size))
        torch.testing.assert_close(one[0], two[0], rtol=1e-4, atol=1e-5)  # the lone-grid fast path agrees
    with pytest.raises(ValueError, match=r"\(1, G, G, G\)"):
        VoxNetExtractor(gym.spaces.Box(0.0, 1.0, (23,), np.float32))


def test_train_then_eval_from_the_command_line(tmp_path, capsys):
    data = _dataset(tmp_path / "data", [[0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
    out = tmp_path / "runs"
    assert main(["train", "--algo", "ppo", "--env", "ScoopSelect-v0", "--steps", "128", "--seed", "0",
                 "--out", str(out), "--env-kwargs", f"dataset={data}", "--hyperparams", "n_steps=64",
                 "batch_size=32", "n_epochs=1", "--no-tensorboard"]) == 0
    (run,) = out.iterdir()
    assert run.name.startswith("ScoopSelect-v0_ppo_ssg_s0_")
    for name in ("config.yml", "model.zip", "monitor/0.monitor.csv", "curve.png", "train.json"):
        assert (run / name).is_file(), name
    assert (run / "curve.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    train_info = json.loads((run / "train.json").read_text())
    assert train_info["env_steps"] == 128 and train_info["episodes"] == 128
    capsys.readouterr()
    results = []
    for k in range(2):
        assert main(["eval", str(run), "--episodes", "20", "--seed", "3", "--out", str(tmp_path / f"e{k}.json")]) == 0
        results.append(json.loads((tmp_path / f"e{k}.json").read_text()))
    assert "success" in capsys.readouterr().out
    for key in ("episodes", "successes", "success_rate", "ci95", "per_episode"):
        assert results[0][key] == results[1][key]  # same seed, same result
    assert results[0]["episodes"] == 20 and 0.0 <= results[0]["ci95"][0] <= results[0]["success_rate"]
    # A reference policy on the same episodes.
    assert main(["eval", "--baseline", "random", "--env", "ScoopSelect-v0", "--env-kwargs", f"dataset={data}",
                 "--episodes", "20", "--seed", "3", "--out", str(tmp_path / "random.json")]) == 0
    assert json.loads((tmp_path / "random.json").read_text())["episodes"] == 20
    # Bad input: one line, status 2.
    capsys.readouterr()
    assert main(["train", "--algo", "a2c", "--env", "ScoopSelect-v0", "--out", str(out)]) == 2
    assert "unknown algo 'a2c'" in capsys.readouterr().err
    assert main(["eval", str(tmp_path / "nothing")]) == 2
    assert main(["eval", "--baseline", "scripted", "--env", "ScoopSelect-v0", "--out", str(tmp_path / "x.json")]) == 2
    assert "is for ScoopGrasp-v0" in capsys.readouterr().err


def test_train_without_a_dataset_names_the_command_that_collects_it(tmp_path, monkeypatch, capsys):
    # The shipped ScoopSelect-v0 section reads runs/ssg/data (relative to the working directory): a fresh checkout
    # has none. The user must learn the one command that makes it, and find no half-made run folder.
    monkeypatch.chdir(tmp_path)
    assert main(["train", "--algo", "ppo", "--env", "ScoopSelect-v0", "--steps", "64"]) == 2
    err = capsys.readouterr().err
    command = ("scoop-gym collect --hand ssg --objects training --entries 8 --trials 3 --augment 2 --seed 0 "
               "--out runs/ssg/data")
    assert "'runs/ssg/data' holds none" in err and command in err
    assert not (tmp_path / "runs").exists()  # no run folder, and no runs/ssg/data made behind the user's back
    # The hand and the folder of the command are the run's own.
    assert main(["train", "--algo", "ppo", "--env", "ScoopSelect-v0", "--hand", "softhand", "--out",
                 str(tmp_path / "rl"), "--env-kwargs", "dataset=data/softhand"]) == 2
    err = capsys.readouterr().err
    assert "scoop-gym collect --hand softhand" in err and "--out data/softhand" in err
    assert not (tmp_path / "rl").exists()
    # The command writes what the failed train command reads (run small here, with flags it takes), and then the
    # same train command trains.
    small = command.replace("--objects training --entries 8", "--objects drink_can --entries 1").replace(
        "--trials 3 --augment 2", "--trials 1 --augment 0") + " --scoops OS --workers 1"
    assert main(small.split()[1:]) == 0
    assert main(["train", "--algo", "ppo", "--env", "ScoopSelect-v0", "--steps", "64", "--hyperparams",
                 "n_steps=32", "batch_size=32", "n_epochs=1", "--no-tensorboard"]) == 0
    (run,) = (tmp_path / "runs" / "rl").iterdir()
    assert (run / "model.zip").is_file()


def test_a_run_that_fails_to_start_leaves_no_run_folder(tmp_path, monkeypatch):
    # Past the env checks, building the model can still fail; the run folder made for it must go again.
    import scoop_gym.agents.rl.train as train_module

    class Unbuildable:
        def __init__(self, *args, **kwargs):
            raise MemoryError("no room for the policy")

    data = _dataset(tmp_path / "data", [[0.0, 1.0, 0.0, 0.0]])
    monkeypatch.setattr(train_module, "algo_class", lambda algo: Unbuildable)
    with pytest.raises(MemoryError):
        train_module.train("ScoopSelect-v0", "ppo", steps=64, out=tmp_path / "runs", env_kwargs={"dataset": str(data)},
                           tensorboard=False)
    assert list((tmp_path / "runs").iterdir()) == []


def test_selection_metrics_score_any_picker(monkeypatch):
    from scoop_gym.agents.selector import evaluate as ev
    from scoop_gym.agents.selector.data import Dataset

    def data(objects, Y):
        n = len(objects)
        return Dataset(X=np.zeros((n, 1, 32, 32, 32), np.float32), Y=np.asarray(Y, np.float32),
                       groups=np.arange(n), objects=np.asarray(objects), augmented=np.zeros(n, bool),
                       wall_angles=np.zeros(n), object_yaws=np.zeros(n), scoops=["A", "B"], hand="ssg", settings={})

    train = data(["drink_can", "large_box"], [[1.0, 0.0], [0.0, 1.0]])
    test = data(["pringles_standing", "tea_box"], [[0.8, 0.2], [0.4, 0.6]])
    monkeypatch.setattr("scoop_gym.agents.selector.predict.predict", lambda model, X: np.array([[0.9, 0.1]] * 2))
    r = ev.evaluate_selection(None, train, test, pickers={"agent": lambda X: np.array([0, 1])})
    assert r["methods"]["agent"] == r["methods"]["oracle"]  # this agent picks the best scoop on both scenes
    assert list(r["methods"]).index("agent") < list(r["methods"]).index("oracle")
    with pytest.raises(ValueError, match="one scoop index"):
        ev.evaluate_selection(None, train, test, pickers={"bad": lambda X: np.array([0, 2])})


def test_subprocess_and_in_process_vec_envs_train_the_same_policy(tmp_path):
    # ScoopDesign-v0's default is SubprocVecEnv x2 (measured faster with free cores); the choice must not change
    # what a seed trains.
    import zipfile

    weights = {}
    for vec in ("subproc", "dummy"):
        out = tmp_path / vec
        assert main(["train", "--algo", "ppo", "--env", "ScoopDesign-v0", "--steps", "128", "--seed", "0",
                     "--out", str(out), "--hyperparams", f"vec_env={vec}", "n_steps=32", "batch_size=32",
                     "n_epochs=1", "--no-tensorboard"]) == 0
        (run,) = out.iterdir()
        weights[vec] = zipfile.ZipFile(run / "model.zip").read("policy.pth")
    assert load_hyperparams("ScoopDesign-v0", "ppo")["vec_env"] == "subproc"
    assert weights["subproc"] == weights["dummy"]
