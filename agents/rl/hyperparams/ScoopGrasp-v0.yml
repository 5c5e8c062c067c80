# ScoopGrasp-v0: one scoop grasp trial per episode (~100 control steps of 25 ms, ~3.6 ms of compute per step on
# the SSG). Learning the whole approach-slide-close-lift sequence from scratch does not fit an hour on 2 cores, so
# the agents learn a residual on the scripted force-velocity controller (Johannink et al. 2019): env action =
# clip(scripted + scale * agent action, -1, 1). The agent sees the 23-float state observation.
# `--hyperparams env_wrapper=null` trains from scratch on the raw 4-D action (the leaderboard's "scratch" row).
# n_envs / vec_env: the faster setting measured by `python -m scoop_gym.agents.rl.vecbench` (docs/leaderboard.md).
ppo:
  n_timesteps: 50000
  policy: MlpPolicy
  n_envs: 2
  vec_env: subproc      # fastest on PyBullet with 2 free cores; on MuJoCo dummy is (docs/leaderboard.md)
  env_kwargs: {object: training}   # the 10 training objects, a random wall angle per episode
  env_wrapper:
    - scoop_gym.agents.rl.wrappers.ResidualScripted: {scale: 0.3}
  n_steps: 512          # per env: 1024 steps (~10 episodes) per update
  batch_size: 128
  n_epochs: 5
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: -1.0  # residual std 0.37 x scale 0.3: the scripted sequence survives the first updates

sac:
  n_timesteps: 15000    # SAC does a gradient step per env step: several times PPO's cost per step on CPU
  policy: MlpPolicy
  n_envs: 1
  vec_env: dummy
  env_kwargs: {object: training}
  env_wrapper:
    - scoop_gym.agents.rl.wrappers.ResidualScripted: {scale: 0.3}
  learning_starts: 1000
  buffer_size: 100000
  batch_size: 256
  learning_rate: 0.0003
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  policy_kwargs:
    net_arch: [64, 64]
