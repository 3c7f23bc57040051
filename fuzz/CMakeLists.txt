# libFuzzer targets (docs/hardening.md). Configured only with -DFLOTILLA_FUZZ=ON and clang, in a build
# dir of its own (scripts/fuzz uses build-fuzz/): the top-level file then compiles every library with
# -fsanitize=fuzzer-no-link,address,undefined, and only the fuzz targets link libFuzzer's main.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FLOTILLA_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)

# The text of a scene file -> Scene::Load -> CheckReport, CheckText, dump.
add_executable(scene_fuzzer scene_fuzzer.cc)
target_link_libraries(scene_fuzzer PRIVATE flotilla_reports)
target_compile_definitions(scene_fuzzer PRIVATE FLOTILLA_MODELS_DIR="${FLOTILLA_SOURCE_DIR}/models")
target_link_options(scene_fuzzer PRIVATE -fsanitize=fuzzer)
flotilla_warnings(scene_fuzzer)

# A checkpoint's body -> ParseCheckpoint (framed and checksummed by the target), and back.
add_executable(checkpoint_fuzzer checkpoint_fuzzer.cc)
target_link_libraries(checkpoint_fuzzer PRIVATE flotilla_sim)
target_compile_definitions(checkpoint_fuzzer PRIVATE FLOTILLA_VERSION="${PROJECT_VERSION}")
target_link_options(checkpoint_fuzzer PRIVATE -fsanitize=fuzzer)
flotilla_warnings(checkpoint_fuzzer)
