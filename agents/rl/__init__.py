"""Learning baselines with stable-baselines3: per-env hyperparameters (``hyperparams/*.yml``), training into run
folders, evaluation with Wilson intervals, the scripted and random reference policies, and a vec-env benchmark.

Needs the ``rl`` extra (``pip install 'scoop_gym[rl]'``: stable-baselines3, torch, tensorboard).
"""
