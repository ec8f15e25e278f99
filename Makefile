# Thin wrapper: every target installs dependencies, configures and builds before it acts.
#   make run     the main end-to-end job on its built-in default
#   make test    Release build with -Werror + CTest, the browser test of the live page, then the
#                unit tests under ASan + UBSan
#   make bench   benchmarks (figures printed; see docs/performance.md)
#   make format  clang-format every source file
# Switches: BUILD=Debug (default Release), SANITIZE=1 (ASan + UBSan for the main build), JOBS=N,
# NATIVE=1 (-march=native into build/Release-native: faster, but its numbers are this CPU's).

BUILD ?= Release
SANITIZE ?= 0
JOBS ?= $(shell nproc)
NATIVE ?= 0
NATIVE_FLAG := $(if $(filter 1,$(NATIVE)),ON,OFF)
NATIVE_SUFFIX := $(if $(filter 1,$(NATIVE)),-native,)
ifeq ($(SANITIZE),1)
  BUILD_DIR ?= build/$(BUILD)$(NATIVE_SUFFIX)-asan
  SAN_FLAG := ON
else
  BUILD_DIR ?= build/$(BUILD)$(NATIVE_SUFFIX)
  SAN_FLAG := OFF
endif
ASAN_DIR := build/asan-tests
GAIRL := $(BUILD_DIR)/apps/gairl

.PHONY: all deps configure build run test test-fast test-asan test-web bench format clean

all: build

deps:
	@scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD) -DGAIRL_SANITIZE=$(SAN_FLAG) \
	  -DGAIRL_NATIVE=$(NATIVE_FLAG) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

run: build
	@scripts/run.sh $(BUILD_DIR) $(ARGS)

# The command line and the unit tests (the benchmarks are built by `make bench`).
test: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target gairl gairl_all_tests
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)
	@scripts/test-web.sh $(BUILD_DIR)
	@$(MAKE) --no-print-directory test-asan

# The browser end-to-end test of `gairl serve` alone (Debian's chromium + playwright-core).
test-web: build
	@scripts/test-web.sh $(BUILD_DIR)

# The unit tests under AddressSanitizer + UBSan. Tests named *Learns* (long learning-threshold
# runs, already run above) are skipped here: under ASan they would take most of CI's budget.
# Flags -O1 -g1 (build type "Sanitize" adds none of its own; asserts stay on): full -g doubled
# the compile time of the Eigen-heavy files (rl/off_policy.cc: 38 s with -O1 -g, 21 s with
# -O1 -g1), and -g1 keeps the line tables ASan's reports need. It compiles for the same fixed
# -march as the main build (never -march=native: at -O1 GCC 12 reports the AVX-512 intrinsics'
# own `__m512 __Y = __Y;` as uninitialised, a false positive inside Eigen's vectorised exp).
test-asan: deps
	@cmake -S . -B $(ASAN_DIR) -DCMAKE_BUILD_TYPE=Sanitize -DGAIRL_SANITIZE=ON -DGAIRL_APPS=OFF \
	  -DGAIRL_BENCH=OFF -DGAIRL_NATIVE=OFF -DCMAKE_CXX_FLAGS="-O1 -g1" >/dev/null
	@cmake --build $(ASAN_DIR) -j $(JOBS) --target gairl_all_tests
	cd $(ASAN_DIR) && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS) -E 'Learns'

bench: build
	@scripts/bench.sh $(BUILD_DIR)

format:
	@git ls-files '*.cc' '*.h' | xargs clang-format -i
	@echo "format: done"

clean:
	rm -rf build
