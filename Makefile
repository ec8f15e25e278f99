# Thin wrapper: every target installs dependencies, configures and builds before it acts.
#   make run     the main end-to-end job on its built-in default
#   make test    Release build with -Werror + CTest, the browser test of the live page, the
#                unit tests under ASan + UBSan, the fuzz targets for a bounded number of inputs
#                and the server tests under ThreadSanitizer (docs/performance.md: what each costs)
#   make fuzz    the libFuzzer targets of fuzz/ for FUZZ_SECONDS each (default 60)
#   make test-tsan  the server and live-session tests and `gairl run --jobs`'s threads under
#                ThreadSanitizer alone
#   make bench   benchmarks (figures printed; see docs/performance.md; scripts/bench-jobs.sh:
#                `gairl run --jobs 1` vs every core, BENCH_JOBS=0 skips it), then the live benchmark
#                (scripts/bench-live.sh $(LIVE_ARGS): a scripted person in chromium on `gairl serve`,
#                two 10-minute CartPole sessions per seed; BENCH_LIVE=0 skips it)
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
FUZZ_DIR := build/fuzz
TSAN_DIR := build/tsan
FUZZ_RUNS ?= 4000
FUZZ_SECONDS ?= 60
BENCH_LIVE ?= 1
LIVE_ARGS ?=
GAIRL := $(BUILD_DIR)/apps/gairl
# New build trees are configured for Ninja (Debian's ninja-build): it compiles a target's sources
# while the libraries the target links are still being compiled, where CMake's Makefiles finish
# each library before the next layer starts and leave one core idle behind a single unity batch
# (docs/performance.md, "Where CI's time goes"). A tree already configured keeps its generator;
# CMAKE_GENERATOR=... in the environment picks another for new trees.
export CMAKE_GENERATOR ?= Ninja
# `make test` and its steps print "ci-stage NAME SECONDS" (the Unix time) as each step begins;
# scripts/ci-times.sh turns such a log into the table of docs/performance.md.
STAGE = @echo "ci-stage $(1) $$(date +%s.%N)"
CONFIGURE_MAIN = cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD) -DGAIRL_SANITIZE=$(SAN_FLAG) \
  -DGAIRL_NATIVE=$(NATIVE_FLAG) >/dev/null

.PHONY: all deps configure build run test test-fast test-asan test-web test-fuzz test-tsan \
  fuzz fuzz-build bench format clean

all: build

# `make run` installs only the packages configuring and building need (scripts/install-deps.sh
# build); every other target all of them.
DEPS_SET ?= all
run: DEPS_SET = build
deps:
	@scripts/install-deps.sh $(DEPS_SET)

configure: deps
	@$(CONFIGURE_MAIN)

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

# Only the command line: no test binary, no benchmark.
run: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target gairl
	@scripts/run.sh $(BUILD_DIR) $(ARGS)

# The command line and the unit tests (the benchmarks are built by `make bench`). CTest starts
# the tests labelled `learns` first (their COST, tests/CMakeLists.txt) and prints each label's
# time (one label per layer).
test:
	$(call STAGE,deps)
	@scripts/install-deps.sh
	$(call STAGE,configure)
	@$(CONFIGURE_MAIN)
	$(call STAGE,build)
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target gairl gairl_all_tests
	$(call STAGE,ctest)
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)
	$(call STAGE,web-beside-asan)
	@echo "test: the browser tests run beside the ASan build (log: $(BUILD_DIR)/web-test.log)"
	@scripts/test-web.sh $(BUILD_DIR) > $(BUILD_DIR)/web-test.log 2>&1 & web=$$!; \
	  $(MAKE) --no-print-directory test-asan ASAN_NICE="nice -n 10"; asan=$$?; \
	  wait $$web; webrc=$$?; echo "ci-stage web-log $$(date +%s.%N)"; cat $(BUILD_DIR)/web-test.log; \
	  [ $$webrc = 0 ] || echo "test: the browser tests failed (exit $$webrc)" >&2; \
	  [ $$asan = 0 ] && [ $$webrc = 0 ]
	@$(MAKE) --no-print-directory test-fuzz
	@$(MAKE) --no-print-directory test-tsan
	$(call STAGE,end)

