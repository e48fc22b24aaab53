# tessera — the two commands a new user needs are `make render` and `make test`.
# Both install missing Debian packages first (scripts/install-deps.sh), then build with CMake.

BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
TESSERA := $(BUILD_DIR)/tessera

SANITIZE_DIR ?= build-sanitize

.PHONY: all deps build render test test-sanitize clean animation

all: build

deps:
	@scripts/install-deps.sh

$(BUILD_DIR)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE)

build: deps $(BUILD_DIR)/CMakeCache.txt
	cmake --build $(BUILD_DIR) -j $(JOBS)

render: build
	@mkdir -p out
	$(TESSERA) render scenes/default.json -o out/default.png

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# The whole test suite and a small render of every scene in scenes/, built with AddressSanitizer
# (LeakSanitizer included) and UndefinedBehaviorSanitizer; any finding fails the target.
test-sanitize: deps
	cmake -S . -B $(SANITIZE_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTESSERA_SANITIZE=ON
	cmake --build $(SANITIZE_DIR) -j $(JOBS)
	cd $(SANITIZE_DIR) && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
		ctest --output-on-failure -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
		scripts/render-all-scenes.sh $(SANITIZE_DIR)/tessera

# `make animation`: scenes/animation.json (48 frames at 480 x 270) to out/animation/frame_0001.png, ...
# Frames already on disk are kept, so an interrupted run resumes. Where ffmpeg is installed
# (`scripts/install-deps.sh video`), then out/animation.mp4 and out/animation.gif (the README's).
# ANIMATION_FPS is the scene's animation.fps.
ANIMATION_FPS ?= 24
animation: build
	@mkdir -p out
	$(TESSERA) animate scenes/animation.json -o out/animation
	scripts/encode-animation.sh out/animation $(ANIMATION_FPS) out/animation
# libFuzzer targets (fuzz/, built with clang, ASan and UBSan in their own build folder), each run
# for SECONDS seconds from a seed corpus of the project's scenes and bad inputs; a finding stops
# the target with its input saved under $(FUZZ_DIR)/findings/. docs/reliability.md has the figures.
FUZZ_DIR ?= build-fuzz
SECONDS ?= 60

.PHONY: fuzz
fuzz:
	@scripts/install-deps.sh fuzz
	CC=clang CXX=clang++ cmake -S . -B $(FUZZ_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTESSERA_FUZZ=ON -DBUILD_TESTING=OFF
	cmake --build $(FUZZ_DIR) -j $(JOBS) --target SceneLoaderFuzzer ObjLoaderFuzzer
	scripts/run-fuzzers.sh $(FUZZ_DIR) $(SECONDS)

# Removes build output only (the build tree and rendered images); never a tracked file.
clean:
	rm -rf $(BUILD_DIR) $(SANITIZE_DIR) $(FUZZ_DIR) out

# --- make bench (issue 7) ---------------------------------------------------------------------
# Every benchmark table into docs/bench/: results.md (the machine at the top), a CSV per table and
# gnuplot plots; under 15 minutes on 2 cores. QUICK=1: the same tables with 3 repeats and smaller
# images, in under 2 minutes. The bench set of scripts/install-deps.sh adds gnuplot-nox,
# libbenchmark-dev and libembree-dev; configuring again lets CMake find the last two.
BENCH_OUT ?= docs/bench

.PHONY: bench bench-micro bench-deps

bench-deps:
	@scripts/install-deps.sh bench

bench: bench-deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE)
	cmake --build $(BUILD_DIR) -j $(JOBS) --target tessera
	$(TESSERA) bench all --out $(BENCH_OUT) $(if $(QUICK),--quick)

# Google Benchmark micro benchmarks of each intersection routine and the box test, hit and miss.
bench-micro: bench-deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE)
	cmake --build $(BUILD_DIR) -j $(JOBS) --target tessera_microbench
	$(BUILD_DIR)/tessera_microbench
