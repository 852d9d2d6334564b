# scanbound: `make run` and `make test` do all the set-up on a fresh Debian 12 machine.
BUILD      ?= build
BUILD_SAN  ?= build-san
JOBS       ?= $(shell nproc)
CMAKE_GEN  := -G Ninja

.PHONY: all deps deps-test deps-bench deps-fuzz configure build run test test-fast test-san bench fuzz clean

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

# Whole suite, then the same suite with AddressSanitizer + UndefinedBehaviorSanitizer.
test: deps-test build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)
	$(MAKE) test-san

test-fast: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# -O1 -g1 (line tables: stack traces keep file and line) instead of RelWithDebInfo's -O2 -g: a
# sanitized file compiles in about half the CPU time (bench/README.md, "CI time").
SAN_FLAGS ?= -O1 -g1 -DNDEBUG
test-san: deps-test
	cmake -S . -B $(BUILD_SAN) $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSCANBOUND_SANITIZE=ON \
	  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$(SAN_FLAGS)"
	cmake --build $(BUILD_SAN) -j $(JOBS)
	cd $(BUILD_SAN) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -j $(JOBS) -LE nosan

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
	rm -rf $(BUILD) $(BUILD_SAN) $(BUILD_FUZZ)
