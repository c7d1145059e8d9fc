# The two quick-start commands: `make demo` and `make test`. Each sets up .venv first.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test bench clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/python -m drake_grasp

test: $(STAMP)
	$(BIN)/python -m pytest

# Every benchmark runs; the target fails if any of them missed a target.
bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	status=0; \
	for b in bench_cga bench_hand bench_grasp_planning bench_pose; do \
		$(BIN)/python benchmarks/$$b.py || status=1; \
	done; \
	exit $$status

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis
