# The learning benchmark run by `scoop-gym leaderboard` (scoop_gym.agents.leaderboard).
#
# One entry per row of the leaderboard: a track (env and evaluation), a policy (a reference policy, or an
# algorithm with its hyperparameter section and a budget in env steps), run on each hand, engine and seed.
# Every run of a row is keyed in OUT/runs.jsonl by everything it depends on (this file's resolved entry, the
# hand, engine, seed, evaluation episodes, and scoop_gym.provenance.result_stamp), so a change here re-runs
# exactly the rows it touches. `quick:` blocks replace values for --quick (tiny budgets, for tests and a smoke
# run); they never change the full benchmark.
#
# The full protocol's results, measured at physics version 5, are docs/leaderboard.md.

version: 1

protocol:
  engine: mujoco                 # train and evaluate every row on this engine
  transfer_engines: [pybullet]   # references and each track's best learned row are also evaluated here
  seeds: [0, 1, 2, 3, 4]         # per learned row and per stochastic reference (>= 5)
  eval_seed: 100                 # seed of the evaluation envs: the same episodes for every policy of a track
  eval_episodes: 100             # evaluation episodes per seed and split (design track: pairs, see `pairs`)
  bootstrap_reps: 50000          # stratified-bootstrap resamples for IQM and mean intervals (rliable's default)
  poi_reps: 2000                 # resamples for the probability-of-improvement interval (rliable's examples)
  confidence: 0.95
  curve_points: 100              # learning curves: success sampled at this many env-step points per seed
  curve_window: 50               # training episodes in each point's running mean
  quick:
    seeds: [0, 1]
    eval_episodes: 3
    transfer_engines: []
    bootstrap_reps: 2000
    poi_reps: 500
    curve_points: 20
    curve_window: 5
    # hyperparameter overrides of every learned row in quick mode, by algorithm (tiny updates, one env)
    overrides:
      ppo: {n_envs: 1, vec_env: dummy, n_steps: 64, batch_size: 64, n_epochs: 1}
      sac: {learning_starts: 64, buffer_size: 2000, batch_size: 64}
      dqn: {learning_starts: 16, buffer_size: 64, batch_size: 16, target_update_interval: 32}

hands:
  # the scoops each hand is benchmarked with: the catalog of Table I, and its own original scoop
  ssg: {catalog: [1A, 1B, 1C, OS], original: OS}
  softhand: {catalog: [2A, 2B, 2C, 2D, none], original: none}

