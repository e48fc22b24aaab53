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
  src/AtomicFile.cpp
  src/Bench.cpp
  src/Camera.cpp
  src/Cone.cpp
  src/Effects.cpp
  src/EffectsBench.cpp
  src/Image.cpp
  src/InputFile.cpp
  src/InterruptWatcher.cpp
  src/Error.cpp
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
  src/Transform.cpp
  src/Triangle.cpp
  src/TriangleSoup.cpp
)
target_include_directories(tessera_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tessera_core
  PUBLIC glm::glm OpenMP::OpenMP_CXX
  PRIVATE nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader PkgConfig::STB)
# GLM: radians everywhere, and no experimental-extension warning for gtx headers.
target_compile_definitions(tessera_core PUBLIC GLM_FORCE_RADIANS GLM_ENABLE_EXPERIMENTAL)

# Intel Embree 3, only for `tessera bench embree` (the yardstick for ray throughput); the bench
# set-up installs it, and tessera builds and works without it.
find_package(embree 3 QUIET)
if(embree_FOUND)
  target_sources(tessera_core PRIVATE src/EmbreeBench.cpp)
  target_link_libraries(tessera_core PRIVATE embree)
  target_compile_definitions(tessera_core PUBLIC TESSERA_HAVE_EMBREE)
  message(STATUS "tessera: Embree ${embree_VERSION} found; tessera bench embree is built")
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

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_executable(tessera_tests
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
    tests/ShadingTest.cpp
    tests/StabilityTest.cpp
  )
  target_link_libraries(tessera_tests PRIVATE tessera_core GTest::gtest GTest::gtest_main
                                              nlohmann_json::nlohmann_json)
  target_compile_definitions(tessera_tests PRIVATE
    TESSERA_BINARY="$<TARGET_FILE:tessera>"
    TESSERA_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  add_dependencies(tessera_tests tessera)
  include(GoogleTest)
  gtest_discover_tests(tessera_tests DISCOVERY_TIMEOUT 60)
endif()
