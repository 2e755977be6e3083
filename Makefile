# dexlift: every target creates and uses .venv itself.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.dexlift-installed
OUT ?= out

.PHONY: install demo test test-all bench lint clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q -e '.[test,dev]'
	touch $(STAMP)

install: $(STAMP)

## The main job: the paths of material 4 and the paper's figures, into $(OUT)/.
demo: $(STAMP)
	$(VENV)/bin/dexlift path --material 4 --method T2 -o $(OUT)/path_T2_material4.json
	$(VENV)/bin/dexlift path --material 4 --method T1 -o $(OUT)/path_T1_material4.json
	$(VENV)/bin/dexlift path --material 4 --method T2 -o $(OUT)/path_T2_material4.csv
	$(VENV)/bin/dexlift figures -o $(OUT)
	@echo "results in $(OUT)/"

## The default suite (2 workers; slow studies excluded).
test: $(STAMP)
	$(PY) -m pytest -q -n 2

## Everything, the slow studies included.
test-all: $(STAMP)
	$(PY) -m pytest -q -n 2 -m ''

bench: $(STAMP)
	$(PY) scripts/bench.py

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/mypy cell planning

clean:
	rm -rf $(OUT) build *.egg-info .pytest_cache .mypy_cache .ruff_cache
