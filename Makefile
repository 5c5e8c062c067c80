# Set-up and everyday commands. `make run` and `make test` work on a fresh checkout: they create .venv, install
# every dependency at the exact version and hash of requirements.lock (torch's CPU build included), then the
# package itself (editable, no dependency resolution), then run.

PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
LOCK := requirements.lock
# Where pip finds torch 2.13.0+cpu: machines of this workplace keep the wheel in /opt/wheels; elsewhere pass
# PIP_ARGS="--extra-index-url https://download.pytorch.org/whl/cpu".
PIP_ARGS ?= $(if $(wildcard /opt/wheels/torch-*),--find-links /opt/wheels)
# The extras the lock holds (all of them); `make lock` resolves pyproject.toml's ranges with these.
EXTRAS := test rl learn ray mujoco
# Reinstall only when the lock or pyproject.toml changes (or the venv is new).
STAMP := $(VENV)/.installed-stamp
# The one Python and platform (uv's names) that `make lock` resolves the lock for: it installs nowhere else.
# Before the venv is created or installed into, scripts/check_lock_platform.py checks the interpreter against
# them, so another Python or platform stops at once with what to run instead, not midway through pip with a
# hash error. SKIP_LOCK_CHECK=1 skips the check.
LOCK_PYTHON := 3.11
LOCK_PLATFORM := x86_64-manylinux_2_28
check_lock = $(if $(SKIP_LOCK_CHECK),,@$(1) scripts/check_lock_platform.py --python $(LOCK_PYTHON) \
	--platform $(LOCK_PLATFORM) --lock $(LOCK) --goal '$(MAKECMDGOALS)' $(2))

RUN_DIR ?= runs/quick
PYTEST_ARGS ?=

.PHONY: run test lint bench bench-quick install lock clean

$(BIN)/python:
	$(call check_lock,$(PYTHON))
	$(PYTHON) -m venv $(VENV)

$(STAMP): $(LOCK) pyproject.toml | $(BIN)/python
	$(call check_lock,$(BIN)/python,--venv $(VENV))
	$(BIN)/python -m pip install --require-hashes --no-deps $(PIP_ARGS) -r $(LOCK)
	$(BIN)/python -m pip install --no-deps --no-build-isolation -e .
	touch $@

install: $(STAMP)

# The main job: the whole method on small budgets (design, cluster, collect, train, select on novel objects).
run: $(STAMP)
	$(BIN)/scoop-gym pipeline --quick --seed 0 --workers 2 --out $(RUN_DIR)

test: $(STAMP)
	$(BIN)/python -m pytest -q $(PYTEST_ARGS)

lint: $(STAMP)
	$(BIN)/ruff check .

bench: $(STAMP)
	$(BIN)/scoop-gym bench --out runs/bench/bench.json

bench-quick: $(STAMP)
	$(BIN)/scoop-gym bench --quick --out runs/bench/bench-quick.json

# Refresh the lock after changing a dependency in pyproject.toml or requirements-lock.in; commit both files.
# uv resolves for CPython $(LOCK_PYTHON) on $(LOCK_PLATFORM) (the machines the figures come from), with hashes.
LOCK_VENV := .lock-venv
lock:
	$(PYTHON) -m venv $(LOCK_VENV)
	$(LOCK_VENV)/bin/python -m pip install -q uv==0.13.15
	$(LOCK_VENV)/bin/uv pip compile pyproject.toml $(addprefix --extra ,$(EXTRAS)) -c requirements-lock.in \
		--python-version $(LOCK_PYTHON) --python-platform $(LOCK_PLATFORM) $(PIP_ARGS) --no-emit-find-links \
		--generate-hashes --custom-compile-command 'make lock' -o $(LOCK)

clean:
	rm -rf build dist *.egg-info .pytest_cache .ruff_cache
