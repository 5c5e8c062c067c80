"""Single-grid inference latency of a trained selector: ``python scripts/selector_latency.py MODEL.pt``.

Prints the median over 100 calls on 1 and 2 threads, and the training figures stored in the checkpoint.
"""

import statistics
import sys

import torch
from scoop_gym.agents.selector.predict import time_inference
from scoop_gym.agents.selector.train import load_checkpoint


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    model, meta = load_checkpoint(argv[0])
    for threads in (1, 2):
        torch.set_num_threads(threads)
        print(f"{threads} thread(s): {time_inference(model, 100) * 1e3:.2f} ms per grid")
    print(f"training: {meta['epochs_run']} epochs (best {meta['best_epoch']}), {meta['seconds']:.1f} s, "
          f"{statistics.median(meta['history']['seconds']):.2f} s per epoch, validation BCE {meta['val_loss']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
