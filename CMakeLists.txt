cmake_minimum_required(VERSION 3.22)
project(pmlab LANGUAGES CXX)

# Defaults and options, in one place.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
option(PMLAB_WERROR "Treat warnings as errors" OFF)
option(PMLAB_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PMLAB_TESTS "Build the test suite" ON)
option(PMLAB_FUZZ "Build the libFuzzer harnesses in tests/fuzz/ (clang only; tests/run --fuzz)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

add_compile_options(-Wall -Wextra)
if(PMLAB_WERROR)
  add_compile_options(-Werror)
endif()
if(PMLAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(PMLAB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PMLAB_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  if(PMLAB_SANITIZE)
    message(FATAL_ERROR "PMLAB_FUZZ brings its own sanitizers: leave PMLAB_SANITIZE off")
  endif()
  # Every layer instrumented for the fuzzer's coverage and sanitized; the
  # harnesses (tests/fuzz/CMakeLists.txt) link libFuzzer's main. -DNDEBUG, and
  # -fno-sanitize=unreachable where toml++'s headers are compiled: toml++
  # 3.3.0's is_non_ascii_horizontal_whitespace reaches its TOML_UNREACHABLE
  # (an assertion in debug builds) on some characters (U+FE7F), which
  # Debian's shared build, the one pmlab's TOML readers call (its CMake
  # config sets TOML_HEADER_ONLY=0), rejects cleanly as a parse error.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -O1 -g -DNDEBUG)
  set(PMLAB_TOML_SOURCES src/scene/scene_file.cpp src/study/sweep_config.cpp)
  set_source_files_properties(${PMLAB_TOML_SOURCES} PROPERTIES COMPILE_OPTIONS -fno-sanitize=unreachable)
  add_link_options(-fsanitize=address,undefined)
endif()

# Dependencies: Debian 12 packages only (see tests/install-deps).
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(nanoflann REQUIRED)  # no version: Debian's 1.4.3 config says 1.4.2
find_package(flann CONFIG REQUIRED)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
find_package(ANN 1.1.2 REQUIRED)  # cmake/FindANN.cmake: Debian's libann-dev ships no config
# CGAL's spatial searching is header-only. Its CMake config (CGAL::CGAL) is not
# used: it links GMP, GMPXX and MPFR and adds -frounding-math to every source
# of the target linking it (all of indexes/), none of which a Kd_tree over
# float coordinates needs. Its headers and Boost's are all it takes.
find_path(CGAL_INCLUDE_DIR CGAL/Kd_tree.h REQUIRED)
find_package(Boost 1.74 REQUIRED)
add_library(pmlab_cgal_headers INTERFACE)
target_include_directories(pmlab_cgal_headers SYSTEM INTERFACE ${CGAL_INCLUDE_DIR})
target_link_libraries(pmlab_cgal_headers INTERFACE Boost::headers)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)  # FLANN's headers call LZ4
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)     # stb_image_write, implemented in libstb
pkg_check_modules(HWLOC REQUIRED IMPORTED_TARGET hwloc) # cache topology (src/study/cpu_caches.h)

# The layers, lowest first, each a static library over the folder of its name
# that links only the layers below it (tests/check-layers keeps the includes
# in the same order): base -> indexes -> scene -> photon -> accuracy -> study
# -> cli. Sources are globbed: one concept per file, so adding a file adds a
# concept. Includes name their layer from src/ or the top ("base/vec3.h",
# "indexes/index.h").
function(pmlab_layer name)
  cmake_parse_arguments(PARSE_ARGV 1 L "" "" "SOURCES;PUBLIC;PRIVATE")
  add_library(${name} STATIC ${L_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${L_PUBLIC} PRIVATE ${L_PRIVATE})
endfunction()

# base: vectors, RGB, RNG streams, hashing, errors, spec strings, CSV, atomic
# files, progress, union-find, Morton order, memory budget, aligned storage.
# The Embree device is its own target, linked by the Embree users only.
file(GLOB PMLAB_BASE_SOURCES CONFIGURE_DEPENDS src/base/*.cpp)
list(FILTER PMLAB_BASE_SOURCES EXCLUDE REGEX "/(embree_device|mpi_comm)\\.cpp$")
pmlab_layer(pmlab_base SOURCES ${PMLAB_BASE_SOURCES} PUBLIC TBB::tbb ${CMAKE_DL_LIBS}
  PRIVATE PkgConfig::STB)
pmlab_layer(pmlab_embree_device SOURCES src/base/embree_device.cpp PUBLIC embree)

# MPI (base/comm.h): a module next to pmlab that init_world loads only when an
# MPI launcher started the process, so that a plain pmlab neither links
# libmpi nor pays for MPI_Init.
set(MPI_CXX_SKIP_MPICXX ON)  # the C API only: no libmpi_cxx
find_package(MPI REQUIRED COMPONENTS CXX)
add_library(pmlab-mpi MODULE src/base/mpi_comm.cpp)
target_include_directories(pmlab-mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(pmlab-mpi PRIVATE MPI::MPI_CXX)
set_target_properties(pmlab-mpi PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
if(NOT PMLAB_SANITIZE AND NOT PMLAB_FUZZ)
  target_link_options(pmlab-mpi PRIVATE -Wl,--no-undefined)
endif()

# indexes: the index interface, the registry and one back end per file.
file(GLOB PMLAB_INDEX_SOURCES CONFIGURE_DEPENDS indexes/*.cpp)
set(PMLAB_INDEX_LIBRARIES nanoflann::nanoflann flann::flann_cpp_s PkgConfig::LZ4 ANN::ANN
  pmlab_cgal_headers)
# The bucketkd kernels, one per SIMD level, chosen at run time
# (base/simd_level.h): the rest of the build stays x86-64 baseline. No FMA
# contraction, so that every level computes the same distances.
set_source_files_properties(indexes/bucketkd_scalar.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
set_source_files_properties(indexes/bucketkd_avx2.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=off")
set_source_files_properties(indexes/bucketkd_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mavx512vl;-mavx2;-mfma;-ffp-contract=off")
pmlab_layer(pmlab_indexes SOURCES ${PMLAB_INDEX_SOURCES} PUBLIC pmlab_base ${CMAKE_DL_LIBS}
  PRIVATE pmlab_embree_device ${PMLAB_INDEX_LIBRARIES})

# The cache study's kernel, run under valgrind's cachegrind
# (src/study/cachegrind.h): linked from base and an x86-64-v3 build of every
# back end but embree (close to what a modern build emits, without the
# AVX-512 valgrind cannot decode; Embree dispatches AVX-512 at run time).
set(PMLAB_INDEX_V3_SOURCES ${PMLAB_INDEX_SOURCES})
list(FILTER PMLAB_INDEX_V3_SOURCES EXCLUDE REGEX "/embree\\.cpp$")
set(PMLAB_KERNEL_BASE pmlab_base)
if(PMLAB_SANITIZE)
  # Valgrind cannot run a sanitized program: the kernel's base is built again
  # without the sanitizers (its sources are sanitized where the tests run them).
  pmlab_layer(pmlab_base_unsanitized SOURCES ${PMLAB_BASE_SOURCES} PUBLIC TBB::tbb
    PRIVATE PkgConfig::STB)
  target_compile_options(pmlab_base_unsanitized PRIVATE -fno-sanitize=all)
  set(PMLAB_KERNEL_BASE pmlab_base_unsanitized)
endif()
pmlab_layer(pmlab_indexes_v3 SOURCES ${PMLAB_INDEX_V3_SOURCES} PUBLIC ${PMLAB_KERNEL_BASE}
  ${CMAKE_DL_LIBS} PRIVATE ${PMLAB_INDEX_LIBRARIES})
target_compile_definitions(pmlab_indexes_v3 PRIVATE PMLAB_NO_EMBREE)
target_compile_options(pmlab_indexes_v3 PRIVATE -march=x86-64-v3)

# Index plugins (indexes/plugin_abi.h, loaded by indexes/plugin.cpp) are built
# as a user builds one: a MODULE against the headers alone, linking nothing of
# pmlab (--no-undefined shows it; sanitized builds leave their runtime to the
# executable), into the build directory's top (or `DIR`), never into pmlab.
function(pmlab_plugin target source)
  cmake_parse_arguments(PARSE_ARGV 2 P "" "DIR" "")
  if(NOT P_DIR)
    set(P_DIR ${CMAKE_BINARY_DIR})
  endif()
  add_library(${target} MODULE ${source})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${target}
                        LIBRARY_OUTPUT_DIRECTORY ${P_DIR})
  if(NOT PMLAB_SANITIZE AND NOT PMLAB_FUZZ)
    target_link_options(${target} PRIVATE -Wl,--no-undefined)
  endif()
endfunction()
pmlab_plugin(pmlab-plugin-example indexes/plugins/brute_soa.cpp)

# scene: polygons, meshes, loaders, built-in scenes, cameras, the Embree BVH.
file(GLOB PMLAB_SCENE_SOURCES CONFIGURE_DEPENDS src/scene/*.cpp)
pmlab_layer(pmlab_scene SOURCES ${PMLAB_SCENE_SOURCES} PUBLIC pmlab_base pmlab_embree_device
  PRIVATE tomlplusplus::tomlplusplus)

# photon: tracing, partition, photon map sets, irradiance, precompute, render,
# and the pipeline that assembles them.
file(GLOB PMLAB_PHOTON_SOURCES CONFIGURE_DEPENDS src/photon/*.cpp)
pmlab_layer(pmlab_photon SOURCES ${PMLAB_PHOTON_SOURCES} PUBLIC pmlab_scene pmlab_indexes)

# accuracy: the path-traced reference and its cache, sample sets, metrics,
# and the files they read and write.
file(GLOB PMLAB_ACCURACY_SOURCES CONFIGURE_DEPENDS src/accuracy/*.cpp)
pmlab_layer(pmlab_accuracy SOURCES ${PMLAB_ACCURACY_SOURCES} PUBLIC pmlab_photon)

# study: the sweep engine and its kinds (src/study/kinds/, one file each),
# the environment columns, cache topology (from hwloc), cachegrind.
file(GLOB PMLAB_STUDY_SOURCES CONFIGURE_DEPENDS src/study/*.cpp src/study/kinds/*.cpp)
pmlab_layer(pmlab_study SOURCES ${PMLAB_STUDY_SOURCES} PUBLIC pmlab_accuracy
  PRIVATE tomlplusplus::tomlplusplus PkgConfig::HWLOC)

# The build's own description, for the environment columns of sweep rows
# (src/study/environment.h), fixed at configure time.
string(TOUPPER "${CMAKE_BUILD_TYPE}" PMLAB_BUILD_TYPE_UPPER)
set(PMLAB_FLAGS_STRING "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${PMLAB_BUILD_TYPE_UPPER}}")
find_package(Git QUIET)
set(PMLAB_GIT_REVISION "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
                  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                  OUTPUT_VARIABLE PMLAB_GIT_HEAD OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE PMLAB_GIT_RC ERROR_QUIET)
  if(PMLAB_GIT_RC EQUAL 0)
    set(PMLAB_GIT_REVISION "${PMLAB_GIT_HEAD}")
    execute_process(COMMAND ${GIT_EXECUTABLE} status --porcelain --untracked-files=no
                    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                    OUTPUT_VARIABLE PMLAB_GIT_STATUS OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(NOT PMLAB_GIT_STATUS STREQUAL "")
      set(PMLAB_GIT_REVISION "${PMLAB_GIT_REVISION}-dirty")
    endif()
  endif()
endif()
set_source_files_properties(src/study/environment.cpp PROPERTIES COMPILE_DEFINITIONS
  "PMLAB_COMPILER=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}\";PMLAB_FLAGS=\"${PMLAB_FLAGS_STRING}\";PMLAB_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\";PMLAB_GIT_REVISION=\"${PMLAB_GIT_REVISION}\"")

file(GLOB PMLAB_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(pmlab ${PMLAB_CLI_SOURCES})
target_link_libraries(pmlab PRIVATE pmlab_study CLI11::CLI11 tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
add_dependencies(pmlab pmlab-mpi)

find_package(benchmark REQUIRED)
add_executable(pmlab-bench experiments/index_bench.cpp experiments/index_bench_ratios.cpp)
target_link_libraries(pmlab-bench PRIVATE pmlab_study benchmark::benchmark ANN::ANN pmlab_cgal_headers)  # Stock*: the libraries called directly
add_executable(pmlab-trace-bench experiments/trace_bench.cpp)
target_link_libraries(pmlab-trace-bench PRIVATE pmlab_photon benchmark::benchmark)
add_executable(pmlab-pipeline-bench experiments/pipeline_bench.cpp)
target_link_libraries(pmlab-pipeline-bench PRIVATE pmlab_photon benchmark::benchmark)

# The kernel itself is built like its index library (see pmlab_indexes_v3).
add_executable(pmlab-cache-kernel experiments/cache_kernel.cpp)
target_compile_options(pmlab-cache-kernel PRIVATE -march=x86-64-v3)
target_link_libraries(pmlab-cache-kernel PRIVATE pmlab_indexes_v3 CLI11::CLI11)
if(PMLAB_SANITIZE)
  foreach(t pmlab-cache-kernel pmlab_indexes_v3)
    target_compile_options(${t} PRIVATE -fno-sanitize=all)
  endforeach()
  target_link_options(pmlab-cache-kernel PRIVATE -fno-sanitize=all)
endif()

if(PMLAB_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(PMLAB_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_library(pmlab_test_util STATIC tests/test_util.cpp)
  target_include_directories(pmlab_test_util PUBLIC tests)
  target_link_libraries(pmlab_test_util PUBLIC GTest::gtest)
  target_compile_definitions(pmlab_test_util PUBLIC
    PMLAB_BINARY="$<TARGET_FILE:pmlab>"
    PMLAB_SHARED_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../shared"
    PMLAB_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    PMLAB_CACHE_KERNEL_BINARY="$<TARGET_FILE:pmlab-cache-kernel>"
    PMLAB_PLUGIN_EXAMPLE="$<TARGET_FILE:pmlab-plugin-example>"
    PMLAB_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/test-plugins")
  # Plugins broken on purpose, one per failure mode (test-plugins/, not the product).
  # serial: not thread-safe, and says so (concurrent() false), so pmlab serializes it.
  set(PMLAB_BROKEN_PLUGINS no_destroy abi factory_throws factory_null search_throws serial)
  foreach(mode ${PMLAB_BROKEN_PLUGINS})
    pmlab_plugin(pmlab-plugin-broken-${mode} tests/indexes/broken_plugin.cpp
                 DIR ${CMAKE_BINARY_DIR}/test-plugins)
    target_compile_definitions(pmlab-plugin-broken-${mode} PRIVATE PMLAB_BROKEN_${mode})
    list(APPEND PMLAB_TEST_PLUGINS pmlab-plugin-broken-${mode})
  endforeach()
  # Comm over MPI, under tests/mpirun at 1 to 3 ranks (next to pmlab-mpi.so,
  # which init_world looks for beside the executable).
  add_executable(pmlab-mpi-check tests/mpi/comm_check.cpp)
  target_link_libraries(pmlab-mpi-check PRIVATE pmlab_base)
  add_dependencies(pmlab-mpi-check pmlab-mpi)
  foreach(ranks 1 2 3)
    add_test(NAME MpiComm.Ranks${ranks}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/mpirun -np ${ranks} $<TARGET_FILE:pmlab-mpi-check> ${ranks})
  endforeach()
  # One test program per layer, linked to that layer alone (and so to the
  # ones below it): a test that needs a higher layer does not link.
  foreach(layer base indexes scene photon accuracy study cli)
    file(GLOB sources CONFIGURE_DEPENDS tests/${layer}/*_test.cpp)
    set(lib pmlab_${layer})
    if(layer STREQUAL "cli")
      set(lib pmlab_study)  # the CLI tests run the pmlab binary
    endif()
    add_executable(pmlab_tests_${layer} ${sources})
    target_link_libraries(pmlab_tests_${layer} PRIVATE ${lib} pmlab_test_util GTest::gtest_main
                          nlohmann_json::nlohmann_json)
    add_dependencies(pmlab_tests_${layer} pmlab pmlab-cache-kernel pmlab-plugin-example
                     ${PMLAB_TEST_PLUGINS})
    # Caches the tests fill (ground truths, references) go to the build tree, not ~/.cache.
    gtest_discover_tests(pmlab_tests_${layer} DISCOVERY_TIMEOUT 60
                         PROPERTIES ENVIRONMENT "XDG_CACHE_HOME=${CMAKE_BINARY_DIR}/test-cache")
  endforeach()
endif()
