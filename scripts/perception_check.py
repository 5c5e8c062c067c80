"""Reproduce the figures of docs/perception.md: ``python scripts/perception_check.py``.

1. Segmentation against PyBullet's own mask, and the timings of each step, over the 10 training objects × 6 wall
   angles with the env's randomization (medians).
2. Voxels of the large box and the drink can at three camera resolutions (holes in slanted surfaces).
"""

import statistics
import sys
import time

import numpy as np

from scoop_gym.objects import get_object, resolve_objects
from scoop_gym.perception import DepthCamera, observe_voxels, place_camera, valid_pixels
from scoop_gym.scene.scene import Randomization, draw_layout
from scoop_gym.sim.bullet import BulletWorld


def build(world, obj, angle, rng, randomization):
    """The env's scene: the layout drawn, then built in ``world``."""
    layout = draw_layout(obj, angle, None, rng, randomization)
    world.add_scene(obj, layout)
    return layout


def observe(world, layout, camera=None):
    """The env's voxel observation, and the capture's time, s."""
    eye, target = place_camera(layout)
    t0 = time.perf_counter()
    frame = world.capture_depth(camera or DepthCamera(), eye, target)
    render = time.perf_counter() - t0
    return observe_voxels(frame, eye, np.random.default_rng(0)), render


def segmentation_quality() -> None:
    rng = np.random.default_rng(0)
    precision, recall, timings = [], [], {k: [] for k in ("render", "cloud", "segment", "voxelize")}
    for obj in resolve_objects("training"):
        for angle in np.linspace(0.0, 2 * np.pi, 6, endpoint=False):
            sim = BulletWorld()
            try:
                layout = build(sim, obj, float(angle), rng, Randomization())
                seen, render = observe(sim, layout)
                labels = seen.frame.segmentation[valid_pixels(seen.frame.depth)]
                truth, found = labels == sim.body("object"), seen.segmentation.object_mask
                precision.append((truth & found).sum() / found.sum())
                recall.append((truth & found).sum() / truth.sum())
                timings["render"].append(render * 1e3)
                for k in ("cloud", "segment", "voxelize"):
                    timings[k].append(seen.timings[k] * 1e3)
            finally:
                sim.close()
    print(f"{len(precision)} scenes: precision median {np.median(precision):.3f} (min {min(precision):.3f}), "
          f"recall median {np.median(recall):.3f} (min {min(recall):.3f})")
    total = [sum(v) for v in zip(*timings.values(), strict=True)]
    print("median ms: " + ", ".join(f"{k} {statistics.median(v):.2f}" for k, v in timings.items())
          + f", whole {statistics.median(total):.2f}")


def resolution() -> None:
    for name in ("large_box", "drink_can"):
        sim = BulletWorld()
        try:
            layout = build(sim, get_object(name), 0.0, np.random.default_rng(0), Randomization.none())
            for w, h in ((80, 60), (120, 90), (160, 120)):
                grid = observe(sim, layout, DepthCamera(width=w, height=h))[0].grid
                print(f"{name} at {w}x{h}: {int(grid.sum())} occupied voxels")
        finally:
            sim.close()


if __name__ == "__main__":
    segmentation_quality()
    resolution()
    sys.exit(0)
