"""Thin wrapper: ``python scripts/bench.py [--quick] [--out FILE.json]`` is ``scoop-gym bench``."""

import sys

from scoop_gym.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
