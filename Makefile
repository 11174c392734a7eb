# Set-up and test, as README says. Every target creates .venv first if it is missing.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install test bench demo clean

install: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet -e '.[dev]'
	touch $(STAMP)

test: $(STAMP)
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_geometry.py
	$(BIN)/python benchmarks/bench_metrics.py
	$(BIN)/python benchmarks/bench_synth.py
	$(BIN)/python benchmarks/bench_models.py
	$(BIN)/python benchmarks/bench_train.py
	$(BIN)/python benchmarks/bench_baselines.py
	$(BIN)/python benchmarks/bench_flow.py

# The main job on a laptop: render the demo data set, train tiny CL-VO through the curriculum, evaluate.
demo: $(STAMP)
	test -f runs/synth-demo/manifest.json || $(BIN)/clvo synth --preset demo --out runs/synth-demo
	out=runs/clvo_demo_$$(date +%Y%m%d_%H%M%S); \
	$(BIN)/clvo train --config configs/clvo_demo.yaml out=$$out && \
	$(BIN)/clvo eval --checkpoint $$out/checkpoints/best.ckpt --data runs/synth-demo --sequences 06 07 --out $$out/eval

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache
