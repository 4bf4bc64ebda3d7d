# activeseat developer entry points. `make demo` and `make test` do all set-up on a fresh machine.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip
BUILD_DIR := build/py
APT_LIST := tools/apt-packages.txt
STAMP_DEPS := $(VENV)/.deps-stamp

.PHONY: all deps venv build test test-cpp test-py demo bench format lint mutate clean

all: build

# Install the Debian packages named in tools/apt-packages.txt that are missing (needs root or sudo).
deps:
	@bash tools/install-deps.sh $(APT_LIST)

$(STAMP_DEPS): pyproject.toml $(APT_LIST)
	@bash tools/install-deps.sh $(APT_LIST)
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PIP) install -q --upgrade pip
	$(PIP) install -q $$($(PY) tools/build_requires.py)
	@touch $@

venv: $(STAMP_DEPS)

# Editable install; the CMake build tree persists in build/py, so rebuilds are incremental.
build: $(STAMP_DEPS)
	$(PIP) install -q --no-build-isolation -Cbuild-dir=$(BUILD_DIR) -e .[test]

# The pip build compiles only the wheel's targets; the C++ tests are built here, in the same tree.
test-cpp: build
	$(VENV)/bin/cmake --build $(BUILD_DIR) --target activeseat_tests -j2
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j2

test-py: build
	$(PY) -m pytest -q

test: test-cpp test-py

demo: build
	$(VENV)/bin/activeseat reproduce --out out

bench: build
	$(VENV)/bin/cmake --build $(BUILD_DIR) --target activeseat_bench -j2
	$(BUILD_DIR)/activeseat_bench --benchmark_min_time=0.5
	$(PY) bench/bench_sim_vs_scipy.py
	$(PY) bench/bench_synthesis_vs_cvxpy.py
	$(PY) bench/bench_ident_vs_scipy.py
	$(PY) bench/bench_campaign.py

format:
	clang-format -i $$(git ls-files 'cpp/*.hpp' 'cpp/*.cpp' 'python/bindings/*.cpp' 'tests/cpp/*.cpp' 'bench/*.cpp')
	$(VENV)/bin/ruff format python tests bench tools

lint:
	$(VENV)/bin/ruff check python tests bench tools

# Mutation check (issue 19; TESTING.md): each curated bug must make the C++ suite fail.
mutate: build
	python3 tools/mutate.py --markdown

clean:
	rm -rf build out
