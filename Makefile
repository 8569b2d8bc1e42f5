# impactwall: the two quick-start commands and their helpers.
#   make demo   install what is missing, build, run the sample scene, write the results
#   make test   install what is missing, build, run every test
#   make build  Release build, binaries in build/bin/
#   make bench  build and run the benchmarks (figures printed side by side)
#   make asan   build under AddressSanitizer + UndefinedBehaviorSanitizer and run the tests
JOBS ?= 2
BUILD ?= build
ASAN_BUILD ?= build-asan
DEMO_SCENE ?= samples/impact_wall.toml
DEMO_OUT ?= out/impact_wall
CTEST_ARGS ?=

.PHONY: deps build demo test bench asan clean

deps:
	@scripts/install-deps

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j$(JOBS)

demo: build
	$(BUILD)/bin/impactwall design $(DEMO_SCENE) -o $(DEMO_OUT)
	@echo "demo: results in $(DEMO_OUT)/ (results.h5, results.xdmf and results_discs.xdmf for ParaView, summary.json with the design checks, probes.csv)"

test: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS) $(CTEST_ARGS)

bench: build
	$(BUILD)/bin/bench_beam_modes
	$(BUILD)/bin/bench_dem_pile
	$(BUILD)/bin/bench_coupling
	$(BUILD)/bin/bench_fe_threads
	$(BUILD)/bin/bench_ss22

$(ASAN_BUILD)/CMakeCache.txt:
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIW_SANITIZE=ON -DIW_BUILD_BENCH=OFF

asan: deps $(ASAN_BUILD)/CMakeCache.txt
	cmake --build $(ASAN_BUILD) -j$(JOBS)
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/scripts/lsan.supp UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j$(JOBS) $(CTEST_ARGS)

clean:
	rm -rf $(BUILD) $(ASAN_BUILD)
