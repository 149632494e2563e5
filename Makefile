# SPDX-License-Identifier: GPL-3.0-or-later
# ballmap: `make demo` and `make test` install missing Debian packages, configure,
# build and run; `make bench` runs the model benchmarks on ../shared/data, the stress shapes and the
# 1M-tet bunny.
BUILD ?= build
JOBS ?= $(shell nproc)
DEMO_OUT ?= out/demo

.PHONY: all deps test-deps bench-deps configure build demo test bench bench-stress bench-xl bench-mfem clean

all: build

deps:
	@scripts/deps.sh build

test-deps:
	@scripts/deps.sh test

bench-deps:
	@scripts/deps.sh bench

configure:
	@mkdir -p $(BUILD)
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release > $(BUILD)/configure.log 2>&1 || { cat $(BUILD)/configure.log; exit 1; }

build: deps configure
	@cmake --build $(BUILD) -j $(JOBS)

demo: build
	@scripts/demo.sh $(BUILD)/app/ballmap $(DEMO_OUT)

test: test-deps configure
	@cmake --build $(BUILD) -j $(JOBS)
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 600

bench: build
	@/usr/bin/python3 bench/map_bench.py $(BUILD)/app/ballmap ../shared/data out/bench
	@$(BUILD)/bench/bench_ball_cell
	@$(MAKE) --no-print-directory bench-stress
	@$(MAKE) --no-print-directory bench-xl

# The stress shapes with thin parts at S and L sizes and the tet meshes of STRESS_MODELS (a glob), each
# mapped with every sphere method in STRESS_METHODS, side by side; STRESS_FIT=1 also fits a spline to each.
STRESS_METHODS ?= progressive,conformal
STRESS_MODELS ?= ../shared/data/tets/*_L.mesh
bench-stress: build
	@/usr/bin/python3 bench/stress_bench.py $(BUILD)/app/ballmap out/bench --methods $(STRESS_METHODS) \
		--models '$(STRESS_MODELS)' $(if $(STRESS_FIT),--fit)

# The shared bunny at ~1M tets (TetGen, ../shared/data/make_xl.sh), mapped with the defaults: time, peak
# memory and the verdict into out/bench/xl.md.
bench-xl: build bench-deps
	@/usr/bin/python3 bench/xl_bench.py $(BUILD)/app/ballmap ../shared/data out/bench/xl

# MFEM reads the L models' fits as ballmap fitted them: a build with the MFEM oracle (tests/mfem; a
# serial MFEM install, MFEM_DIR=<prefix>) maps and fits each model of STRESS_MODELS and checks its
# MFEM file against the G+Smo XML, with det J after two uniform refinements in MFEM.
MFEM_DIR ?=
MFEM_BUILD ?= build-mfem
bench-mfem: deps
	@test -n "$(MFEM_DIR)" || { echo "make bench-mfem: give MFEM_DIR=<install prefix of a serial MFEM>"; exit 2; }
	@cmake -S . -B $(MFEM_BUILD) -DCMAKE_BUILD_TYPE=Release -DBALLMAP_MFEM_DIR=$(MFEM_DIR) > /dev/null
	@cmake --build $(MFEM_BUILD) -j $(JOBS) --target ballmap ballmap_mfem_check
	@/usr/bin/python3 bench/mfem_check.py $(MFEM_BUILD)/app/ballmap $(MFEM_BUILD)/tests/mfem/ballmap_mfem_check \
		out/bench/mfem $(STRESS_MODELS)

clean:
	rm -rf $(BUILD) out
