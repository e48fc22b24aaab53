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
# (LeakSanitizer included) and UndefinedBehaviorSanitizer; any finding fails the target. Without MPI:
# Open MPI keeps allocations until exit, in components it has unloaded by then, which LeakSanitizer
# reports as leaks it cannot name (so no suppression can tell them from tessera's).
test-sanitize: deps
	cmake -S . -B $(SANITIZE_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTESSERA_SANITIZE=ON -DTESSERA_MPI=OFF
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

# Removes build output only (the build tree and rendered images); never a tracked file.
clean:
	rm -rf $(BUILD_DIR) $(SANITIZE_DIR) out
