"""Aggregate statistics of benchmark scores, as Agarwal et al. define them ("Deep Reinforcement Learning at the
Edge of the Statistical Precipice", NeurIPS 2021) and their rliable library computes them, in numpy alone.

Scores are a matrix ``(runs, tasks)``: ``scores[n, m]`` is run (seed) ``n`` on task ``m``; a 1-D array is one task.
On the leaderboard a run is a seed, its score the success rate over its track's fixed evaluation episodes, and
each leaderboard row is its own task (one column).

* :func:`iqm` — interquartile mean of all runs × tasks pooled: the 25 % trimmed mean, ``int(0.25 · N)`` values
  cut from each end of the ``N`` sorted scores (rliable's ``aggregate_iqm`` =
  ``scipy.stats.trim_mean(scores, 0.25, axis=None)``; 1..8 → mean of 3..6 = 4.5).
* :func:`aggregate_mean` — the mean over tasks of each task's mean over runs (rliable's ``aggregate_mean``).
* :func:`probability_of_improvement` — ``P(X > Y)``: per task, the Mann–Whitney U statistic of X's runs against
  Y's, ``#(x > y) + ½ #(x = y)``, over ``n_x · n_y`` pairs; averaged over tasks (rliable's
  ``probability_of_improvement``).
* :func:`bootstrap_ci` and :func:`probability_of_improvement_ci` — percentile intervals from the stratified
  bootstrap: each resample draws, within each task (stratum), as many runs as the task has, with replacement
  (rliable's ``StratifiedBootstrap``; for two score sets, each is resampled independently:
  ``StratifiedIndependentBootstrap``). The bounds are numpy's linearly interpolated percentiles. The generator
  is seeded: the same scores give the same interval.

rliable is not a dependency (adding it would change the locked dependency set that stamps every stored
result); the tests check these functions against hand-computed values and scipy.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

STATISTICS = ("iqm", "mean")
_CHUNK = 256  # resamples per vectorized batch of the probability-of-improvement bootstrap


def score_matrix(scores) -> np.ndarray:
    """``scores`` as a float ``(runs, tasks)`` matrix (a 1-D sequence is one task).

    Raises:
        ValueError: no runs or tasks, more than two dimensions, or a value that is not finite.
    """
    m = np.asarray(scores, dtype=float)
    if m.ndim == 1:
        m = m[:, None]
    if m.ndim != 2 or m.shape[0] < 1 or m.shape[1] < 1:
        raise ValueError(f"scores must be a non-empty (runs, tasks) matrix or a 1-D sequence, got shape {m.shape}")
    if not np.all(np.isfinite(m)):
        raise ValueError("scores must be finite")
    return m


def _iqm_batch(samples: np.ndarray) -> np.ndarray:
    """IQM of each ``(runs, tasks)`` matrix of ``samples`` ``(reps, runs, tasks)``, pooled over runs and tasks."""
    flat = np.sort(samples.reshape(samples.shape[0], -1), axis=1)
    n = flat.shape[1]
    cut = int(0.25 * n)  # scipy.stats.trim_mean's lowercut: int(proportiontocut * nobs)
    return flat[:, cut:n - cut].mean(axis=1)


def _mean_batch(samples: np.ndarray) -> np.ndarray:
    return samples.mean(axis=1).mean(axis=1)


_BATCH: dict[str, Callable[[np.ndarray], np.ndarray]] = {"iqm": _iqm_batch, "mean": _mean_batch}


def iqm(scores) -> float:
    """Interquartile mean (25 % trimmed mean) of all runs × tasks pooled; see the module doc.

    Args:
        scores: ``(runs, tasks)`` matrix, or 1-D runs of one task (success rates in [0, 1] on the leaderboard).

    Returns:
        The mean of the sorted scores with ``int(0.25 · N)`` cut from each end.
    """
    return float(_iqm_batch(score_matrix(scores)[None])[0])


def aggregate_mean(scores) -> float:
    """Mean over tasks of each task's mean over runs.

    Args:
        scores: ``(runs, tasks)`` matrix, or 1-D runs of one task.
    """
    return float(_mean_batch(score_matrix(scores)[None])[0])


def _poi_batch(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """P(X > Y) of each resample: ``x`` ``(reps, n_x, tasks)``, ``y`` ``(reps, n_y, tasks)`` -> ``(reps,)``."""
    greater = (x[:, :, None, :] > y[:, None, :, :]).mean(axis=(1, 2))
    ties = (x[:, :, None, :] == y[:, None, :, :]).mean(axis=(1, 2))
    return (greater + 0.5 * ties).mean(axis=1)


def probability_of_improvement(scores_x, scores_y) -> float:
    """``P(X > Y)`` averaged over tasks, ties counted ½ (Mann–Whitney); X and Y may have different run counts.

    Args:
        scores_x: ``(runs_x, tasks)`` scores of X (1-D: one task).
        scores_y: ``(runs_y, tasks)`` scores of Y, the same tasks.

    Returns:
        The probability in [0, 1] that a run of X beats a run of Y on a task, averaged over tasks.

    Raises:
        ValueError: X and Y have different numbers of tasks.
    """
    x, y = score_matrix(scores_x), score_matrix(scores_y)
    if x.shape[1] != y.shape[1]:
        raise ValueError(f"X has {x.shape[1]} tasks and Y {y.shape[1]}: compare the same tasks")
    return float(_poi_batch(x[None], y[None])[0])


def _resample(m: np.ndarray, rng: np.random.Generator, reps: int) -> np.ndarray:
    """``reps`` stratified resamples ``(reps, runs, tasks)``: runs drawn with replacement within each task."""
    runs, tasks = m.shape
    idx = rng.integers(0, runs, size=(reps, runs, tasks))
    return m[idx, np.arange(tasks)[None, None, :]]


def _percentiles(values: np.ndarray, confidence: float) -> tuple[float, float]:
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")
    alpha = 100.0 * (1.0 - confidence) / 2.0
    lo, hi = np.percentile(values, [alpha, 100.0 - alpha])
    return float(lo), float(hi)


def _check_reps(reps: int) -> int:
    if isinstance(reps, bool) or int(reps) != reps or reps < 1:
        raise ValueError(f"reps must be a positive int, got {reps!r}")
    return int(reps)


def bootstrap_ci(scores, statistic: str = "iqm", reps: int = 50000, confidence: float = 0.95,
                 seed: int = 0) -> tuple[float, float]:
    """Stratified-bootstrap percentile interval of ``statistic`` (``"iqm"`` or ``"mean"``) of ``scores``.

    Args:
        scores: ``(runs, tasks)`` matrix or 1-D runs of one task.
        statistic: ``"iqm"`` (:func:`iqm`) or ``"mean"`` (:func:`aggregate_mean`).
        reps: bootstrap resamples (rliable's default: 50000).
        confidence: coverage of the interval (0.95: the 2.5th and 97.5th percentiles).
        seed: seed of the resampling generator.

    Returns:
        ``(low, high)``; a single run per task gives ``(estimate, estimate)``.
    """
    if statistic not in _BATCH:
        raise ValueError(f"unknown statistic {statistic!r}; valid: {', '.join(STATISTICS)}")
    m = score_matrix(scores)
    reps = _check_reps(reps)
    rng = np.random.default_rng(seed)
    values = np.concatenate([_BATCH[statistic](_resample(m, rng, min(_CHUNK * 16, reps - start)))
                             for start in range(0, reps, _CHUNK * 16)])
    return _percentiles(values, confidence)


def probability_of_improvement_ci(scores_x, scores_y, reps: int = 2000, confidence: float = 0.95,
                                  seed: int = 0) -> tuple[float, float]:
    """Percentile interval of :func:`probability_of_improvement`, X and Y resampled independently, each within
    its tasks (rliable's ``StratifiedIndependentBootstrap``; 2000 resamples as in rliable's examples)."""
    x, y = score_matrix(scores_x), score_matrix(scores_y)
    if x.shape[1] != y.shape[1]:
        raise ValueError(f"X has {x.shape[1]} tasks and Y {y.shape[1]}: compare the same tasks")
    reps = _check_reps(reps)
    rng = np.random.default_rng(seed)
    values = []
    for start in range(0, reps, _CHUNK):
        n = min(_CHUNK, reps - start)
        values.append(_poi_batch(_resample(x, rng, n), _resample(y, rng, n)))
    return _percentiles(np.concatenate(values), confidence)


def summary(scores, reference=None, reps: int = 50000, poi_reps: int = 2000, confidence: float = 0.95,
            seed: int = 0) -> dict:
    """Everything the leaderboard shows of one row's scores: IQM and mean with intervals, and, given the
    reference row's scores, the probability of improvement over it with its interval (JSON-ready).

    Args:
        scores: the row's ``(runs, tasks)`` scores (1-D: its seeds).
        reference: the reference row's scores, or None (then ``p_improvement`` and its interval are None).
        reps: resamples of the IQM and mean intervals.
        poi_reps: resamples of the probability-of-improvement interval.
        confidence: coverage of every interval.
        seed: seed of the resampling.

    Returns:
        ``{"iqm", "iqm_ci95", "mean", "mean_ci95", "p_improvement", "p_improvement_ci95"}`` (intervals as
        ``[low, high]``; named for the default 95 %).
    """
    m = score_matrix(scores)
    out = {"iqm": iqm(m), "iqm_ci95": list(bootstrap_ci(m, "iqm", reps, confidence, seed)),
           "mean": aggregate_mean(m), "mean_ci95": list(bootstrap_ci(m, "mean", reps, confidence, seed)),
           "p_improvement": None, "p_improvement_ci95": None}
    if reference is not None:
        out["p_improvement"] = probability_of_improvement(m, reference)
        out["p_improvement_ci95"] = list(probability_of_improvement_ci(m, reference, poi_reps, confidence, seed))
    return out
