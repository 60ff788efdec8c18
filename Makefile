# The README's two commands are `make run` and `make test`; both build .venv first.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin

.PHONY: venv run stop test bench clean

$(BIN)/genios: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	@touch $@

venv: $(BIN)/genios

# The main job: the pilot's screen on the GENIoS virtual mooring off Gray's Reef, flown live (a surfacing
# a minute) by the real engine, which keeps flying after the screen is closed (`make stop` stops it).
run: venv
	$(BIN)/genios tui --config config/sim-grays-reef-mooring.yaml

stop: venv
	$(BIN)/genios engine stop --config config/sim-grays-reef-mooring.yaml

test: venv
	$(BIN)/python -m pytest -q

bench: venv
	@for b in tests/benchmarks/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) build *.egg-info
