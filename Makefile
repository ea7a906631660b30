# The two commands a new user needs:  make run   and   make test
# Both set the project up first when needed (system packages, .venv, the package).
VENV   := .venv
STAMP  := $(VENV)/.bt-robot-installed
PYTHON := $(VENV)/bin/python
# two workers, one test file each at a time (module fixtures are shared within a file), the
# longest files first (tests/conftest.py's LONGEST_FIRST; xdist's own reorder, by test count,
# would start them last). The timing-bound tests wait for events, not fixed sleeps, so they hold
# under that load. PYTEST_ARGS= (empty) runs the suite serially.
PYTEST_ARGS ?= -n 2 --dist loadfile --no-loadscope-reorder
# what `make lint` checks (run by .ci/run before the tests): ruff on the package, its tests and benchmarks,
# mypy on the package
LINT_PATHS := bt_robot tests bench
TYPE_PATHS := bt_robot

.PHONY: run test lint setup bench clean-venv help
help:
	@echo "make run    set up if needed, then run the robot's long run on embedded defaults"
	@echo "make test   set up if needed, then run the whole test suite (slow and browser tests included)"
	@echo "make lint   ruff on LINT_PATHS, mypy on TYPE_PATHS (the set-up installs both with the test extras)"
	@echo "make bench  run the benchmarks (prints measured figures)"

$(STAMP): pyproject.toml scripts/setup.sh scripts/setup-system.sh scripts/uv-excludes.txt
	bash scripts/setup.sh
	touch $(STAMP)

setup: $(STAMP)

run: $(STAMP)
	$(VENV)/bin/bt-robot run

test: $(STAMP)
	$(PYTHON) -m pytest $(PYTEST_ARGS)

lint: $(STAMP)
	$(PYTHON) -m ruff check $(LINT_PATHS)
	$(PYTHON) -m mypy $(TYPE_PATHS)

bench: $(STAMP)
	BT_ROBOT_EXTRAS=test,bench bash scripts/setup.sh   # the set-up's own path (uv), PyKEEN added
	for b in bench/bench_*.py; do $(PYTHON) $$b || exit 1; done

clean-venv:
	rm -rf $(VENV)
