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

## The main job, for material 4 (the paper's Fig. 15 material): plans T1 and T2 (verified JSON,
## CSV and kinematic replays), simulates methods A-D at $(PRESSURE) kPa in the cell (force
## profiles, table, runs and replays), and the paper's Fig. 4 and Fig. 10, into $(OUT)/.
PRESSURE ?= 150
LINKS ?= 20
demo: $(STAMP)
	$(VENV)/bin/dexlift plan --material 4 --method T1 -o $(OUT)/plan_T1_material4.json --csv $(OUT)/plan_T1_material4.csv --html $(OUT)/plan_T1_material4.html
	$(VENV)/bin/dexlift plan --material 4 --method T2 -o $(OUT)/plan_T2_material4.json --csv $(OUT)/plan_T2_material4.csv --html $(OUT)/plan_T2_material4.html
	$(VENV)/bin/dexlift compare --material 4 --pressure $(PRESSURE) --links $(LINKS) --html -o $(OUT)/compare_material4
	$(VENV)/bin/dexlift path --material 4 --method T2 -o $(OUT)/path_T2_material4.csv
	$(VENV)/bin/dexlift figures -o $(OUT)
	@echo
	@echo "plans (ROS JointTrajectory JSON, CSV, replay): $(OUT)/plan_T1_material4.* $(OUT)/plan_T2_material4.*"
	@echo "force profiles (Fig. 15 style):               $(OUT)/compare_material4/fig15_forces.png"
	@echo "holding margin along the lift:                $(OUT)/compare_material4/holding_margin.png"
	@echo "force table:                                  $(OUT)/compare_material4/forces.csv"
	@echo "runs A-D and their replays:                   $(OUT)/compare_material4/run_method_*.csv, replay_method_*.html"
	@echo "paper figures:                                $(OUT)/fig4_vertical_lift.png $(OUT)/fig10_dexterous_paths.png"
	@echo "the air law's force against gap:              $(OUT)/air_law_force_gap.png"

## The default suite (2 workers; slow studies excluded).
test: $(STAMP)
	$(PY) -m pytest -q -n 2

## Everything, the slow studies included.
test-all: $(STAMP)
	$(PY) -m pytest -q -n 2 -m ''

bench: $(STAMP)
	$(PY) scripts/bench.py

## ruff (with complexity and argument-count rules) and mypy over the package as it is imported,
## dexlift.*: mypy reads it through a link tree (build/typecheck/dexlift -> cell, planning,
## models), since the editable install maps the folders with an import hook mypy cannot follow.
TYPECHECK := build/typecheck
lint: $(STAMP)
	$(VENV)/bin/ruff check .
	mkdir -p $(TYPECHECK)/dexlift
	for d in cell planning models; do ln -sfn ../../../$$d $(TYPECHECK)/dexlift/$$d; done
	MYPYPATH=$(TYPECHECK) $(VENV)/bin/mypy -p dexlift.cell -p dexlift.planning -p dexlift.models

clean:
	rm -rf $(OUT) build *.egg-info .pytest_cache .mypy_cache .ruff_cache
	find cell planning models -path '*/__pycache__/*.nb[ic]' -delete  # numba's cached kernels
