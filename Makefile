# The two quick-start commands: `make demo` and `make test`. Each sets up .venv first.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test test-fast bench clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

# The main job: one closed-loop grasp of the default scenario, recorded.
demo: $(STAMP)
	$(BIN)/drake-grasp simulate --record out/grasp.html --plots out --json out/result.json
	@echo "demo: open out/grasp.html in a browser (the replay); plots: out/epsilon.png," \
	      "out/joints.png, out/pose_error.png; the result: out/result.json"

# Every test, the slow ones included, on two processes (pytest-xdist: CI has 2 cores).
test: $(STAMP)
	$(BIN)/python -m pytest -n 2

# The edit-test loop: everything but the tests marked slow (whole closed-loop runs, the
# examples' subprocesses, the wheel build), on two processes; about 2 min on 2 cores.
test-fast: $(STAMP)
	$(BIN)/python -m pytest -m "not slow" -n 2

# Every benchmark runs (about an hour on 2 cores; the closed-loop sweep of bench_grasp
# runs one trial per core); the target fails if any of them missed a target.
bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	status=0; \
	for b in bench_cga bench_hand bench_grasp_planning bench_pose bench_kernels bench_segmentation_bias \
	         bench_loop_profile bench_memory bench_sweep bench_grasp; do \
		$(BIN)/python benchmarks/$$b.py || status=1; \
	done; \
	exit $$status

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis
