# SPDX-License-Identifier: GPL-3.0-or-later
# ballmap: `make demo` and `make test` install missing Debian packages, configure,
# build and run.
BUILD ?= build
JOBS ?= $(shell nproc)
DEMO_OUT ?= out/demo

.PHONY: all deps test-deps configure build demo test clean

all: build

deps:
	@scripts/deps.sh build

test-deps:
	@scripts/deps.sh test

configure:
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release > $(BUILD).configure.log 2>&1 || { cat $(BUILD).configure.log; exit 1; }

build: deps configure
	@cmake --build $(BUILD) -j $(JOBS)

demo: build
	@scripts/demo.sh $(BUILD)/app/ballmap $(DEMO_OUT)

test: test-deps configure
	@cmake --build $(BUILD) -j $(JOBS)
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 600

clean:
	rm -rf $(BUILD) $(BUILD).configure.log out