# The browser end-to-end test of `gairl serve` alone (Debian's chromium + playwright-core).
test-web: build
	@scripts/test-web.sh $(BUILD_DIR)

# The unit tests under AddressSanitizer + UBSan. Tests named *Learns* (long learning-threshold
# runs, already run above; CTest labels <layer>-learns) are skipped here: under ASan they would
# take most of CI's budget.
# Flags -O1 -g1 (build type "Sanitize" adds none of its own; asserts stay on): full -g doubled
# the compile time of the Eigen-heavy files (rl/off_policy.cc: 38 s with -O1 -g, 21 s with
# -O1 -g1), and -g1 keeps the line tables ASan's reports need. It compiles for the same fixed
# -march as the main build (never -march=native: at -O1 GCC 12 reports the AVX-512 intrinsics'
# own `__m512 __Y = __Y;` as uninitialised, a false positive inside Eigen's vectorised exp).
# The nn layer's compute is compiled without ASan's instrumentation here (UBSan and Eigen's bounds
# asserts stay; safetensors.cc keeps ASan): Eigen's matrix-product kernel, checked at every load,
# made the pipeline tests ~7x slower than they need be (src/gairl/CMakeLists.txt,
# docs/performance.md). ASAN_NN=1 instruments it too.
# Left out here besides the learns tests; it still runs in the Release CTest with the same
# assertions, and what it executes runs under ASan in the tests named:
#  - Discriminator.EntropyBonusKeepsLogitsSmaller: 2 x 300 updates of one discriminator on fixed
#    data, compared; the update has no branch on entropy_coef and runs (default 1e-3) in every
#    Discriminator and Gail test.
ASAN_SKIP := ^Discriminator\.EntropyBonusKeepsLogitsSmaller$$
ASAN_NN ?= 0
# `make test` runs the browser tests (mostly waiting on their sessions' clocks) beside the ASan
# build and lowers the build's priority, so that the pages' timing is the browser's, not the build's.
ASAN_NICE ?=
test-asan: deps
	$(call STAGE,asan-configure)
	@cmake -S . -B $(ASAN_DIR) -DCMAKE_BUILD_TYPE=Sanitize -DGAIRL_SANITIZE=ON -DGAIRL_APPS=OFF \
	  -DGAIRL_BENCH=OFF -DGAIRL_NATIVE=OFF -DCMAKE_CXX_FLAGS="-O1 -g1" \
	  -DGAIRL_ASAN_NN=$(if $(filter 1,$(ASAN_NN)),ON,OFF) >/dev/null
	$(call STAGE,asan-build)
	@$(ASAN_NICE) cmake --build $(ASAN_DIR) -j $(JOBS) --target gairl_all_tests
	$(call STAGE,asan-ctest)
	cd $(ASAN_DIR) && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS) -LE learns -E '$(ASAN_SKIP)'

# The libFuzzer targets (fuzz/CMakeLists.txt, a project of its own built by Debian's clang 14 with
# ASan + UBSan; only the library sources they call, in unity batches, -O1 -g1). `make test` runs
# each on its seed corpus fuzz/corpus/<target>/ for FUZZ_RUNS inputs (seed 1, so the run is the
# same every time); `make fuzz` for FUZZ_SECONDS each, keeping what it finds in build/fuzz/corpus/.
fuzz-build: deps
	$(call STAGE,fuzz-configure)
	@CC=clang-14 CXX=clang++-14 cmake -S fuzz -B $(FUZZ_DIR) >/dev/null
	$(call STAGE,fuzz-build)
	@cmake --build $(FUZZ_DIR) -j $(JOBS)

test-fuzz: fuzz-build
	$(call STAGE,fuzz-run)
	@scripts/fuzz.sh $(FUZZ_DIR) runs $(FUZZ_RUNS)

