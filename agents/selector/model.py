"""The VoxNet-style 3-D CNN that predicts, from a scene's occupancy grid, the success rate of every scoop (SPEC §2).

One network per hand: its ``N`` outputs are the hand's catalog scoops, in catalog order. The input is the
``32³`` occupancy grid of object *and* wall (:func:`scoop_gym.perception.scene_grid`, 1 cm cells, x into the
wall, z up), as a float tensor ``(B, 1, 32, 32, 32)`` of 0/1.

Layers and shapes for the 32³ grid (VoxNet, Maturana & Scherer 2015, with its dropout rates)::

    input                         (B,  1, 32, 32, 32)
    Conv3d(1→32, 5, stride 2)     (B, 32, 14, 14, 14)   (32 − 5) // 2 + 1 = 14
    ReLU, Dropout(0.2)
    Conv3d(32→32, 3)              (B, 32, 12, 12, 12)   14 − 3 + 1 = 12
    ReLU
    MaxPool3d(2)                  (B, 32,  6,  6,  6)
    Dropout(0.3), flatten         (B, 6912)             32 · 6³ = 6912
    Linear(6912→128), ReLU        (B, 128)
    Dropout(0.4)
    Linear(128→N)                 (B, N)                logits; sigmoid = predicted success rate per scoop

About 0.92 M parameters, 96 % of them in the first dense layer. The flatten size is found by one forward pass
on an empty grid (as SB3's ``NatureCNN``), so other grid sizes work too (at least 10 cells a side).

CPU cost (2 cores, AMD EPYC, torch 2.13): one Adam step on 32 grids ≈ 0.22 s; one grid at inference ≈ 2.5 ms
(3.8 ms on one core), thanks to the two kernel choices commented in the code.
"""

from __future__ import annotations

from collections.abc import Sequence

try:
    import torch
    from torch import nn
except ImportError as exc:  # pragma: no cover - depends on the environment
    raise ImportError("the scoop selector needs PyTorch: pip install 'scoop_gym[learn]' (or torch)") from exc

GRID_SIZE = 32
"""Cells per side of the input grid (``scoop_gym.perception.GRID_SIZE``; VoxNet's 32³)."""

VOXNET_DROPOUT: tuple[float, float, float] = (0.2, 0.3, 0.4)
"""Dropout after conv1, after the max-pool and after the dense layer: the rates of VoxNet's reference code."""

HIDDEN = 128
"""Width of the dense layer (SPEC §2)."""


def _conv(conv: nn.Conv3d, x: torch.Tensor) -> torch.Tensor:
    """``conv(x)``; a lone grid at inference goes straight to oneDNN.

    ATen's heuristic sends a batch of one small-kernel 3-D input (conv2's 32 × 14³) to ``slow_conv3d``
    (im2col + GEMM), 4.3 ms on 2 cores against 1.2 ms in oneDNN, the kernel it picks for batches of two or more.
    Same weights, same result up to float rounding (≈1e-7); training (autograd on) always takes ``conv``.
    """
    if (x.shape[0] == 1 and not torch.is_grad_enabled() and x.device.type == "cpu" and x.dtype == torch.float32
            and torch.backends.mkldnn.is_available() and torch.backends.mkldnn.enabled
            and conv.padding_mode == "zeros" and isinstance(conv.padding, tuple)):
        return torch.mkldnn_convolution(x, conv.weight, conv.bias, conv.padding, conv.stride, conv.dilation,
                                        conv.groups)
    return conv(x)


class VoxNet(nn.Module):
    """VoxNet-style 3-D CNN: occupancy grid → one logit per scoop.

    Args:
        n_scoops: number of outputs ``N`` (the scoops of one hand's catalog), ≥ 1.
        grid_size: cells per side of the cubic input grid (32; at least 10).
        dropout: one rate for all three dropout layers, or three rates (after conv1, after the pool, after the
            dense layer); ``0`` turns dropout off. Active in ``train()`` mode only.

    Attributes:
        n_scoops, grid_size, dropout: the constructor arguments (``dropout`` as a 3-tuple); a checkpoint stores
            them to rebuild the network.
        n_features: length of the flattened conv features (6912 for a 32³ grid).
    """

    def __init__(self, n_scoops: int, grid_size: int = GRID_SIZE,
                 dropout: float | Sequence[float] = VOXNET_DROPOUT) -> None:
        super().__init__()
        if isinstance(n_scoops, bool) or not isinstance(n_scoops, int) or n_scoops < 1:
            raise ValueError(f"n_scoops must be a positive int, got {n_scoops!r}")
        if isinstance(grid_size, bool) or not isinstance(grid_size, int) or grid_size < 10:
            raise ValueError(f"grid_size must be an int ≥ 10 (conv 5/2, conv 3, pool 2), got {grid_size!r}")
        rates = (float(dropout),) * 3 if isinstance(dropout, int | float) else tuple(float(p) for p in dropout)
        if len(rates) != 3 or not all(0.0 <= p < 1.0 for p in rates):
            raise ValueError(f"dropout must be one rate or three rates in [0, 1), got {dropout!r}")
        self.n_scoops = n_scoops
        self.grid_size = grid_size
        self.dropout = rates
        self.features = nn.Sequential(
            nn.Conv3d(1, 32, kernel_size=5, stride=2),
            nn.ReLU(),
            nn.Dropout(rates[0]),
            nn.Conv3d(32, 32, kernel_size=3),
            nn.ReLU(),
            nn.MaxPool3d(2),
            nn.Dropout(rates[1]),
            nn.Flatten(),
        )
        with torch.no_grad():
            self.n_features = int(self.features(torch.zeros(1, 1, grid_size, grid_size, grid_size)).shape[1])
        self.head = nn.Sequential(
            nn.Linear(self.n_features, HIDDEN),
            nn.ReLU(),
            nn.Dropout(rates[2]),
            nn.Linear(HIDDEN, n_scoops),
        )
        # Speed, not results: with one input channel the channels-last layout is the same memory, but it steers
        # oneDNN to a conv1 weight-gradient kernel ~4x faster on CPU (a training step of 32 grids: 0.30 → 0.22 s).
        self.features[0].to(memory_format=torch.channels_last_3d)

    @property
    def config(self) -> dict[str, int | list[float]]:
        """The constructor arguments as plain JSON-able values: ``VoxNet(**config)`` rebuilds the network."""
        return {"n_scoops": self.n_scoops, "grid_size": self.grid_size, "dropout": list(self.dropout)}

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Logits ``(B, N)`` for grids ``x`` of shape ``(B, 1, G, G, G)`` (float occupancy)."""
        g = self.grid_size
        if x.ndim != 5 or tuple(x.shape[1:]) != (1, g, g, g):
            raise ValueError(f"expected grids of shape (B, 1, {g}, {g}, {g}), got {tuple(x.shape)}")
        h = x.contiguous(memory_format=torch.channels_last_3d)
        for layer in self.features:
            h = _conv(layer, h) if isinstance(layer, nn.Conv3d) else layer(h)
        return self.head(h)

    def predict_proba(self, x: torch.Tensor) -> torch.Tensor:
        """Predicted success rate per scoop, ``sigmoid(forward(x))``, ``(B, N)`` in (0, 1).

        Runs in whatever mode the module is in; :func:`scoop_gym.agents.selector.predict.predict` is the
        eval-mode, no-grad, batched, NumPy version.
        """
        return torch.sigmoid(self.forward(x))
