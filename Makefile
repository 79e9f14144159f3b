# Two commands for a fresh machine:
#   make demo   sets up .venv, previews the leaderboard (results/demo/) and compares the MedSwing controllers (results/demo-med/)
#   make test   sets up .venv (with the test extras), lints (ruff check + format check, the import
#               layers: lint-imports) while it compiles every kernel once into numba's cache
#               (exo compile), then runs the test suite on every core
# TORCH selects the PyTorch build the test extras use (stable-baselines3 needs it); on a
# CPU-only machine a CPU wheel is much smaller than the default one.
PYTHON ?= python3
VENV   ?= .venv
TORCH  ?= torch>=2.2,<3

BIN := $(VENV)/bin

.PHONY: demo test lint bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip

$(VENV)/.installed-base: $(BIN)/python pyproject.toml setup.py
	$(BIN)/pip install -q .
	touch $@

$(VENV)/.installed-test: $(BIN)/python pyproject.toml setup.py
	$(BIN)/pip install -q "$(TORCH)"
	$(BIN)/pip install -q ".[test]"
	touch $@ $(VENV)/.installed-base

demo: $(VENV)/.installed-base
	$(BIN)/exo leaderboard --quick --out results/demo --overwrite
	$(BIN)/exo compare --env med-swing --quick --out results/demo-med --overwrite

# `python -m exo_harness.cli compile`, from this directory, compiles these sources (the ones the
# tests import; the `exo` script would compile the installed copy): once, in parallel, instead of
# in every test process and every subprocess a test starts. The lint runs meanwhile (both must
# succeed before the suite starts).
test: $(VENV)/.installed-test
	@$(MAKE) --no-print-directory lint & lint=$$!; \
	$(BIN)/python -m exo_harness.cli compile; compiled=$$?; \
	wait $$lint && test $$compiled -eq 0
	$(BIN)/python -m pytest -n auto --dist worksteal --durations=15

lint: $(VENV)/.installed-test
	$(BIN)/ruff check .
	$(BIN)/lint-imports
	$(BIN)/ruff format --check .

bench: $(VENV)/.installed-test
	$(BIN)/python -m tools.bench env

clean:
	rm -rf $(VENV) build *.egg-info results/demo
