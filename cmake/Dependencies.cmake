# Third-party packages, all from Debian. The MuJoCo work-around lives here and nowhere else.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(tinyxml2 REQUIRED)  # counting MJCF user values, which MuJoCo pads

# Debian's mujocoConfig.cmake lists /usr/include/libqhull_r as an include directory, which only
# exists with libqhull-dev; CMake then refuses the imported target. Fall back to the plain library.
if(EXISTS /usr/include/libqhull_r)
  find_package(mujoco 2.2 REQUIRED)
else()
  find_library(MUJOCO_LIBRARY NAMES mujoco REQUIRED)
  find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
  add_library(mujoco::mujoco UNKNOWN IMPORTED)
  set_target_properties(mujoco::mujoco PROPERTIES
    IMPORTED_LOCATION "${MUJOCO_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${MUJOCO_INCLUDE_DIR}")
endif()

find_program(MUJOCO_COMPILE mujoco-compile)

# The Python module (python/): pybind11 and numpy from Debian; scripts/setup installs them.
# Debian's python3, which has Debian's numpy, rather than another one first on PATH
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG)

# MPI for studies across processes and machines (study/mpi.cc): Debian's OpenMPI, optional
find_package(MPI COMPONENTS CXX)
