# Entry points of the README. The build itself is CMake; this file only chains it.
SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
MAKEFLAGS += --no-builtin-rules
.SUFFIXES:

BUILD ?= build
JOBS ?= $(shell nproc)
DEMO ?= demo-out

.PHONY: all deps build test demo bench error-vs-time docs sanitize-build sanitize sanitize-quick tsan-build tsan tsan-quick-build tsan-quick tsan-run fuzz-build fuzz clean
all: build

# Installs the Debian packages that are missing (as root), or prints the one command that does.
deps:
	@./scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

demo: build
	$(MAKE) -f pipelines/sample.mk BIN=$(BUILD) OUT=$(DEMO)

# Error against run time of the geometric core (JSON lines); BENCH_ARGS='--views V --mesh M' for a real scene.
# Then umbra's ray stages against a minimal Embree + TBB loop on the same scenes (a table);
# SPEED_ARGS='--mesh M --views V' adds a real scene.
BENCH_ARGS ?=
SPEED_ARGS ?=
bench: build
	$(BUILD)/benchmarks/umbra-bench $(BENCH_ARGS)
	$(BUILD)/benchmarks/umbra-bench-speed --table $(SPEED_ARGS)

# Error against run time of the approximate stages: CSVs and one plot in bench-out/ (docs/speed.md).
error-vs-time: build
	$(MAKE) -f pipelines/error-vs-time.mk BIN=$(BUILD) OUT=bench-out

# The reference pages' usage sections from the tools' --help (the tool_examples test checks they agree).
docs: build
	./scripts/tool-docs.sh $(BUILD)

# The test suite under AddressSanitizer and UBSan: a clang build of the libraries, the Catch2 tests and the fuzz
# harnesses (build-sanitize), every unit test run there without the real scenes (those run in `make test`).
SANITIZE_BUILD ?= build-sanitize
FUZZ_HARNESSES := fuzz_mesh fuzz_colmap fuzz_json_files fuzz_rpc fuzz_time fuzz_sensor_files
SANITIZE_CONFIGURE = CXX=clang++-14 cmake -S . -B $(SANITIZE_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DUMBRA_FUZZ=ON \
	  -DUMBRA_PRECOMPILED_HEADERS=ON -DUMBRA_DATA_DIR=$(CURDIR)/$(SANITIZE_BUILD)/no-real-data
sanitize-build: deps
	$(SANITIZE_CONFIGURE)
	cmake --build $(SANITIZE_BUILD) -j $(JOBS) --target umbra_tests $(FUZZ_HARNESSES)
# The harnesses alone (CI's share: the sanitized libraries and six small mains, not the Catch2 tests).
fuzz-build: deps
	$(SANITIZE_CONFIGURE)
	cmake --build $(SANITIZE_BUILD) -j $(JOBS) --target $(FUZZ_HARNESSES)

# Then the ThreadSanitizer run (make tsan, below): `make sanitize` is every sanitizer.
sanitize: sanitize-build
	cd $(SANITIZE_BUILD) && UBSAN_OPTIONS=$(UBSAN_OPTIONS) ctest --output-on-failure -j $(JOBS) -L unit
	$(MAKE) tsan JOBS=$(JOBS)

# CI's share: all but the unit tests tagged [slow] in their files, which take over 40 s each under the sanitizers
# (Ceres and Eigen loops, 25 to 50 times slower there: 1,200 of the suite's 1,390 CPU seconds).
sanitize-quick: sanitize-build
	cd $(SANITIZE_BUILD) && UBSAN_OPTIONS=$(UBSAN_OPTIONS) ctest --output-on-failure -j $(JOBS) -L unit -LE slow

# ThreadSanitizer (build-tsan, clang; tests/tsan/README.md): the libraries, tools and unit tests instrumented for
# data races, umbra's TBB calls over a shim TSan can follow. Runs the unit tests but the slowest (as
# sanitize-quick) and the output-safety suite (tools, relit renders) there; a race fails the run.
TSAN_BUILD ?= build-tsan
TSAN_RUN := TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=$(CURDIR)/tests/tsan/suppressions.txt
tsan-build: deps
	CXX=clang++-14 cmake -S . -B $(TSAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DUMBRA_TSAN=ON \
	  -DUMBRA_PRECOMPILED_HEADERS=ON -DUMBRA_DATA_DIR=$(CURDIR)/$(TSAN_BUILD)/no-real-data
	cmake --build $(TSAN_BUILD) -j $(JOBS)
# CI's share (make tsan-quick): the unit tests and the tools the output-safety suite runs, not the other tools,
# benchmarks and samples (a third less to compile on CI's two cores).
TSAN_QUICK_TARGETS := umbra_tests umbra-import-colmap umbra-import-mesh umbra-itembuf umbra-render umbra-make-sample
tsan-quick-build: deps
	CXX=clang++-14 cmake -S . -B $(TSAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DUMBRA_TSAN=ON \
	  -DUMBRA_PRECOMPILED_HEADERS=ON -DUMBRA_DATA_DIR=$(CURDIR)/$(TSAN_BUILD)/no-real-data
	cmake --build $(TSAN_BUILD) -j $(JOBS) --target $(TSAN_QUICK_TARGETS)
tsan-quick: tsan-quick-build tsan-run
# A forked child of a threaded process is not supported by TSan: the test tagged [fork] (a signal mid-write) is left out.
tsan: tsan-build tsan-run
tsan-run:
	cd $(TSAN_BUILD) && $(TSAN_RUN) ctest --output-on-failure -j $(JOBS) -L unit -LE 'slow|fork'
	cd $(TSAN_BUILD) && $(TSAN_RUN) ctest --output-on-failure -R '^output_safety$$'

# libFuzzer over every parser (tests/fuzz) in the same build, FUZZ_SECONDS each; FUZZ_MODE=fixed runs a fixed
# number of inputs from a fixed seed instead (CI), FUZZ_MODE=runs:N runs N inputs each (runs:1000000).
FUZZ_SECONDS ?= 60
FUZZ_MODE ?= timed
UBSAN_OPTIONS := halt_on_error=1:print_stacktrace=1:suppressions=$(CURDIR)/tests/fuzz/ubsan-suppressions.txt
fuzz: fuzz-build
	./scripts/fuzz.sh $(SANITIZE_BUILD) $(FUZZ_SECONDS) $(FUZZ_MODE)

clean:
	rm -rf $(BUILD) $(DEMO) $(SANITIZE_BUILD) $(TSAN_BUILD)
