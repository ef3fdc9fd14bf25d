# Every target creates the virtual environment on first use (Python 3.12 via .python-version / pyenv).
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
export MUJOCO_GL ?= egl
export PYOPENGL_PLATFORM ?= egl

.PHONY: setup demo test test-slow lint format bench clean

$(STAMP): pyproject.toml
	@test -x $(PY) || python -m venv $(VENV) || python3.12 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'
	@touch $(STAMP)

setup: $(STAMP)

## The main job: record -> lerobot-train -> lerobot-eval on unseen goals (2D button grid).
demo: $(STAMP)
	$(PY) -m lerobot_paramskill.demo $(ARGS)

## Fast tests (slow end-to-end runs excluded by pytest's addopts).
test: $(STAMP)
	$(PY) -m pytest -q $(ARGS)

## End-to-end tests behind the `slow` marker.
test-slow: $(STAMP)
	$(PY) -m pytest -q -m slow $(ARGS)

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

format: $(STAMP)
	$(VENV)/bin/ruff check --fix .
	$(VENV)/bin/ruff format .

bench: $(STAMP)
	for b in benchmarks/bench_*.py; do $(PY) $$b || exit 1; done

clean:
	rm -rf $(VENV) outputs .pytest_cache .ruff_cache
