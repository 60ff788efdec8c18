# The README's two commands are `make run` and `make test`; both build .venv first.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin

.PHONY: venv run test bench clean

$(BIN)/genios: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	@touch $@

venv: $(BIN)/genios

# The main job: five simulated days of the GENIoS virtual mooring off Gray's Reef, real engine in the loop.
run: venv
	$(BIN)/genios simulate --config config/sim-grays-reef-mooring.yaml --hours 120

test: venv
	$(BIN)/python -m pytest -q

bench: venv
	@for b in tests/benchmarks/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) build *.egg-info
