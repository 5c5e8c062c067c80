"""Draw the voxel grids the selector sees: ``python scripts/plot_voxels.py OUT.png [OBJECT ...]``.

One panel per object (default: drink_can, large_box, coffee_mug, plush_toy), SSG scene, wall angle 0, seed 0;
object voxels in orange, wall voxels (the largest-x layer and beyond the object) in grey.
"""

import sys

import gymnasium as gym
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import scoop_gym  # noqa: F401


def main(argv: list[str]) -> int:
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    out, names = argv[0], argv[1:] or ["drink_can", "large_box", "coffee_mug", "plush_toy"]
    fig = Figure(figsize=(3.2 * len(names), 3.4))
    FigureCanvasAgg(fig)
    for i, name in enumerate(names):
        env = gym.make("ScoopGrasp-v0", hand="ssg", object=name, wall_angle=0.0, obs_mode="voxel")
        try:
            grid = env.reset(seed=0)[0]["voxels"][0] > 0
        finally:
            env.close()
        seen = env.unwrapped.layout
        wall = np.zeros_like(grid)
        xs = np.argwhere(grid)[:, 0]
        wall[xs.max():] = grid[xs.max():]  # the wall: the far layer along x (into the wall)
        colors = np.where(wall[..., None], [0.6, 0.6, 0.6, 0.35], [0.95, 0.55, 0.1, 0.9])
        ax = fig.add_subplot(1, len(names), i + 1, projection="3d")
        ax.voxels(grid, facecolors=colors, edgecolor=(0, 0, 0, 0.1), linewidth=0.2)
        ax.set_title(f"{name} (h = {seen.object_height * 100:.0f} cm)", fontsize=9)
        ax.set_xlabel("x → wall", fontsize=7)
        ax.set_ylabel("y", fontsize=7)
        ax.set_zlabel("z ↑", fontsize=7)
        ax.view_init(elev=22, azim=-125)
        ax.tick_params(labelsize=5)
    fig.suptitle("32³ occupancy grids (1 cm voxels) of object and wall", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    print(f"-> {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
