"""Scoop grasp trials with the reference controller, one job per module.

- :mod:`~scoop_gym.trials.spec`: :class:`TrialSpec` and :class:`TrialOutcome`.
- :mod:`~scoop_gym.trials.run`: :func:`run_one` (one trial in this process), :func:`pair_success_rate`.
- :mod:`~scoop_gym.trials.log`: :func:`read_log`, the reader of resumable trial logs.
- :mod:`~scoop_gym.trials.pool`: :func:`run_specs`, :func:`run_logged`, :func:`run_trials`: many trials on a
  process pool or Ray.

Success rates and their intervals are :mod:`scoop_gym.stats`'s.
"""

from scoop_gym.trials.log import read_log
from scoop_gym.trials.pool import default_workers, run_logged, run_specs, run_trials
from scoop_gym.trials.run import pair_success_rate, run_one
from scoop_gym.trials.spec import TrialOutcome, TrialSpec

__all__ = ["TrialOutcome", "TrialSpec", "default_workers", "pair_success_rate", "read_log", "run_logged",
           "run_one", "run_specs", "run_trials"]
