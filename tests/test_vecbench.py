"""The vec-env benchmark measures every setting on the engine asked."""

from __future__ import annotations

import json

from scoop_gym.agents.rl import vecbench
from scoop_gym.agents.rl.config import load_hyperparams
from scoop_gym.agents.rl.envs import make_vec_env


def test_vecbench_measures_each_setting_on_the_engine_asked(tmp_path, monkeypatch):
    monkeypatch.setattr(vecbench, "STEPS", {"ScoopGrasp-v0": 4, "ScoopDesign-v0": 4})
    out = tmp_path / "vecbench.json"
    assert vecbench.main(["--envs", "ScoopGrasp-v0,ScoopDesign-v0", "--engine", "mujoco", "--repeats", "1",
                          "--out", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["engine"] == "mujoco" and [r["env_id"] for r in doc["results"]] == ["ScoopGrasp-v0", "ScoopDesign-v0"]
    for r in doc["results"]:
        assert [(row["vec_env"], row["n_envs"]) for row in r["rows"]] == list(vecbench.SETTINGS)
        assert all(row["steps_per_second"] > 0 and len(row["repeats"]) == 1 for row in r["rows"])
    # The grasp env is built on that engine; the design env takes no engine argument from the bench.
    venv = make_vec_env("ScoopGrasp-v0", load_hyperparams("ScoopGrasp-v0", "ppo"), "ssg", seed=0, n_envs=1,
                        vec_env="dummy", extra_kwargs=vecbench._env_kwargs("ScoopGrasp-v0", "mujoco"))
    try:
        assert venv.envs[0].unwrapped.engine == "mujoco"
    finally:
        venv.close()
    assert vecbench._env_kwargs("ScoopDesign-v0", "mujoco") is None
    assert vecbench._env_kwargs("ScoopSelect-v0", "mujoco", "data") == {"dataset": "data"}
