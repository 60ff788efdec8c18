# The README's two commands are `make run` and `make test`; both build .venv first.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin

.PHONY: venv run stop test bench clean report-examples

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
	rm -rf $(VENV) build *.egg-info
