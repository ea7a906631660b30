# The two commands a new user needs:  make run   and   make test
# Both set the project up first when needed (system packages, .venv, the package).
VENV   := .venv
STAMP  := $(VENV)/.bt-robot-installed
PYTHON := $(VENV)/bin/python
PYTEST_ARGS ?=
# what ruff and mypy check (`make lint`, run by .ci/run before the tests): the paths that pass
# today. Widen it here, one path at a time, as each is made to pass.
LINT_PATHS := bt_robot/kge bt_robot/language bt_robot/tree bt_robot/hri bt_robot/reasoner.py bt_robot/belief.py \
              bt_robot/experiments/mistakes.py bt_robot/atomic.py bt_robot/exam.py bt_robot/stats.py bt_robot/stable.py \
              bt_robot/sessions.py bt_robot/config.py bt_robot/experiments/curve.py \
              bt_robot/cli.py bt_robot/errors.py bt_robot/paths.py bt_robot/plotting.py bt_robot/tsv.py \
              bt_robot/commands/__init__.py bt_robot/commands/ask.py bt_robot/commands/experiment.py \
              bt_robot/commands/report.py bt_robot/commands/scene.py bt_robot/commands/train.py \
              bt_robot/commands/view.py bt_robot/kb bt_robot/fleet bt_robot/commands/fleet.py \
              bt_robot/experiments/fleet.py bt_robot/viz bt_robot/live.py bt_robot/world

.PHONY: run test lint setup bench clean-venv help
help:
	@echo "make run    set up if needed, then run the robot's long run on embedded defaults"
	@echo "make test   set up if needed, then run the whole test suite (slow and browser tests included)"
	@echo "make lint   ruff and mypy on LINT_PATHS (the set-up installs both with the test extras)"
	@echo "make bench  run the benchmarks (prints measured figures)"

$(STAMP): pyproject.toml scripts/setup.sh scripts/setup-system.sh
	bash scripts/setup.sh
	touch $(STAMP)

setup: $(STAMP)

run: $(STAMP)
	$(VENV)/bin/bt-robot run

test: $(STAMP)
	$(PYTHON) -m pytest $(PYTEST_ARGS)

lint: $(STAMP)
	$(PYTHON) -m ruff check $(LINT_PATHS)
	$(PYTHON) -m mypy $(LINT_PATHS)

bench: $(STAMP)
	$(PYTHON) -m pip install --quiet -e ".[bench]"
	for b in bench/bench_*.py; do $(PYTHON) $$b || exit 1; done

clean-venv:
	rm -rf $(VENV)
