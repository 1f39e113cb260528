# libFuzzer harnesses, one per input kind (PMLAB_FUZZ=ON, clang; the root
# CMakeLists.txt instruments every layer). tests/fuzz/run builds and runs them:
# `tests/run --fuzz [SECONDS]`. Each harness is tests/fuzz/<name>.cpp, target <name>.
set(PMLAB_FUZZ_HARNESSES
  obj_scene_fuzz scene_toml_fuzz sweep_config_fuzz
  points_csv_fuzz queries_csv_fuzz reference_csv_fuzz compare_csv_fuzz
  photon_file_fuzz spec_fuzz caches_env_fuzz)

add_library(pmlab_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(pmlab_fuzz_support PUBLIC pmlab_study)

foreach(h ${PMLAB_FUZZ_HARNESSES})
  add_executable(${h} ${h}.cpp)
  target_compile_options(${h} PRIVATE -fsanitize=fuzzer)
  target_link_options(${h} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${h} PRIVATE pmlab_fuzz_support)
endforeach()
# Its pre-parse compiles toml++'s parser header-only, so the fuzzer sees and
# sanitizes it (pmlab's own readers call Debian's uninstrumented shared
# build); see PMLAB_FUZZ in the root CMakeLists.txt for the flag.
set_source_files_properties(scene_toml_fuzz.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=unreachable)
add_custom_target(fuzz_harnesses DEPENDS ${PMLAB_FUZZ_HARNESSES})
