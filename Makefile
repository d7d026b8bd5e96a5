# The study, composed from the tools (study.md). `make help` lists targets and knobs.
SHELL := bash
.SHELLFLAGS := -euo pipefail -c
.DELETE_ON_ERROR:
.SECONDARY:
MAKEFLAGS += --no-builtin-rules

BUILD   ?= build
JOBS    ?= $(shell nproc)
BIN     := $(BUILD)/bin

.PHONY: help build test deps
help:
	@echo "targets:"
	@echo "  make study      run the study at the default (small) scale into $(OUT)/"
	@echo "  make test       build and run the test suite (ctest)"
	@echo "  make build      configure and build into $(BUILD)/ (installs missing Debian packages)"
	@echo "  make bench      run the benchmarks in tests/bench (installs the peers)"

deps:
	@scripts/deps.sh build

build: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)
