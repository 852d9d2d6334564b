# scanbound: `make run` and `make test` do all the set-up on a fresh Debian 12 machine.
BUILD      ?= build
JOBS       ?= $(shell nproc)
CMAKE_GEN  := -G Ninja
# ccache (Debian's, when installed): a clean clone then compiles only the files whose preprocessed text
# the cache on this machine has not seen (CI runs on a clean clone of main). Paths are taken relative to
# the clone, so two clones share entries; with a precompiled header a hit needs the pch sloppiness.
# `make test CCACHE=` builds without it; CCACHE_DISABLE=1 measures a cold build (bench/README.md).
CCACHE     ?= $(shell command -v ccache 2>/dev/null)
ifneq ($(CCACHE),)
CMAKE_GEN  += -DCMAKE_CXX_COMPILER_LAUNCHER=$(CCACHE)
# (and for the builds the consumer tests make: CMake reads the launcher from the environment)
export CMAKE_CXX_COMPILER_LAUNCHER := $(CCACHE)
export CCACHE_BASEDIR := $(CURDIR)
export CCACHE_NOHASHDIR := true
export CCACHE_SLOPPINESS := pch_defines,time_macros,include_file_mtime,include_file_ctime
endif

.PHONY: all deps deps-test deps-bench deps-fuzz configure build run test test-slow test-fast test-san bench fuzz clean

all: build

deps:
	scripts/install-deps.sh build

deps-test:
	scripts/install-deps.sh test

deps-bench:
	scripts/install-deps.sh bench

deps-fuzz:
	scripts/install-deps.sh fuzz

$(BUILD)/build.ninja: CMakeLists.txt
	cmake -S . -B $(BUILD) $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=Release

configure: deps $(BUILD)/build.ninja

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The main job on a built-in example.
run: build
	$(BUILD)/scanbound plan

# The whole suite twice in one ctest run: against the product (Release) and against its sanitized twin
# (ASan + UBSan at -O1 -g1: BUILD/sanitized/scanbound and the *_san libraries; tests named San.*). The
# test files are compiled once and linked to both (tests/CMakeLists.txt; docs/develop.md, "Build setup").
SAN_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
test: deps-test
	cmake -S . -B $(BUILD) $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=Release -DSCANBOUND_SANITIZED_TWIN=ON
	cmake --build $(BUILD) -j $(JOBS)
	cd $(BUILD) && $(SAN_ENV) ctest --output-on-failure -j $(JOBS) -LE slow

# The tests labelled slow (a from-scratch `pip install` of the Python module: minutes), which
# make test leaves out.
test-slow: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) -L slow

# Only the product's tests, or only the twin's, on an existing build.
test-fast: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) -LE "san|slow"

test-san: deps-test
	cmake -S . -B $(BUILD) $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=Release -DSCANBOUND_SANITIZED_TWIN=ON
	cmake --build $(BUILD) -j $(JOBS)
	cd $(BUILD) && $(SAN_ENV) ctest --output-on-failure -j $(JOBS) -L san

# The benchmarks are off in a plain configure (SCANBOUND_BUILD_BENCH); this turns them on.
bench: deps-bench configure
	cmake -S . -B $(BUILD) -DSCANBOUND_BUILD_BENCH=ON
	cmake --build $(BUILD) -j $(JOBS)
	bench/run.sh $(BUILD)

# libFuzzer on every parser for FUZZ_SECONDS each (clang; fuzz/README.md). make test runs a short
# replay of the same targets on their corpus in both builds.
BUILD_FUZZ   ?= build-fuzz
FUZZ_SECONDS ?= 60
fuzz: deps-fuzz
	CXX=clang++ cmake -S . -B $(BUILD_FUZZ) $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSCANBOUND_BUILD_FUZZ=ON \
	  -DSCANBOUND_BUILD_TESTS=OFF -DSCANBOUND_BUILD_CLI=OFF -DSCANBOUND_BUILD_EXAMPLES=OFF -DSCANBOUND_INSTALL=OFF
	cmake --build $(BUILD_FUZZ) -j $(JOBS)
	fuzz/run.sh $(BUILD_FUZZ) $(FUZZ_SECONDS)

clean:
	rm -rf $(BUILD) $(BUILD_FUZZ)
