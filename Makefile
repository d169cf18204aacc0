# The project's commands. `make test` and `make demo` work from a fresh clone with only python3.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# Exact versions of every dependency (dev and cluster extras included), from `make lock`.
LOCK := requirements.lock
export MUJOCO_GL ?= egl
export PYOPENGL_PLATFORM ?= egl

.PHONY: venv lock test test-fast demo bench clean

venv: $(STAMP)

# The lock first, then the project itself, editable, built by the lock's setuptools.
$(STAMP): pyproject.toml $(LOCK)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r $(LOCK)
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	@# --no-deps would hide a dependency that pyproject.toml names and the lock lacks.
	@$(BIN)/python -m pip install --dry-run --quiet --no-index --no-build-isolation -e '.[dev,cluster]' \
		|| { echo "make venv: $(LOCK) lacks a dependency of pyproject.toml: run make lock"; exit 1; }
	touch $(STAMP)

# Regenerate the lock from pyproject.toml for Python 3.11+ on Linux, keeping today's versions
# where they still fit; `make lock LOCK_FLAGS=--upgrade` moves everything to the newest.
# It needs only uv (the lock's version), not a venv that the old lock may no longer satisfy.
LOCK_FLAGS ?=
lock:
	test -x $(BIN)/uv || { $(PYTHON) -m venv $(VENV) && \
		$(BIN)/python -m pip install --quiet "$$(grep -o '^uv==[^ ]*' $(LOCK) || echo uv)"; }
	$(BIN)/uv pip compile pyproject.toml --extra dev --extra cluster --universal --quiet \
		$(LOCK_FLAGS) --output-file $(LOCK)

# One line per test file with its dots and the share done so far, then the slowest tests
# (--durations) and why a test was skipped (-rs: the Stable-Baselines3 example without `rl`).
test: venv
	$(BIN)/lint-imports
	$(BIN)/python -m pytest --durations=15 -rs

# The same without the tests marked `slow` (the ones that play many games or time the search):
# a few minutes, for the edit-test loop. CI and `make test` run everything.
test-fast: venv
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -m "not slow" --durations=10 -rs

demo: venv
	@start=$$(date +%s); \
	$(BIN)/pursuit-mj table1 --legal --workers 2 --out results/table1 && \
	$(BIN)/pursuit-mj table1 --legal --evader body_aware --workers 2 \
		--out results/table1-body-aware && \
	$(BIN)/pursuit-mj render --task dribble --angle 1.0 --pursuer self_adaptive --legal \
		--out results/game.mp4 && \
	echo "demo: finished in $$(( $$(date +%s) - start )) s after set-up: results/table1/ (table1.md, games.csv, plots, preferences), results/table1-body-aware/ (the same against the body-aware evader) and results/game.mp4"

bench: venv
	$(BIN)/pursuit-mj bench

clean:
	rm -rf $(VENV) results .pytest_cache
