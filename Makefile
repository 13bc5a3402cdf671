# Two commands on a fresh machine (see README):
#   make reproduce   set up .venv if missing, build the FMUs, reproduce the paper's Section 6
#   make test        set up .venv if missing, then run ruff and the test suite
#   make test-fast   set up .venv if missing, then the tests that need no FMU, no C
#                    compiler and no minutes (markers fmu, native, slow: pyproject.toml);
#                    builds nothing
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
OUT ?= results

.PHONY: setup reproduce test test-fast lint benchmark fmus clean

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	@sh build_scripts/install_system_deps.sh
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	@touch $@

reproduce: fmus
	$(VENV)/bin/vsa-embody reproduce --out $(OUT)

fmus: setup
	$(VENV)/bin/vsa-embody build-fmus

lint: setup
	$(VENV)/bin/ruff check vsa_embody tests benchmarks fmu_src build_scripts examples
	$(VENV)/bin/lint-imports --no-cache --no-logo

test: lint
	$(PY) -m pytest -q

test-fast: setup
	$(PY) -m pytest -q -m "not fmu and not native and not slow"

benchmark: setup
	for b in benchmarks/*.py; do $(PY) $$b || exit 1; done

clean:
	rm -rf $(VENV) $(OUT) models/native models/native3 models/python models/engine models/ssp \
	  models/.build-cache build .pytest_cache
