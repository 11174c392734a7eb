# Set-up and test, as README says. Every target creates .venv first if it is missing.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install constraints test test-quick bench demo clean

install: $(STAMP)

$(STAMP): pyproject.toml constraints.txt
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet -c constraints.txt -e '.[dev]'
	touch $(STAMP)

# Pin what the venv holds now (after a deliberate upgrade that the suite passed with): constraints.txt's
# header comments are kept, its versions replaced by pip freeze's (the local +cpu tag dropped).
constraints: $(STAMP)
	{ grep '^#' constraints.txt; $(BIN)/pip freeze --exclude-editable | sed 's/+cpu//'; } > constraints.txt.new
	mv constraints.txt.new constraints.txt

# Two workers, one per core; the tests marked slow start first (tests/conftest.py); the 15 slowest are listed.
test: $(STAMP)
	$(BIN)/python -m pytest -q -n 2 --dist loadgroup --durations=15

# The same without the end-to-end tests marked slow (training to a bound, kills and resumes).
test-quick: $(STAMP)
	$(BIN)/python -m pytest -q -n 2 --dist loadgroup -m "not slow"

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_geometry.py
	$(BIN)/python benchmarks/bench_metrics.py
	$(BIN)/python benchmarks/bench_synth.py
	$(BIN)/python benchmarks/bench_models.py
	$(BIN)/python benchmarks/bench_runtime.py
	$(BIN)/python benchmarks/bench_train.py
	$(BIN)/python benchmarks/bench_baselines.py
	$(BIN)/python benchmarks/bench_flow.py
	$(BIN)/python benchmarks/bench_flow_memory.py

# The main job on a laptop: render the demo streets, train tiny CL-VO and DeepVO (with and without
# the curriculum), run the classical baselines, evaluate on test streets no run trained or
# validated on, and write runs/demo/report.md and report.html (clvo reproduce's demo plan).
demo: $(STAMP)
	$(BIN)/clvo reproduce --plan configs/reproduce/demo.yaml --out runs/demo

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache
