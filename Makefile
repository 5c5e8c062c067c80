# Set-up and everyday commands. `make run` and `make test` work on a fresh checkout:
# they create .venv, install torch (CPU wheel) and the package with its extras, then run.

PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
# The CPU wheel on these machines; elsewhere add e.g. TORCH_PIP_ARGS="--index-url https://download.pytorch.org/whl/cpu"
TORCH_SPEC ?= torch==2.13.0
TORCH_PIP_ARGS ?=
EXTRAS ?= test,rl,learn,ray
# Reinstall only when pyproject.toml changes (or the venv is new).
STAMP := $(VENV)/.installed-stamp

RUN_DIR ?= runs/quick
PYTEST_ARGS ?=

.PHONY: run test lint bench bench-quick install clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install $(TORCH_PIP_ARGS) '$(TORCH_SPEC)'
	$(BIN)/python -m pip install -e '.[$(EXTRAS)]'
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

clean:
	rm -rf build dist *.egg-info .pytest_cache .ruff_cache
