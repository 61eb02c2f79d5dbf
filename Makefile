# Entry points of the README. The build itself is CMake; this file only chains it.
SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
MAKEFLAGS += --no-builtin-rules
.SUFFIXES:

BUILD ?= build
JOBS ?= $(shell nproc)
DEMO ?= demo-out

.PHONY: all deps build test demo bench docs fuzz clean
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
BENCH_ARGS ?=
bench: build
	$(BUILD)/benchmarks/umbra-bench $(BENCH_ARGS)

# The reference pages' usage sections from the tools' --help (the tool_examples test checks they agree).
docs: build
	./scripts/tool-docs.sh $(BUILD)

# libFuzzer over every parser (tests/fuzz), FUZZ_SECONDS each, in a clang build with ASan and UBSan (build-fuzz);
# FUZZ_MODE=fixed runs a fixed number of inputs from a fixed seed instead (CI).
FUZZ_SECONDS ?= 60
FUZZ_MODE ?= timed
FUZZ_BUILD ?= build-fuzz
fuzz: deps
	CXX=clang++-14 cmake -S . -B $(FUZZ_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DUMBRA_FUZZ=ON
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target fuzz_mesh fuzz_colmap fuzz_json_files fuzz_rpc fuzz_time
	./scripts/fuzz.sh $(FUZZ_BUILD) $(FUZZ_SECONDS) $(FUZZ_MODE)

clean:
	rm -rf $(BUILD) $(DEMO) $(FUZZ_BUILD)
