"""Agents that consume scoop_gym rollouts: design, clustering, selection, RL baselines."""
