# Set-up contract: `make run` and `make test` each create .venv if missing, install, then run.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
RUN_STAMP := $(VENV)/.installed-runtime
B ?=
# Reference data (HWM14 coefficients, check values): ../shared/data when it is beside the checkout, unless
# SHIFTMASS_DATA_DIR is set already (otherwise the per-user cache filled by `shiftmass data install`).
SHARED_DATA := $(abspath ../shared/data)
ifneq ($(wildcard $(SHARED_DATA)/hwm14),)
export SHIFTMASS_DATA_DIR ?= $(SHARED_DATA)
endif

.PHONY: run test bench clean

# `make run` installs the runtime dependencies only; `make test` adds the test extras (pytest, hypothesis,
# sympy, zarr, dask.distributed, psutil). Each stamp records one installation.
$(RUN_STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e .
	touch $(RUN_STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP) $(RUN_STAMP)

# The main job: the tour, then a quick reproduction of the whole paper with its claim-by-claim report.
run: $(RUN_STAMP)
	$(BIN)/shiftmass tour
	$(BIN)/shiftmass reproduce --quick --out reproduction --overwrite
	@echo "The paper, reproduced quickly: open reproduction/report.html (full counts: .venv/bin/shiftmass reproduce)"

test: $(STAMP)
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python benchmarks/run.py $(B)

clean:
	rm -rf $(VENV) build *.egg-info src/*.egg-info
