"""Named design methods: the settings of :class:`~.runner.DesignSettings` each stands for, and the default.

A method fixes the optimizer, the objective and their budgets; ``scoop-gym design --method NAME`` starts from its
settings and any option given on the command line overrides one of them. The leaderboard's design track measures
the same methods on held-out object–wall pairs (``agents/leaderboard/manifest.yml``: rows ``ga``,
``rollout-search`` and ``ga-rerank``, whose settings ``tests/test_design_methods.py`` holds equal to these), and
its rule (:func:`scoop_gym.agents.leaderboard.results.design_verdict`) names each hand's default.
"""

from __future__ import annotations

from dataclasses import replace

from .runner import DesignSettings

METHODS: dict[str, dict] = {
    # The source's method: the genetic algorithm on the quasi-static objective (SPEC §2), with DesignSettings'
    # own population and stall rule (the library's defaults).
    "ga": {"optimizer": "ga", "objective": "gii"},
    # Random search on the success rate of scripted MuJoCo trials: 24 designs x 2 trials per pair, each pair's
    # candidates meeting the same seeded scenes.
    "rollout-search": {"optimizer": "random", "objective": "rollout", "budget": 24, "population": 24,
                       "rollout_trials": 2, "rollout_engine": "mujoco"},
    # The GA, then its 5 best distinct feasible candidates re-ranked by 3 scripted MuJoCo trials each.
    "ga-rerank": {"optimizer": "ga", "objective": "gii", "rerank": 5, "rerank_trials": 3, "rerank_engine": "mujoco"},
}

DEFAULT_METHODS: dict[str, str] = {"ssg": "rollout-search", "softhand": "rollout-search"}
"""Each hand's default method: the leaderboard's design verdict at physics version 5 (docs/leaderboard.md)."""


def check_method(name: str) -> str:
    if name not in METHODS:
        raise ValueError(f"unknown design method {name!r}; valid: {', '.join(METHODS)}")
    return name


def default_method(hand: str) -> str:
    """The default design method of ``hand`` (a hand name, as :func:`scoop_gym.design.check_hand` returns)."""
    return DEFAULT_METHODS[hand]


def method_settings(hand: str, method: str | None = None, **overrides) -> DesignSettings:
    """The settings of ``method`` (default: the hand's) on ``hand``, with ``overrides`` (fields of
    :class:`~.runner.DesignSettings`; a None value keeps the method's) applied, checked."""
    name = check_method(default_method(hand) if method is None else method)
    settings = replace(DesignSettings(hand=hand, **METHODS[name]),
                       **{k: v for k, v in overrides.items() if v is not None})
    settings.check()
    return settings