tracks:
  control:
    env_id: ScoopGrasp-v0
    score: success               # a seed's score: the success rate over its evaluation episodes
    reference: scripted          # probability of improvement is over this row
    hand_env_kwargs:             # the hand's original scoop (OS on the SSG, none on the SoftHand)
      ssg: {scoop: OS}
      softhand: {scoop: none}
    train_env_kwargs: {object: training}
    splits:                      # evaluation env kwargs; the first split is the row's score
      training: {object: training}
      heldout: {object: novel}   # the generalization column
    rows:
      - {id: random, kind: reference, policy: random, stochastic: true}
      - {id: scripted, kind: reference, policy: scripted}
      - id: ppo-residual
        kind: learned
        algo: ppo
        label: PPO, residual on the scripted controller
        hyperparams: {file: ScoopGrasp-v0.yml, section: ppo}
        steps: 200000
        quick: {steps: 256}
      - id: sac-residual
        kind: learned
        algo: sac
        label: SAC, residual on the scripted controller
        hyperparams: {file: ScoopGrasp-v0.yml, section: sac}
        steps: 100000
        quick: {steps: 192}
      - id: ppo-scratch
        kind: learned
        algo: ppo
        label: PPO from scratch (raw 4-D action)
        hyperparams: {file: ScoopGrasp-v0.yml, section: ppo, overrides: {env_wrapper: null, policy_kwargs: {net_arch: [64, 64]}}}
        steps: 1000000
        quick: {steps: 256}
      - id: sac-scratch
        kind: learned
        algo: sac
        label: SAC from scratch (raw 4-D action)
        hyperparams: {file: ScoopGrasp-v0.yml, section: sac, overrides: {env_wrapper: null}}
        steps: 300000
        quick: {steps: 192}

  select:
    env_id: ScoopSelect-v0
    score: success
    reference: best-constant    # issue 24's reference of the track: the best constant scoop
    hand_env_kwargs:
      ssg: {scoops: "1A,1B,1C,OS"}
      softhand: {scoops: "2A,2B,2C,2D,none"}
    train_env_kwargs: {dataset: "{dataset}"}   # the collected dataset below, replayed (tabulated steps)
    splits:
      novel: {dataset: null, objects: novel}   # live trials on the novel objects
    dataset:                     # scoop_gym.agents.selector.collect.CollectSettings (scoops: the hand's catalog)
      objects: training
      entries_per_object: 8
      trials: 3
      augment: 2
      seed: 0
      quick: {objects: drink_can, entries_per_object: 2, trials: 1, augment: 0}
    selector:                    # scoop_gym.agents.selector.train.train_selector on the dataset (the CNN row)
      epochs: 200
      batch_size: 32
      lr: 0.001
      val_fraction: 0.2
      patience: 15
      seed: 0
      quick: {epochs: 1, val_fraction: 0.0, patience: null}
    rows:
      - {id: random, kind: reference, policy: random, stochastic: true}
      - {id: best-constant, kind: reference, policy: best-constant, label: best constant scoop (on the dataset)}
      - {id: nearest-neighbour, kind: reference, policy: nearest-grid, label: nearest neighbour (voxel grids)}
      - {id: cnn, kind: reference, policy: cnn, label: supervised CNN selector}
      - {id: oracle, kind: reference, policy: oracle, label: oracle (tries every scoop on the scene)}
      - id: ppo
        kind: learned
        algo: ppo
        label: PPO + VoxNet on the dataset
        hyperparams: {file: ScoopSelect-v0.yml, section: ppo}
        steps: 20000
        quick: {steps: 64, overrides: {n_steps: 32, batch_size: 32}}
      - id: dqn
        kind: learned
        algo: dqn
        label: DQN + VoxNet on the dataset
        hyperparams:
          inline:
            n_timesteps: 20000
            policy: CnnPolicy
            n_envs: 1
            vec_env: dummy
            learning_starts: 1000
            buffer_size: 4000    # 32^3 float grids: 128 KiB each, twice (obs and next obs)
            batch_size: 64
            train_freq: 4
            target_update_interval: 1000
            exploration_fraction: 0.3
            exploration_final_eps: 0.05
            learning_rate: 0.0001
            gamma: 0.0
            policy_kwargs:
              features_extractor_class: scoop_gym.agents.rl.extractors.VoxNetExtractor
              features_extractor_kwargs: {features_dim: 128}
              normalize_images: false
              net_arch: []
        steps: 20000
        quick: {steps: 64}

  design:
    env_id: ScoopDesign-v0
    score: dynamic-success       # a seed's score: mean over the held-out pairs of the design's dynamic success rate
    reference: original          # the hand's original scoop (OS / none): issue 24's reference of the track
    method_baseline: ga          # the design rule's baseline: a method with rollouts that beats it within 5x its
                                 # seconds per pair becomes scoop-gym design's default
    train_env_kwargs: {objects: design}
    pairs:                       # held-out object-wall pairs (objects outside the design set), seeded eval_seed
      objects: novel
      orientations: 10           # wall angles per object: 10 objects x 10 = 100 pairs
      trials: 5                  # scripted dynamic trials per pair and design
      quick: {objects: novel_box, orientations: 2, trials: 1}
    catalog_pairs:               # where best-catalog picks its scoop (the design set): not the held-out pairs
      objects: design
      orientations: 1
      seed: 0
      trials: 3
      quick: {objects: cracker_box, orientations: 1, trials: 1}
    rows:
      - {id: original, kind: reference, policy: original, label: the hand's original scoop (OS / none)}
      - {id: best-catalog, kind: reference, policy: best-catalog, label: best Table I scoop}
      - id: ga
        kind: reference
        policy: ga
        stochastic: true
        label: GA on the quasi-static objective
        settings: {population: 100, stall_generations: 3, tolerance: 0.001}
        quick: {settings: {population: 12, stall_generations: 1}}
      - id: ga-fc
        kind: reference
        policy: ga
        stochastic: true
        label: GA on the quasi-static objective with Ferrari–Canny's index
        settings: {population: 100, stall_generations: 3, tolerance: 0.001, quality: ferrari_canny}
        quick: {settings: {population: 12, stall_generations: 1, quality: ferrari_canny}}
      - id: cmaes
        kind: reference
        policy: cmaes
        stochastic: true
        label: CMA-ES on the quasi-static objective
        settings: {budget: 1600}
        quick: {settings: {budget: 48}}
      - id: random-search
        kind: reference
        policy: random
        stochastic: true
        label: random search at the GA's budget
        budget_match: ga         # per pair, the evaluations the GA row spent on it (same seed)
      - id: rollout-search
        kind: reference
        policy: rollout-search
        stochastic: true
        label: random search on the rollout objective (24 designs x 2 trials per pair)
        settings: {budget: 24, population: 24, trials: 2}
        quick: {settings: {budget: 2, population: 2, trials: 1}}
      - id: ga-rerank
        kind: reference
        policy: ga-rerank
        stochastic: true
        label: GA, its 5 best candidates re-ranked by 3 trials each
        settings: {population: 100, stall_generations: 3, tolerance: 0.001, candidates: 5, trials: 3}
        quick: {settings: {population: 12, stall_generations: 1, candidates: 2, trials: 1}}
      - id: ppo
        kind: learned
        algo: ppo
        label: PPO amortized designer
        hyperparams: {file: ScoopDesign-v0.yml, section: ppo}
        steps: 100000
        quick: {steps: 128}
      - id: ppo-rollout
        kind: learned
        algo: ppo
        label: PPO amortized designer, rollout reward (one trial per step)
        hyperparams: {file: ScoopDesign-v0.yml, section: ppo, overrides: {env_kwargs: {objects: design, objective: rollout, rollout_trials: 1}, success_key: rollout_success}}
        steps: 20000
        quick: {steps: 32, overrides: {n_steps: 16, batch_size: 16}}
      - id: sac
        kind: learned
        algo: sac
        label: SAC amortized designer
        hyperparams:
          inline:              # the ppo section's env, wrapper and network; SAC's own settings
            n_timesteps: 50000
            policy: MlpPolicy
            n_envs: 1
            vec_env: dummy
            env_kwargs: {objects: design}
            env_wrapper:
              - scoop_gym.agents.rl.wrappers.ScaleObservation: {scale: [10, 10, 10, 10, 10, 1, 1, 1, 10]}
            success_key: feasible
            learning_starts: 1000
            buffer_size: 100000
            batch_size: 256
            learning_rate: 0.0003
            gamma: 0.0         # one-step episodes: nothing to bootstrap
            policy_kwargs:
              net_arch: [64, 64]
        steps: 50000
        quick: {steps: 96}
