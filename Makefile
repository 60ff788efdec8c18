# The README's two commands are `make run` and `make test`; both build .venv first.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin

.PHONY: venv lock run stop test bench clean report-examples

# The exact versions in requirements.lock (pip and setuptools too), then the project itself without
# resolving anything: two clones a month apart test the same stack. `pip check` fails the build when the
# lock no longer satisfies pyproject.toml's bounds (refresh it with `make lock`). uv installs the lock
# (minutes faster than pip on a busy machine: parallel downloads), compiled to bytecode once here: where
# PYTHONDONTWRITEBYTECODE is set (as on CI's machines) every Python process would otherwise compile numpy,
# scipy, xarray and textual from source again, and the suite starts over a hundred.
UV_VERSION := 0.13.15
$(BIN)/genios: pyproject.toml requirements.lock
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet uv==$(UV_VERSION)
	$(BIN)/uv pip install --quiet --compile-bytecode --python $(BIN)/python -r requirements.lock
	$(BIN)/uv pip install --quiet --python $(BIN)/python --no-deps --no-build-isolation -e .
	$(BIN)/pip check
	@touch $@

venv: $(BIN)/genios

# Refresh requirements.lock: the newest versions pyproject.toml allows, resolved in a throwaway venv.
LOCK_VENV := .lock-venv
lock:
	rm -rf $(LOCK_VENV)
	$(PYTHON) -m venv $(LOCK_VENV)
	$(LOCK_VENV)/bin/pip install --quiet --upgrade pip setuptools
	$(LOCK_VENV)/bin/pip install --quiet -e '.[test]'
	@{ echo "# The exact stack \`make venv\` installs (and CI tests). Refresh with \`make lock\`; bounds live in pyproject.toml."; \
	   echo "# Python $$($(LOCK_VENV)/bin/python -c 'import platform; print(platform.python_version())')"; \
	   $(LOCK_VENV)/bin/pip freeze --all --exclude-editable; } > requirements.lock
	rm -rf $(LOCK_VENV)
	@echo "requirements.lock: $$(grep -vc '^#' requirements.lock) packages"

# The main job: the pilot's screen on the GENIoS virtual mooring off Gray's Reef, flown live (a surfacing
# a minute) by the real engine, which keeps flying after the screen is closed (`make stop` stops it).
run: venv
	$(BIN)/genios tui --config config/sim-grays-reef-mooring.yaml

stop: venv
	$(BIN)/genios engine stop --config config/sim-grays-reef-mooring.yaml

# On every core (pytest-xdist); tests that share a mission or a module's engine run on one worker.
# Bytecode caches are written (into the gitignored __pycache__ folders) even where PYTHONDONTWRITEBYTECODE
# is set: each worker and each `genios` subprocess would otherwise compile the project and its tests again.
# The tests' folders go on a RAM disk where the machine has one: the journal fsyncs every commit, as in the
# field, and on a real disk those waits were a quarter of a simulated mission.
# The A* kernels are compiled into numba's cache first, once (engine/gplan/warm.py: 20 s of CPU on a fresh
# clone, a second after), so that no worker or `genios` subprocess compiles them for itself.
TEST_TMPDIR := $(shell [ -d /dev/shm ] && [ -w /dev/shm ] && echo /dev/shm)
test: venv
	$(BIN)/python -m engine.gplan.warm
	PYTHONDONTWRITEBYTECODE= $(if $(TEST_TMPDIR),TMPDIR=$(TEST_TMPDIR)) $(BIN)/python -m pytest -q -n auto --dist loadgroup

bench: venv
	@for b in tests/benchmarks/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

# The README's figures: ten simulated days of the Gray's Reef mooring drawn by `genios report`,
# reduced to 256 colours so the repository stays small.
EXAMPLES := engine/report/examples
report-examples: venv
	@set -e; run=$$(mktemp -d); \
	$(BIN)/genios simulate --config config/sim-grays-reef-mooring.yaml --hours 240 --state-dir $$run/sim >/dev/null; \
	$(BIN)/genios report --config config/sim-grays-reef-mooring.yaml --state-dir $$run/sim --out $$run/report >/dev/null; \
	$(BIN)/python -c "import sys; from PIL import Image; [Image.open(f'{sys.argv[1]}/{n}').convert('RGB').quantize(256).save(f'{sys.argv[2]}/{n}', optimize=True) for n in ('track.png', 'flow.png', 'offsets.png')]" $$run/report $(EXAMPLES); \
	rm -rf $$run; ls -l $(EXAMPLES)/*.png

clean:
	rm -rf $(VENV) $(LOCK_VENV) build *.egg-info
