cmake_minimum_required(VERSION 3.20)
project(flotilla VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# no fused multiply-adds: results must not depend on -march, and the engine repeats some of
# MuJoCo's arithmetic bit for bit (ChainTransmission)
add_compile_options(-ffp-contract=off)
# the installed libraries are linked into law libraries (shared objects)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Dependencies)
include(FlotillaLawLibrary)

# Warnings for our own targets only.
function(flotilla_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                         -Wno-sign-conversion)
endfunction()

set(FLOTILLA_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# Hardening builds (docs/hardening.md): scripts/sanitize and scripts/fuzz use separate build dirs.
option(FLOTILLA_SANITIZE "build with -fsanitize=address,undefined" OFF)
option(FLOTILLA_FUZZ "build the libFuzzer targets (needs clang)" OFF)
if(FLOTILLA_SANITIZE OR FLOTILLA_FUZZ)
  set(flotilla_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=undefined
                          -fno-omit-frame-pointer -g)
  add_compile_options(${flotilla_sanitizers})
  add_link_options(${flotilla_sanitizers})
endif()
if(FLOTILLA_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage for libFuzzer; fuzz/ links -fsanitize=fuzzer
endif()

# Layers, lowest first; each depends only on those above it in this list.
add_subdirectory(io)           # output files that never replace what they must not (POSIX only)
add_subdirectory(vessel)       # vessel parameters, state and disturbance signals (Eigen only, no MuJoCo)
add_subdirectory(environment)  # what acts on the hulls from outside: disturbances (no MuJoCo)
add_subdirectory(analytic)     # analytic 3-DOF vessel model (Eigen)
add_subdirectory(formation)    # triangular angle rigidity (Eigen)
add_subdirectory(geometry)     # hull footprints and their signed separation (Eigen)
add_subdirectory(leaders)      # how the leaders move: similarity motions of their group (Eigen)
add_subdirectory(controllers)  # the paper's control laws and the fleet's controller system (Eigen)
add_subdirectory(plugin)       # hydrodynamics on a MuJoCo model
add_subdirectory(scene)        # scene files: vessels, formation and settings
add_subdirectory(sim)          # closed-loop simulation on MuJoCo or the analytic model
add_subdirectory(reports)      # what runs, checks and comparisons report: summary.json, check and compare JSON
add_subdirectory(render)       # offscreen video and plots (OSMesa, libav)
add_subdirectory(study)        # studies: sweeps and Monte-Carlo over threads and MPI ranks
add_subdirectory(app)          # the flotilla command-line app

enable_testing()
if(pybind11_FOUND AND Python3_FOUND AND NOT FLOTILLA_SANITIZE AND NOT FLOTILLA_FUZZ)
  add_subdirectory(python)     # the flotilla Python module, into build/python
elseif(NOT FLOTILLA_SANITIZE AND NOT FLOTILLA_FUZZ)
  message(WARNING "pybind11 or Python 3 not found: no Python module (scripts/setup installs pybind11-dev, python3-dev)")
endif()
include(Install)               # the CMake package law libraries build against (examples/custom_law)

if(FLOTILLA_FUZZ)
  add_subdirectory(fuzz)       # libFuzzer targets only: no benchmarks, no tests in the fuzz build
else()
  if(NOT FLOTILLA_SANITIZE)    # timings under sanitizers mean nothing
    add_subdirectory(bench)    # Google Benchmark programs, built into build/bench/
  endif()

  add_subdirectory(tests)
endif()
