# The two set-up commands of the README: `make demo` and `make test`. Both install what
# is missing (Debian packages), build Release into build/, then run.
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?=
MULTILIFT := $(BUILD)/multilift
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
	$(MULTILIFT) plot --index results
	@echo "Results of $(words $(SCENARIOS)) scenarios are in $(CURDIR)/results/ (open results/index.html)"

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

bench: build
	$(BUILD)/bench/bench_step --benchmark_min_time=0.5
	$(BUILD)/bench/bench_control --benchmark_min_time=0.5
	$(BUILD)/bench/bench_realism --benchmark_min_time=0.5

format:
	clang-format -i $$(git ls-files '*.cpp' '*.hpp')

clean:
	rm -rf $(BUILD) results
