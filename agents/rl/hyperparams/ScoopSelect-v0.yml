# ScoopSelect-v0: one-step episodes, action = a scoop of the hand's catalog, observation = the 32^3 voxel grid.
# A live step is a whole dynamic trial (~0.3 s on the SSG), too slow for 20k PPO steps in an hour, so training
# replays a collected dataset (`dataset=`: reward = Bernoulli(measured success rate of the chosen scoop)).
# The path is relative to the working directory; override it with --env-kwargs dataset=PATH.
# Evaluate live with: scoop-gym eval RUN --env-kwargs dataset=null objects=novel
ppo:
  n_timesteps: 12000   # the VoxNet update dominates the cost (about 1-2 s per Adam step on 128 grids)
  policy: CnnPolicy
  n_envs: 2
  vec_env: dummy       # measured fastest: a tabulated step costs ~0.1 ms, a subprocess round trip more
  env_kwargs: {dataset: runs/ssg/data}
  n_steps: 256         # per env: 512 episodes per update
  batch_size: 128
  n_epochs: 3
  learning_rate: 0.0003
  gamma: 0.0            # one-step episodes: nothing to bootstrap
  gae_lambda: 1.0
  ent_coef: 0.01
  policy_kwargs:
    features_extractor_class: scoop_gym.agents.rl.extractors.VoxNetExtractor
    features_extractor_kwargs: {features_dim: 128}
    normalize_images: false   # occupancy in {0, 1} already
    net_arch: []
