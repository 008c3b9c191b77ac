# The two set-up commands of the README: `make demo` and `make test`. Both install what
# is missing (Debian packages), build Release into build/, then run.
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?=
MULTILIFT := $(BUILD)/multilift
PYTHON := /usr/bin/python3
SCENARIOS := $(sort $(wildcard scenarios/*.yaml))

# The sanitizer build (docs/hardening.md): clang, ASan + UBSan at -O1, in build-sanitize/.
SANITIZE_BUILD ?= build-sanitize
# A plain scalar C step of the model for bench_versus_plain to hold the integrators
# against (bench/CMakeLists.txt): `make bench PLAIN_STEP=FILE`. Without it the integrators
# run alone.
PLAIN_STEP ?=
FUZZ_SECONDS ?= 60

.PHONY: all deps configure build demo test bench bench-table sanitize sanitize-build fuzz format clean

all: build

deps:
	@scripts/install-deps

$(BUILD)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

configure: $(BUILD)/CMakeCache.txt

build: deps configure
	cmake --build $(BUILD) -j$(JOBS)

demo: build
	@scripts/demo-runs $(MULTILIFT) $(SCENARIOS)
	$(MULTILIFT) sweep sweeps/demo-epsilon-attitude.yaml --restart
	$(MULTILIFT) sweep sweeps/controllers-under-wind.yaml --restart
	$(MULTILIFT) plot --index results
	@echo "Results of $(words $(SCENARIOS)) scenarios and two sweeps are in $(CURDIR)/results/ (open results/index.html)"

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

bench: build
	$(if $(PLAIN_STEP),cmake -S . -B $(BUILD) -DPLAIN_STEP=$(abspath $(PLAIN_STEP)) && \
	  cmake --build $(BUILD) -j$(JOBS))
	$(BUILD)/bench/bench_step --benchmark_min_time=0.5
	$(BUILD)/bench/bench_versus_plain
	$(BUILD)/bench/bench_control --benchmark_min_time=0.5
	$(BUILD)/bench/bench_realism --benchmark_min_time=0.5
	$(BUILD)/bench/bench_sweep --benchmark_min_time=0.5
	$(BUILD)/bench/bench_env --benchmark_min_time=0.5
	$(BUILD)/bench/bench_qp --benchmark_min_time=0.5
	PYTHONPATH=python:$(BUILD)/python $(PYTHON) bench/bench_python.py
	@if $(PYTHON) -c "import distributed" 2>/dev/null; then \
	  PYTHONPATH=python:$(BUILD)/python $(PYTHON) bench/bench_dask.py; \
	else echo "bench_dask skipped: python3-distributed is not installed"; fi
	$(MAKE) --no-print-directory bench-table

# The throughput table of README.md ("Tests and benchmarks"), measured afresh.
bench-table: build
	$(PYTHON) scripts/bench-table --build $(BUILD)

# The C++ suite and the Python tests under AddressSanitizer and UBSan (the tests that
# build a separate project or drive a browser are left to `make test`, and so is the
# check of the docs' numbers: it reruns shipped scenarios and sweeps whose code the
# other tests cover, ten times slower under the sanitizers).
sanitize: sanitize-build
	ctest --test-dir $(SANITIZE_BUILD) --output-on-failure -j$(JOBS) \
	  -E '^(package_consumer|python_packaging|browser_replay|python_doc_numbers)$$'

sanitize-build:
	@scripts/install-deps --sanitize
	cmake -S . -B $(SANITIZE_BUILD) -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Sanitize \
	  -DMULTILIFT_SANITIZE=ON -DMULTILIFT_BUILD_BENCH=OFF
	cmake --build $(SANITIZE_BUILD) -j$(JOBS)

# Each libFuzzer target for FUZZ_SECONDS; a finding fails and is kept in
# $(SANITIZE_BUILD)/fuzz/findings/ (docs/hardening.md says how it becomes a test).
fuzz: sanitize-build
	scripts/fuzz $(SANITIZE_BUILD) $(FUZZ_SECONDS)

format:
	clang-format -i $$(git ls-files '*.cpp' '*.hpp')

clean:
	rm -rf $(BUILD) $(SANITIZE_BUILD) results
