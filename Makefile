# The two set-up commands of the README: `make demo` and `make test`. Both install what
# is missing (Debian packages), build Release into build/, then run.
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?=
MULTILIFT := $(BUILD)/multilift
PYTHON := /usr/bin/python3
SCENARIOS := $(sort $(wildcard scenarios/*.yaml))

.PHONY: all deps configure build demo test bench format clean

all: build

deps:
	@scripts/install-deps

$(BUILD)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

configure: $(BUILD)/CMakeCache.txt

build: deps configure
	cmake --build $(BUILD) -j$(JOBS)

demo: build
	@set -e; for s in $(SCENARIOS); do \
	  echo "== $$s"; \
	  $(MULTILIFT) run $$s; \
	done
	$(MULTILIFT) sweep sweeps/demo-epsilon-attitude.yaml --restart
	$(MULTILIFT) plot --index results
	@echo "Results of $(words $(SCENARIOS)) scenarios and a sweep are in $(CURDIR)/results/ (open results/index.html)"

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

bench: build
	$(BUILD)/bench/bench_step --benchmark_min_time=0.5
	$(BUILD)/bench/bench_control --benchmark_min_time=0.5
	$(BUILD)/bench/bench_realism --benchmark_min_time=0.5
	$(BUILD)/bench/bench_sweep --benchmark_min_time=0.5
	@if $(PYTHON) -c "import distributed" 2>/dev/null; then \
	  PYTHONPATH=python:$(BUILD)/python $(PYTHON) bench/bench_dask.py; \
	else echo "bench_dask skipped: python3-distributed is not installed"; fi

format:
	clang-format -i $$(git ls-files '*.cpp' '*.hpp')

clean:
	rm -rf $(BUILD) results