fuzz: fuzz-build
	@scripts/fuzz.sh $(FUZZ_DIR) seconds $(FUZZ_SECONDS)

# The server tests (HTTP threads, SSE watchers, the run thread, the feedback log; the session-paced
# learner/display/press hand-over, LiveDisplayHandOver.* and ServeSession.*) and the pipeline's
# agent threads (`gairl run --jobs`: the GairlJobs tests, tiny runs on 2 and 3 threads) under
# ThreadSanitizer. Only the layers whose objects those threads share (feedback, pipeline, server)
# and the tests are compiled, with -fsanitize=thread -O1 -g1; the other layers' libraries are linked from
# the Release build (GAIRL_REUSE_LAYERS, CMakeLists.txt): compiling them again would cost minutes,
# and each thread runs their code on objects of its own (TSan does not see inside them: a shared
# object there, e.g. one discriminator's scratch, is caught by GairlJobs' bit-for-bit checks
# instead). Halts at the first report. Asio's "fenced blocks"
# (a std::atomic_thread_fence around each handler call) are turned off: GCC refuses the fence under
# -fsanitize=thread (-Werror=tsan) and TSan would not model it anyway; the hand-off they guard is
# already ordered by the scheduler's mutex, which TSan does see.
TSAN_REUSED := core;nn;envs;rl;imitation;experiment
# Left out of the TSan run: ServeSession.WaitStart* checks when a session starts (one lockstep run
# after the start control, no thread of its own): 8 s in Release, 138 s under TSan; Release and
# ASan run it.
TSAN_SKIP := ServeSession.WaitStart*
# The server tests run as JOBS shards at once (scripts/gtest-shards.sh; one process took 60 s of
# the run's 67 s), except those that time a press under load, which run alone afterwards: a
# second TSan process beside them made the 300-tricklers test miss its 1 s on the loaded machine.
TSAN_ALONE := HttpHardeningTest.*
TSAN_FROM := build/$(BUILD)
test-tsan: deps
	$(call STAGE,tsan-release)
	@cmake -S . -B $(TSAN_FROM) -DCMAKE_BUILD_TYPE=$(BUILD) -DGAIRL_SANITIZE=OFF >/dev/null
	@cmake --build $(TSAN_FROM) -j $(JOBS) --target gairl_experiment
	$(call STAGE,tsan-configure)
	@cmake -S . -B $(TSAN_DIR) -DCMAKE_BUILD_TYPE=Sanitize -DGAIRL_APPS=OFF -DGAIRL_BENCH=OFF \
	  -DCMAKE_CXX_FLAGS="-O1 -g1 -fsanitize=thread -DBOOST_ASIO_DISABLE_FENCED_BLOCK" -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread \
	  -DGAIRL_REUSE_DIR=$(abspath $(TSAN_FROM)) -DGAIRL_REUSE_LAYERS="$(TSAN_REUSED)" >/dev/null
	$(call STAGE,tsan-build)
	@cmake --build $(TSAN_DIR) -j $(JOBS) --target gairl_server_tests gairl_pipeline_tests
	$(call STAGE,tsan-run)
	TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" scripts/gtest-shards.sh $(JOBS) \
	  $(TSAN_DIR)/server-shards $(TSAN_DIR)/tests/gairl_server_tests \
	  --gtest_filter='-*Learns*:$(TSAN_SKIP):$(TSAN_ALONE)'
	TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" \
	  $(TSAN_DIR)/tests/gairl_server_tests --gtest_filter='$(TSAN_ALONE)'
	TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" \
	  $(TSAN_DIR)/tests/gairl_pipeline_tests --gtest_filter='AgentJobs.*:GairlJobs.*'

bench: build
	@scripts/bench.sh $(BUILD_DIR)
	@if [ "$(BENCH_LIVE)" = 1 ]; then scripts/bench-live.sh $(BUILD_DIR) $(LIVE_ARGS); fi

format:
	@git ls-files '*.cc' '*.h' | xargs clang-format -i
	@echo "format: done"

clean:
	rm -rf build
