# Two commands for a newcomer: `make demo` flies the default scenario, `make test` runs everything.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test lint typecheck pytest firmware-test firmware clean bench system-packages

# The C extension is built by the install: a changed source installs (compiles) again.
$(STAMP): pyproject.toml setup.py tactile_hil/tactor/_core.c tactile_hil/logic/flc/_core.c \
		tactile_hil/logic/_envelope.c tactile_hil/logic/_flightdata.c tactile_hil/sim/xplane/_assemble.c \
		tactile_hil/_slots.h
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/tactile-hil run --speed 2

lint: $(STAMP)
	$(VENV)/bin/ruff check tactile_hil tests
	$(VENV)/bin/ruff format --check tactile_hil tests
	$(VENV)/bin/lint-imports

typecheck: $(STAMP)
	$(VENV)/bin/mypy

# The Debian packages of .ci/system-packages (ARM toolchain, QEMU, browser): installs the
# missing ones, or stops with the command to run. Quick when all are there.
system-packages:
	.ci/install-system-packages

pytest: $(STAMP) system-packages
	$(VENV)/bin/pytest -q

firmware-test: system-packages
	$(MAKE) -C firmware test all

# Each step in turn, with its time, so that a slow step shows where the minutes go.
TEST_STEPS := $(STAMP) system-packages lint typecheck firmware-test pytest
test:
	@for step in $(TEST_STEPS); do \
	  start=$$(date +%s); \
	  $(MAKE) --no-print-directory $$step || exit $$?; \
	  echo "make test: $$step took $$(( $$(date +%s) - start )) s"; \
	done

bench: $(STAMP)
	$(VENV)/bin/tactile-hil bench --json

clean:
	rm -rf $(VENV) build *.egg-info tactile_hil/tactor/*.so .pytest_cache .mypy_cache .ruff_cache
	if [ -f firmware/Makefile ]; then $(MAKE) -C firmware clean; fi
