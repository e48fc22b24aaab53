cmake_minimum_required(VERSION 3.16)
project(tessera VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O3 and not -Ofast: -Ofast implies -ffast-math, which assumes no NaN or Inf exists and lets the
# compiler reassociate float arithmetic. The robust box test relies on IEEE infinities from 1/0 for
# axis-parallel rays, the NaN guard on samples relies on isfinite, and reassociation would break the
# error bounds that the ray-offset and watertight methods are built on.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

add_compile_options(
  -Wall -Wextra          # the usual set
  -Wpedantic             # stay within ISO C++17
  -Wshadow               # a local that hides a member is a bug in waiting
  -Wnon-virtual-dtor     # class has virtual functions, but its destructor is not virtual
  -Wconversion -Wno-sign-conversion  # catch silent double -> float and float -> int narrowing
)

# -DTESSERA_SANITIZE=ON: AddressSanitizer (with LeakSanitizer) and UndefinedBehaviorSanitizer on
# everything, for `make test-sanitize`. Any finding stops the program with a non-zero exit.
option(TESSERA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(TESSERA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# -DTESSERA_FUZZ=ON (clang only, for `make fuzz`): the libFuzzer targets in fuzz/. Everything is
# instrumented for libFuzzer's coverage and built with AddressSanitizer and UBSan, so that a
# finding stops the fuzzer with the input that caused it.
option(TESSERA_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(TESSERA_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenMP REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_library(tessera_core STATIC
  src/AABB.cpp
  src/AABBoxTree.cpp
  src/Animation.cpp
  src/AnimationRender.cpp
  src/AtomicFile.cpp
  src/Bench.cpp
  src/BenchTables.cpp
  src/Camera.cpp
  src/Cone.cpp
  src/Effects.cpp
  src/EffectsBench.cpp
  src/Image.cpp
  src/InputFile.cpp
  src/InterruptWatcher.cpp
  src/Error.cpp
  src/FrameSet.cpp
  src/Light.cpp
  src/Memory.cpp
  src/Mesh.cpp
  src/MeshGenerator.cpp
  src/ObjLoader.cpp
  src/Material.cpp
  src/Object.cpp
  src/Plane.cpp
  src/Progress.cpp
  src/Ray.cpp
  src/Renderer.cpp
  src/Scene.cpp
  src/SceneLoader.cpp
  src/Sphere.cpp
  src/Stats.cpp
  src/Texture.cpp
  src/TextureFile.cpp
  src/TextureMaps.cpp
  src/Transform.cpp
  src/Triangle.cpp
  src/TriangleSoup.cpp
  src/TraversalProbe.cpp
)
target_include_directories(tessera_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_core
  PUBLIC glm::glm OpenMP::OpenMP_CXX
  PRIVATE nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader PkgConfig::STB)
# GLM: radians everywhere, and no experimental-extension warning for gtx headers.
target_compile_definitions(tessera_core PUBLIC GLM_FORCE_RADIANS GLM_ENABLE_EXPERIMENTAL)

# `tessera bench all` writes the build it measured at the top of docs/bench/results.md.
string(TOUPPER "${CMAKE_BUILD_TYPE}" TESSERA_BUILD_TYPE_UPPER)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${TESSERA_BUILD_TYPE_UPPER}}" TESSERA_CXX_FLAGS_USED)
set_source_files_properties(src/BenchTables.cpp PROPERTIES COMPILE_DEFINITIONS
  "TESSERA_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\";TESSERA_CXX_FLAGS=\"${TESSERA_CXX_FLAGS_USED}\"")

# Intel Embree 3, only for `tessera bench embree` (the yardstick for ray throughput); the bench
# set-up installs it, and tessera builds and works without it.
find_package(embree 3 QUIET)
if(embree_FOUND)
  target_sources(tessera_core PRIVATE src/EmbreeBench.cpp)
  target_link_libraries(tessera_core PRIVATE embree)
  target_compile_definitions(tessera_core PUBLIC TESSERA_HAVE_EMBREE)
  message(STATUS "tessera: Embree ${embree_VERSION} found; tessera bench embree is built")
endif()

# Google Benchmark micro benchmarks of the intersection routines (`make bench-micro`), built only
# when Debian's libbenchmark-dev is found; the bench set-up installs it.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(tessera_microbench bench/MicroBench.cpp)
  target_link_libraries(tessera_microbench PRIVATE tessera_core benchmark::benchmark)
  message(STATUS "tessera: Google Benchmark found; tessera_microbench is built")
endif()

# -DTESSERA_MPI=ON, the default where MPI (Debian's libopenmpi-dev) is found: `mpirun -np K tessera
# animate|render` hands frames or tiles out over the ranks (docs/distributed.md). Without it tessera
# builds and works as before.
find_package(MPI COMPONENTS CXX QUIET)
option(TESSERA_MPI "Distributed rendering over MPI (mpirun -np K tessera animate|render)" ${MPI_CXX_FOUND})
if(TESSERA_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_sources(tessera_core PRIVATE src/Distributed.cpp)
  target_link_libraries(tessera_core PUBLIC MPI::MPI_CXX)
  target_compile_definitions(tessera_core PUBLIC TESSERA_HAVE_MPI)
  message(STATUS "tessera: MPI ${MPI_CXX_VERSION} found; distributed animate and render are built")
endif()

add_executable(tessera src/main.cpp)
target_link_libraries(tessera PRIVATE tessera_core CLI11::CLI11 nlohmann_json::nlohmann_json)

if(TESSERA_FUZZ)
  foreach(fuzzer SceneLoaderFuzzer ObjLoaderFuzzer)
    add_executable(${fuzzer} fuzz/${fuzzer}.cpp)
    target_link_libraries(${fuzzer} PRIVATE tessera_core)
    target_link_options(${fuzzer} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

# The generator of the project's own textures (textures/README.md; `make textures`).
add_executable(tessera_texgen tools/texgen.cpp)
target_link_libraries(tessera_texgen PRIVATE tessera_core)

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_executable(tessera_tests
    tests/AnimationTest.cpp
    tests/BadInputCorpusTest.cpp
    tests/InterruptTest.cpp
    tests/CameraTest.cpp
    tests/CommandLineTest.cpp
    tests/EffectsTest.cpp
    tests/ImageTest.cpp
    tests/InputFileTest.cpp
    tests/MemoryTest.cpp
    tests/MeshTest.cpp
    tests/PrimitiveTest.cpp
    tests/RenderTest.cpp
    tests/BenchTest.cpp
    tests/ShadingTest.cpp
    tests/StabilityTest.cpp
    tests/TextureTest.cpp
  )
  target_link_libraries(tessera_tests PRIVATE tessera_core GTest::gtest GTest::gtest_main
                                              nlohmann_json::nlohmann_json)
  target_compile_definitions(tessera_tests PRIVATE
    TESSERA_BINARY="$<TARGET_FILE:tessera>"
    TESSERA_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  add_dependencies(tessera_tests tessera)
  if(TESSERA_MPI)
    # The MPI tests start `mpirun -np 3` on this machine and compare with a single-process run.
    target_sources(tessera_tests PRIVATE tests/DistributedTest.cpp)
    target_compile_definitions(tessera_tests PRIVATE TESSERA_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
  include(GoogleTest)
  gtest_discover_tests(tessera_tests DISCOVERY_TIMEOUT 60)
endif()
