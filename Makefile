# mvltl — the two commands of the README are `make demo` and `make test`.
#
#   make          (= make build) C++ build in build/ (lib, mvplan, mvltl_tests) and the editable
#                 install of the Python package into .venv (module mvltl._core, .venv/bin/mvplan)
#   make setup    Debian packages + .venv + PyPI packages (scripts/setup.sh; idempotent, offline
#                 when nothing changed)
#   make test     setup + build, then ctest and pytest (OMP_NUM_THREADS=1)
#   make demo     the demo's own set-up (MVLTL_SETUP=demo: no OMPL, Catch2, Ray, Spot) and the
#                 Python package only (build/py), then the demo (out/demo/)
#   make clean    remove build/ and out/ (keeps .venv); `make distclean` also removes .venv
#
# Every target runs scripts/setup.sh first; once set up it does no network.

SHELL := /bin/bash
.SHELLFLAGS := -euo pipefail -c
.DEFAULT_GOAL := build
.NOTPARALLEL:
.DELETE_ON_ERROR:
MAKEFLAGS += --no-print-directory

JOBS  ?= 2
VENV  := .venv
PY    := $(VENV)/bin/python
CMAKE := $(VENV)/bin/cmake
CTEST := $(VENV)/bin/ctest
BUILD := build
OUT   := out

export OMP_NUM_THREADS := 1
export CMAKE_BUILD_PARALLEL_LEVEL := $(JOBS)

SETUP_STAMP   := $(VENV)/.deps-stamp
INSTALL_STAMP := $(VENV)/.mvltl-install-stamp
SRC_LIST      := $(BUILD)/.sources

# Everything the compiled part of the package is built from. The list itself is a prerequisite
# (rewritten only when it changes), so adding or deleting a source file also triggers a rebuild.
CPP_SOURCES := $(shell find cpp bindings -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.ipp' \) 2>/dev/null | LC_ALL=C sort)
_ := $(shell mkdir -p $(BUILD) && echo $(CPP_SOURCES) > $(SRC_LIST).new && \
	  (cmp -s $(SRC_LIST).new $(SRC_LIST) || mv $(SRC_LIST).new $(SRC_LIST)); rm -f $(SRC_LIST).new)

# A lost console script or package (pip uninstall, recreated venv) forces a reinstall.
ifeq ($(wildcard $(VENV)/bin/mvplan),)
  _ := $(shell rm -f $(INSTALL_STAMP))
endif

.PHONY: all setup build cpp python test test-cpp test-python demo clean distclean help

all: build

help:
	@sed -n '2,12p' Makefile | sed 's/^# \{0,1\}//'

setup:
	bash scripts/setup.sh

$(SETUP_STAMP): pyproject.toml scripts/setup.sh
	bash scripts/setup.sh

build: setup cpp python

# ---------------------------------------------------------------- C++ (build/)
$(BUILD)/CMakeCache.txt: | $(SETUP_STAMP)
	$(CMAKE) -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

# Always handed to CMake: it knows what is out of date (and re-globs sources itself).
cpp: $(BUILD)/CMakeCache.txt
	$(CMAKE) --build $(BUILD) -j $(JOBS)

# ---------------------------------------------------------------- Python (.venv, build/py)
# Editable install (scikit-build-core, redirect mode): Python files are used from python/mvltl
# directly; what CMake installs (_core*.so, bin/mvplan) lands in .venv/.../site-packages/mvltl
# and is rebuilt here, incrementally in build/py, whenever a C++ source changes.
$(INSTALL_STAMP): $(SETUP_STAMP) $(SRC_LIST) $(CPP_SOURCES) CMakeLists.txt pyproject.toml
	$(PY) -m pip install --no-build-isolation --no-deps --no-index --disable-pip-version-check -e .
	@test -x $(VENV)/bin/mvplan || { echo "error: $(VENV)/bin/mvplan was not installed" >&2; exit 1; }
	touch $@

python: $(INSTALL_STAMP)

# ---------------------------------------------------------------- tests
test: build test-cpp test-python

test-cpp: cpp
	$(CTEST) --test-dir $(BUILD) --output-on-failure --no-tests=error

# pytest's exit code 5 ("no tests collected") is an error, unless tests/python has no test files.
test-python: python
	@if [ -z "$$(find tests/python -name 'test_*.py' -o -name '*_test.py' 2>/dev/null)" ]; then \
	  echo "tests/python: no test files yet; pytest not run"; \
	else \
	  $(PY) -m pytest tests/python -q; \
	fi

# ---------------------------------------------------------------- demo
# The whole pipeline on the built-in example (examples/demo_car.yaml: the paper's phi1 with g2
# sealed): plan, train every segment in parallel, run and evaluate the chained policy, under
# out/demo/. `mvltl formulas` translates and draws the paper's formulas only.
# It builds only what the demo runs: the Python package (its C++ in build/py), not build/'s
# tests and benchmark; set-up in demo mode (scripts/setup.sh) skips what only tests and
# benchmarks use. After a `make test`, both are no-ops.
demo: export MVLTL_SETUP := demo
demo: setup python
	OMP_NUM_THREADS=1 $(PY) -m mvltl demo --out $(OUT)/demo

# ---------------------------------------------------------------- cleaning
clean:
	rm -rf $(BUILD) $(OUT) $(INSTALL_STAMP)

distclean: clean
	rm -rf $(VENV)
