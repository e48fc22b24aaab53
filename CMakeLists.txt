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
# Nor the parts of -ffast-math that change no value, -fno-math-errno and -fno-trapping-math: each
# took instructions off (0.9 % on `make render`'s scene) and neither made the renders faster on the
# clock (docs/performance.md, "The build's flags").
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
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)  # the mesh cache's content hash and checksums

# One library per layer (docs/architecture.md); each links only what it needs, and a layer's
# third-party libraries are PRIVATE so that they do not leak into the layers above.
#   tessera_core: core, geometry, appearance, scene and render: GLM and OpenMP only.
#   tessera_io: scene files, OBJ/MTL, texture and image files (nlohmann/json, tinyobjloader, stb).
#   tessera_bench: the benchmark tables (Embree where it is found).
#   tessera_app: the command line: one unit per command, animation driver, MPI, signals, progress,
#   stats. The `tessera` executable is main.cpp on top of it.
add_library(tessera_core STATIC
  src/core/AABB.cpp
  src/core/Isa.cpp
  src/core/Error.cpp
  src/core/HugePages.cpp
  src/core/Image.cpp
  src/core/Memory.cpp
  src/core/Transform.cpp
  src/geometry/AABBoxTree.cpp
  src/geometry/Cone.cpp
  src/geometry/Mesh.cpp
  src/geometry/MeshGenerator.cpp
  src/geometry/Object.cpp
  src/geometry/Plane.cpp
  src/geometry/Sphere.cpp
  src/geometry/Triangle.cpp
  src/geometry/TriangleBlock.cpp
  src/geometry/TriangleSoup.cpp
  src/geometry/WideKernelAvx2.cpp
  src/geometry/WideKernelAvx512.cpp
  src/geometry/WideKernelSse2.cpp
  src/geometry/WideTree.cpp
  src/appearance/AreaLight.cpp
  src/appearance/Light.cpp
  src/appearance/Material.cpp
  src/appearance/MipMap.cpp
  src/appearance/Texture.cpp
  src/appearance/TextureMaps.cpp
  src/scene/Animation.cpp
  src/scene/Camera.cpp
  src/scene/EffectRequests.cpp
  src/scene/RenderSettings.cpp
  src/scene/Scene.cpp
  src/scene/SceneBuilder.cpp
  src/render/Effects.cpp
  src/render/RayCounters.cpp
  src/render/PixelSampler.cpp
  src/render/SampleSequence.cpp
  src/render/RayCone.cpp
  src/render/RenderMemory.cpp
  src/render/Renderer.cpp
)
target_include_directories(tessera_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# AVX-512F brings FMA, and g++ fuses a product into a sum by default in C++ (-ffp-contract=fast);
# a fused multiply-add rounds once where the scalar code rounds twice, so the AVX-512 kernel would
# give other t bits than the scalar, SSE2 and AVX2 ones (src/geometry/WideKernelAvx512.cpp).
set_source_files_properties(src/geometry/WideKernelAvx512.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_link_libraries(tessera_core PUBLIC glm::glm OpenMP::OpenMP_CXX)
# GLM: radians everywhere, and no experimental-extension warning for gtx headers.
target_compile_definitions(tessera_core PUBLIC GLM_FORCE_RADIANS GLM_ENABLE_EXPERIMENTAL)

add_library(tessera_io STATIC
  src/io/AnimationReader.cpp
  src/io/AtomicFile.cpp
  src/io/BmpHeader.cpp
  src/io/FrameSet.cpp
  src/io/ImageFile.cpp
  src/io/InputFile.cpp
  src/io/MaterialReader.cpp
  src/io/ModelPreview.cpp
  src/io/MeshCache.cpp
  src/io/ObjLoader.cpp
  src/io/ObjectReaders.cpp
  src/io/Parameters.cpp
  src/io/SceneFile.cpp
  src/io/SceneLoader.cpp
  src/io/TextureFile.cpp
  src/io/TextureRequests.cpp
  src/io/Warnings.cpp
)
target_link_libraries(tessera_io
  PUBLIC tessera_core
  PRIVATE nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader PkgConfig::STB PkgConfig::XXHASH)

add_library(tessera_bench STATIC
  src/bench/Bench.cpp
  src/bench/BenchTables.cpp
  src/bench/ClosedMeshes.cpp
  src/bench/EffectsBench.cpp
  src/bench/LoadBench.cpp
  src/bench/TraversalProbe.cpp
)
# tinyobjloader: the yardstick of `bench load`, as Embree is of `bench embree`.
target_link_libraries(tessera_bench PUBLIC tessera_io PRIVATE nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader)

# `tessera bench all` writes the build it measured at the top of docs/bench/results.md.
string(TOUPPER "${CMAKE_BUILD_TYPE}" TESSERA_BUILD_TYPE_UPPER)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${TESSERA_BUILD_TYPE_UPPER}}" TESSERA_CXX_FLAGS_USED)
set_source_files_properties(src/bench/BenchTables.cpp PROPERTIES COMPILE_DEFINITIONS
  "TESSERA_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\";TESSERA_CXX_FLAGS=\"${TESSERA_CXX_FLAGS_USED}\"")

add_library(tessera_app STATIC
  src/app/AnimateCommand.cpp
  src/app/AnimationRender.cpp
  src/app/BenchCommand.cpp
  src/app/Command.cpp
  src/app/Distribution.cpp
  src/app/InfoCommand.cpp
  src/app/InterruptWatcher.cpp
  src/app/Progress.cpp
  src/app/RenderCommand.cpp
  src/app/RenderFlags.cpp
  src/app/RenderRequest.cpp
  src/app/RenderStats.cpp
)
target_link_libraries(tessera_app PUBLIC tessera_io tessera_bench PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json)

add_executable(tessera src/app/main.cpp)
target_link_libraries(tessera PRIVATE tessera_app CLI11::CLI11)

# Intel Embree 3, only for `tessera bench embree` (the yardstick for ray throughput); the bench
# set-up installs it, and tessera builds and works without it: WithoutEmbree.cpp then says so
# (embreeIsBuiltIn), and the command line does not offer `bench embree`.
find_package(embree 3 QUIET)
if(embree_FOUND)
  target_sources(tessera_bench PRIVATE src/bench/EmbreeBench.cpp)
  target_link_libraries(tessera_bench PRIVATE embree)
  target_compile_definitions(tessera_bench PRIVATE TESSERA_HAVE_EMBREE)
  message(STATUS "tessera: Embree ${embree_VERSION} found; tessera bench embree is built")
else()
  target_sources(tessera_bench PRIVATE src/bench/WithoutEmbree.cpp)
endif()

# Google Benchmark micro benchmarks of the intersection routines (`make bench-micro`), built only
# when Debian's libbenchmark-dev is found; the bench set-up installs it.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(tessera_microbench src/bench/MicroBench.cpp)
  target_link_libraries(tessera_microbench PRIVATE tessera_core benchmark::benchmark)
  message(STATUS "tessera: Google Benchmark found; tessera_microbench is built")
endif()

# -DTESSERA_MPI=ON, the default where MPI (Debian's libopenmpi-dev) is found: `mpirun -np K tessera
# animate|render` hands frames or tiles out over the ranks (docs/distributed.md). Without it tessera
# builds and works as before. One unit of the app layer knows MPI: MpiDistribution.cpp, compiled
# instead of WithoutMpi.cpp; both supply joinDistribution (app/Distribution.hpp), so no source
# needs a definition to tell the builds apart.
find_package(MPI COMPONENTS CXX QUIET)
option(TESSERA_MPI "Distributed rendering over MPI (mpirun -np K tessera animate|render)" ${MPI_CXX_FOUND})
if(TESSERA_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_sources(tessera_app PRIVATE src/app/MpiDistribution.cpp)
  target_link_libraries(tessera_app PRIVATE MPI::MPI_CXX)
  message(STATUS "tessera: MPI ${MPI_CXX_VERSION} found; distributed animate and render are built")
else()
  target_sources(tessera_app PRIVATE src/app/WithoutMpi.cpp)
endif()

if(TESSERA_FUZZ)
  foreach(fuzzer SceneLoaderFuzzer ObjLoaderFuzzer)
    add_executable(${fuzzer} fuzz/${fuzzer}.cpp)
    target_link_libraries(${fuzzer} PRIVATE tessera_io)
    target_link_options(${fuzzer} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

# The generator of the project's own textures (textures/README.md; `make textures`).
add_executable(tessera_texgen tools/texgen.cpp)
target_link_libraries(tessera_texgen PRIVATE tessera_io)

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_executable(tessera_tests
    tests/app/AnimationTest.cpp
    tests/app/BadInputCorpusTest.cpp
    tests/app/CommandLineTest.cpp
    tests/app/InterruptTest.cpp
    tests/app/RenderRequestTest.cpp
    tests/appearance/AreaLightTest.cpp
    tests/appearance/MipMapTest.cpp
    tests/appearance/TexelSpanTest.cpp
    tests/appearance/TextureTest.cpp
    tests/bench/BenchTest.cpp
    tests/core/HugePagesTest.cpp
    tests/core/ImageTest.cpp
    tests/core/IsaTest.cpp
    tests/core/MemoryTest.cpp
    tests/core/RayOffsetTest.cpp
    tests/core/TransformTest.cpp
    tests/geometry/KernelTest.cpp
    tests/geometry/AnalyticPacketTest.cpp
    tests/geometry/PacketTest.cpp
    tests/geometry/MeshTest.cpp
    tests/geometry/PrimitiveTest.cpp
    tests/geometry/StabilityTest.cpp
    tests/geometry/TreeBuilderTest.cpp
    tests/geometry/TriangleBlockTest.cpp
    tests/io/AtomicFileTest.cpp
    tests/io/BmpTest.cpp
    tests/io/FrameFileTest.cpp
    tests/io/ImageFileTest.cpp
    tests/io/InputFileTest.cpp
    tests/io/MeshCacheTest.cpp
    tests/io/ModelPreviewTest.cpp
    tests/io/MtlMaterialTest.cpp
    tests/io/ParametersTest.cpp
    tests/io/TextureFileTest.cpp
    tests/io/TextureMapKindsTest.cpp
    tests/io/WarningsTest.cpp
    tests/render/AreaLightingTest.cpp
    tests/render/EffectsTest.cpp
    tests/render/PacketRenderTest.cpp
    tests/render/PixelSamplerTest.cpp
    tests/render/RayConeTest.cpp
    tests/render/RenderTest.cpp
    tests/render/ShadingTest.cpp
    tests/scene/CameraTest.cpp
    tests/scene/SceneBuilderTest.cpp
    tests/scene/SceneTiesTest.cpp
    tests/scene/HitRecordTest.cpp
  )
  target_include_directories(tessera_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_link_libraries(tessera_tests PRIVATE tessera_app tessera_bench GTest::gtest GTest::gtest_main
                                              nlohmann_json::nlohmann_json CLI11::CLI11)
  target_compile_definitions(tessera_tests PRIVATE
    TESSERA_BINARY="$<TARGET_FILE:tessera>"
    TESSERA_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  add_dependencies(tessera_tests tessera)
  if(TESSERA_MPI)
    # The MPI tests start `mpirun -np 3` on this machine and compare with a single-process run.
    target_sources(tessera_tests PRIVATE tests/app/DistributedTest.cpp)
    target_compile_definitions(tessera_tests PRIVATE TESSERA_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
  include(GoogleTest)
  # No test may read or add to the user's mesh cache (io/MeshCache): a test that runs the binary
  # gives it a cache folder of its own (tests/support/TesseraProcess.hpp), and any other finds this
  # one, which cannot be made, and so runs without a cache.
  gtest_discover_tests(tessera_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "XDG_CACHE_HOME=/dev/null/tessera-tests-have-no-cache")

  # The layer rules of docs/architecture.md: which folders each folder's sources may include, and
  # that the core library holds no symbol of MPI, Embree, JSON, CLI11, tinyobjloader or stb.
  add_test(NAME Layers.IncludesFollowTheLayerRules
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check-layers.sh ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME Layers.CoreLibraryKnowsNoOuterLibrary
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check-core-symbols.sh $<TARGET_FILE:tessera_core>)
endif()
