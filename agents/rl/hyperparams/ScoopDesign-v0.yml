# ScoopDesign-v0: one-step episodes, observation = 9 features of an object-wall pair, action = the design vector
# [dx, dy, l, w, gamma_s, gamma_h] in [-1, 1]^6, reward = the quasi-static objective GII + 1/(1 + misalignment)
# (0 if infeasible; ~8 ms per step with the evaluator's set-up). PPO learns an amortized designer: one forward pass
# per pair instead of a per-pair optimization. Success = a feasible design (success_key: feasible).
ppo:
  n_timesteps: 30000
  policy: MlpPolicy
  n_envs: 2
  vec_env: subproc     # measured fastest with 2 free cores (docs/leaderboard.md; on a loaded machine: dummy)
  env_kwargs: {objects: design}
  env_wrapper:
    # metres -> decimetres (height, depth, breadth, half sizes, gap), kg and cos/sin as they are
    - scoop_gym.agents.rl.wrappers.ScaleObservation: {scale: [10, 10, 10, 10, 10, 1, 1, 1, 10]}
  success_key: feasible
  n_steps: 256         # per env: 512 pairs per update
  batch_size: 128
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.0
  gae_lambda: 1.0
  ent_coef: 0.0
  policy_kwargs:
    net_arch: [64, 64]
