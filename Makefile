# The two set-up commands of the README, and a few helpers.
#   make demo   installs the dependencies, builds the program into build/, runs `headstart demo`
#   make test   installs the dependencies, builds, runs the whole suite with ctest
JOBS ?= $(shell nproc)
BUILD ?= build
WERROR ?= $(or $(HEADSTART_WERROR),OFF)
CMAKE_FLAGS ?=

FUZZ_SECONDS ?= 20

.PHONY: all deps build demo test bench sanitize fuzz format format-check clean

all: build

deps:
	@bash scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DHEADSTART_WERROR=$(WERROR) $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j $(JOBS)

# The demo needs only the program, not the test suite and benchmarks.
demo: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DHEADSTART_WERROR=$(WERROR) $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j $(JOBS) --target headstart_cli
	./$(BUILD)/headstart demo --out out/demo

# A fresh build folder has no test timings, and CTest would then start the longest tests last
# and end on one busy core: the timings measured here (tests/costs/) seed it, so that they
# start first. CTest keeps its own from then on.
COSTS = Testing/Temporary/CTestCostData.txt

test: build
	@mkdir -p $(BUILD)/Testing/Temporary && [ -f $(BUILD)/$(COSTS) ] || cp tests/costs/release.txt $(BUILD)/$(COSTS)
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: build
	./$(BUILD)/bench/headstart_bench_planner

# The suite under AddressSanitizer and UndefinedBehaviorSanitizer, less some tests the Release
# suite runs: the help of every command and the demo (under ASan their time is the program's
# start-up, and other sanitized tests run the same code), the tests in a browser (Chromium is
# not instrumented), and the bench tests whose subject is processes (MPI ranks, worker
# processes, killed and restarted parents, the parallel LNS over MPI ranks, one of them
# killed: signals and fork, run by the Release suite; the sanitized bench tests keep the
# bench's own code). Numerical property tests run over fewer seeds there (tests/fixtures.hpp). Debug information is line tables only (-g1: reports keep
# file and line; the build is about a quarter faster, measured on src/bench/bench.cpp), and
# ASan records 4 frames of each allocation and does not fill new blocks (measured about 20%
# off the sanitized tests' time; a bad access's own stack stays whole).
SANITIZE_SKIP = Cli\.EveryCommandHasHelp|Cli\.DemoSaysWhereItsPictureIs|Pages\..*InABrowser|Bench\.TwoMpiRanksGiveTheSameRunsAsOneProcess|Bench\.WorkerProcessesGiveTheSameRunsAsOneProcess|Bench\.KilledParentTakesItsWorkersAlong|Bench\.TerminatedParentStopsItsWorkers|Bench\.KilledCommandRestartedEndsWithTheSameRuns|Cli\.AKilledProofStillWritesTheHeadStartsSchedule|Cli\.ATimeLimitEndsEveryMethodWithinItsGrace|ParallelLns\.TwoMpiRanksSearchOneInstance|ParallelLns\.AnMpiRankThatDiesCostsItsNeighbourhoodNotTheRun|ParallelLns\.AnMpiJobEndedByADeadRankLeavesItsBestSchedule|Cli\.TheLargestSiteTheGeneratorMakesIsServedWithinItsBudget

sanitize: deps
	cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DHEADSTART_SANITIZE=ON -DHEADSTART_WERROR=$(WERROR) -DHEADSTART_PYTHON=OFF -DHEADSTART_BUILD_BENCH=OFF
	cmake --build build-asan -j $(JOBS)
	@mkdir -p build-asan/Testing/Temporary && [ -f build-asan/$(COSTS) ] || cp tests/costs/sanitize.txt build-asan/$(COSTS)
	cd build-asan && ASAN_OPTIONS=detect_leaks=1:malloc_context_size=4:max_malloc_fill_size=0 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0 \
	  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ctest --output-on-failure -j $(JOBS) \
	  -E '^($(SANITIZE_SKIP))$$'

# libFuzzer targets (clang 14) over the instance and schedule readers and the timing engine
# against the validator, each for FUZZ_SECONDS from the seed corpus in fuzz/corpus.
fuzz: deps
	cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DCMAKE_CXX_COMPILER=clang++-14 \
	  -DHEADSTART_FUZZ=ON -DHEADSTART_BUILD_TESTS=OFF -DHEADSTART_BUILD_BENCH=OFF -DHEADSTART_WITH_TORCH=OFF -DHEADSTART_PYTHON=OFF
	cmake --build build-fuzz -j $(JOBS) --target fuzz_instance fuzz_schedule fuzz_engine fuzz_runs
	for t in instance schedule engine runs; do \
	  mkdir -p build-fuzz/corpus-$$t && \
	  ./build-fuzz/fuzz/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -seed=1 -timeout=10 -rss_limit_mb=2048 \
	    -print_final_stats=1 build-fuzz/corpus-$$t fuzz/corpus/$$t || exit 1; \
	done

format:
	clang-format -i $$(git ls-files '*.cpp' '*.hpp')

format-check:
	clang-format --dry-run --Werror $$(git ls-files '*.cpp' '*.hpp')

clean:
	rm -rf $(BUILD) build-asan build-fuzz
