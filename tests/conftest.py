"""Shared test set-up: a private scoop_gym cache per test session.

``SCOOP_GYM_CACHE`` is set while this file is imported, before any test module imports
``scoop_gym``, and is inherited by pool workers and CLI subprocesses; the folder is removed at
the end of the session.
"""

from __future__ import annotations

import os
import shutil
import tempfile

_CACHE_DIR = tempfile.mkdtemp(prefix="scoop-gym-test-cache-")
os.environ["SCOOP_GYM_CACHE"] = _CACHE_DIR


def pytest_unconfigure(config):
    shutil.rmtree(_CACHE_DIR, ignore_errors=True)
