# The two entry points of the README: `make demo` and `make test`. Both create .venv.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test test-slow lint bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/coassembly check tasks/table.yaml tasks/shelf.yaml tasks/chair.yaml tasks/console.yaml
	$(VENV)/bin/coassembly recipes tasks/table.yaml --distinct
	$(VENV)/bin/coassembly solve tasks/table.yaml --out out/table

test: $(STAMP)
	$(PY) -m pytest -q -m "not slow"

test-slow: $(STAMP)
	$(PY) -m pytest -q -m slow

lint: $(STAMP)
	$(VENV)/bin/ruff check asp cpsat tmp tests benchmarks

# Every figure of BENCHMARKS.md, one script per section (about an hour on 2 cores).
bench: $(STAMP)
	$(PY) benchmarks/bench_recipes.py
	$(PY) benchmarks/bench_strategies.py
	$(PY) benchmarks/bench_ik.py
	$(PY) benchmarks/bench_cpsat.py
	$(PY) benchmarks/bench_workers.py
	$(PY) benchmarks/bench_polish.py
	$(PY) benchmarks/bench_schedule.py --effort 30
	$(PY) benchmarks/bench_schedule.py --skip-table --effort 150 --workers 4
	$(PY) benchmarks/bench_ranking.py --objects table --effort 30
	$(PY) benchmarks/bench_ranking.py --objects shelf --effort 150 --workers 4
	$(PY) benchmarks/bench_ranking.py --objects chair --effort 10 --max-recipes 40
	$(PY) benchmarks/bench_console.py --jobs 2

clean:
	rm -rf $(VENV) build dist *.egg-info
