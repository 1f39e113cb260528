cmake_minimum_required(VERSION 3.22)
project(pmlab LANGUAGES CXX)

# Defaults and options, in one place.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
option(PMLAB_WERROR "Treat warnings as errors" OFF)
option(PMLAB_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PMLAB_TESTS "Build the test suite" ON)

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

# Dependencies: Debian 12 packages only (see tests/install-deps).
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(tinyobjloader CONFIG REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(nanoflann REQUIRED)  # no version: Debian's 1.4.3 config says 1.4.2
find_package(flann CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)  # FLANN's headers call LZ4
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)     # stb_image_write, implemented in libstb

# Sources are globbed: one concept per file, so adding a file adds a concept.
file(GLOB PMLAB_CORE_SOURCES CONFIGURE_DEPENDS src/*.cpp indexes/*.cpp)
add_library(pmlab_core STATIC ${PMLAB_CORE_SOURCES})
target_include_directories(pmlab_core PUBLIC src indexes)
target_link_libraries(pmlab_core
  PUBLIC embree TBB::tbb
  PRIVATE tinyobjloader::tinyobjloader tomlplusplus::tomlplusplus nanoflann::nanoflann
          flann::flann_cpp_s PkgConfig::LZ4 PkgConfig::STB)

# The build's own description, for the environment columns of sweep rows
# (src/environment.h), fixed at configure time.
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
set_source_files_properties(src/environment.cpp PROPERTIES COMPILE_DEFINITIONS
  "PMLAB_COMPILER=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}\";PMLAB_FLAGS=\"${PMLAB_FLAGS_STRING}\";PMLAB_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\";PMLAB_GIT_REVISION=\"${PMLAB_GIT_REVISION}\"")

file(GLOB PMLAB_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(pmlab ${PMLAB_CLI_SOURCES})
target_link_libraries(pmlab PRIVATE pmlab_core CLI11::CLI11 nlohmann_json::nlohmann_json)

find_package(benchmark REQUIRED)
add_executable(pmlab-bench experiments/index_bench.cpp)
target_link_libraries(pmlab-bench PRIVATE pmlab_core benchmark::benchmark)
add_executable(pmlab-trace-bench experiments/trace_bench.cpp)
target_link_libraries(pmlab-trace-bench PRIVATE pmlab_core benchmark::benchmark)
add_executable(pmlab-pipeline-bench experiments/pipeline_bench.cpp)
target_link_libraries(pmlab-pipeline-bench PRIVATE pmlab_core benchmark::benchmark)

# The cache study's kernel, run under valgrind's cachegrind (src/cachegrind.h):
# compiled for x86-64-v3 (close to what a modern build emits, but without the
# AVX-512 valgrind cannot decode) from only the sources it needs, not from
# pmlab_core (built without the flag, and linked to Embree, which dispatches
# AVX-512 at run time). The jensen*.cpp glob keeps further Jensen layouts in.
file(GLOB PMLAB_KERNEL_JENSEN_SOURCES CONFIGURE_DEPENDS indexes/jensen*.cpp)
add_executable(pmlab-cache-kernel experiments/cache_kernel.cpp src/error.cpp src/spec.cpp
  src/points_csv.cpp indexes/build_indexes.cpp indexes/brute.cpp indexes/nanoflann.cpp
  ${PMLAB_KERNEL_JENSEN_SOURCES})
target_include_directories(pmlab-cache-kernel PRIVATE src indexes)
target_compile_options(pmlab-cache-kernel PRIVATE -march=x86-64-v3)
target_link_libraries(pmlab-cache-kernel PRIVATE TBB::tbb nanoflann::nanoflann CLI11::CLI11)
if(PMLAB_SANITIZE)
  # Valgrind cannot run a sanitized program; the kernel's sources are
  # sanitized where pmlab_core's tests run them.
  target_compile_options(pmlab-cache-kernel PRIVATE -fno-sanitize=all)
  target_link_options(pmlab-cache-kernel PRIVATE -fno-sanitize=all)
endif()

if(PMLAB_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB PMLAB_TEST_SOURCES CONFIGURE_DEPENDS tests/*_test.cpp)
  add_executable(pmlab_tests ${PMLAB_TEST_SOURCES} tests/test_util.cpp)
  target_link_libraries(pmlab_tests PRIVATE pmlab_core GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(pmlab_tests PRIVATE
    PMLAB_BINARY="$<TARGET_FILE:pmlab>"
    PMLAB_SHARED_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../shared"
    PMLAB_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    PMLAB_CACHE_KERNEL_BINARY="$<TARGET_FILE:pmlab-cache-kernel>")
  add_dependencies(pmlab_tests pmlab pmlab-cache-kernel)
  gtest_discover_tests(pmlab_tests DISCOVERY_TIMEOUT 60)
endif()
