"""A VoxNet-style features extractor for stable-baselines3 policies on voxel observations (``ScoopSelect-v0``)."""

from __future__ import annotations

import gymnasium as gym
import torch
from scoop_gym.agents.selector.model import VoxNet, _conv
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn


class VoxNetExtractor(BaseFeaturesExtractor):
    """The convolutional layers of the selector's VoxNet (:class:`scoop_gym.agents.selector.model.VoxNet`: conv
    32×5³ stride 2, conv 32×3³, max-pool 2) and a dense layer of ``features_dim`` with ReLU.

    The flatten size comes from one forward pass (as SB3's ``NatureCNN``), so any cubic grid of ≥ 10 cells works.
    Dropout is off (``dropout``, default 0): PPO's ratio needs the same network at collection and update time.

    Args:
        observation_space: ``Box`` of shape ``(1, G, G, G)``.
        features_dim: width of the dense layer (128, as the selector's).
        dropout: VoxNet's dropout rates (0 = off).
    """

    def __init__(self, observation_space: gym.spaces.Box, features_dim: int = 128, dropout: float = 0.0):
        shape = tuple(observation_space.shape)
        if len(shape) != 4 or shape[0] != 1 or len(set(shape[1:])) != 1:
            raise ValueError(f"VoxNetExtractor takes (1, G, G, G) grids, got an observation of shape {shape}")
        super().__init__(observation_space, features_dim)
        voxnet = VoxNet(1, grid_size=int(shape[1]), dropout=dropout)
        self.cnn = voxnet.features  # the convolutional layers; SB3 adds its own heads
        self.linear = nn.Sequential(nn.Linear(voxnet.n_features, features_dim), nn.ReLU())

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        h = observations.contiguous(memory_format=torch.channels_last_3d)
        for layer in self.cnn:
            # _conv: the selector's fast path for a lone grid at inference (same result as layer(h)).
            h = _conv(layer, h) if isinstance(layer, nn.Conv3d) else layer(h)
        return self.linear(h)
