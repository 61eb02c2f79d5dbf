# Entry points of the README. The build itself is CMake; this file only chains it.
SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
MAKEFLAGS += --no-builtin-rules
.SUFFIXES:

BUILD ?= build
JOBS ?= $(shell nproc)
DEMO ?= demo-out

.PHONY: all deps build test demo clean
all: build

deps:
	./scripts/install-deps.sh

build:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

demo: build
	$(MAKE) -f pipelines/sample.mk BIN=$(BUILD) OUT=$(DEMO)

clean:
	rm -rf $(BUILD) $(DEMO)
