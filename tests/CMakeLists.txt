# GoogleTest executables land in build/tests/.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
include(GoogleTest)

add_library(flotilla_test_support STATIC test_support.cc test_main.cc)
target_link_libraries(flotilla_test_support PUBLIC mujoco::mujoco flotilla_hydrodynamics GTest::gtest)
target_compile_definitions(flotilla_test_support PUBLIC FLOTILLA_SOURCE_DIR="${FLOTILLA_SOURCE_DIR}")

function(flotilla_test name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE flotilla_test_support ${ARGN})
  flotilla_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

flotilla_test(hydrodynamics_test flotilla_hydrodynamics flotilla_analytic)
flotilla_test(formation_test flotilla_formation)
flotilla_test(scene_test flotilla_scene flotilla_app_lib)
flotilla_test(controllers_test flotilla_controllers flotilla_analytic)
flotilla_test(closed_loop_test flotilla_sim)
flotilla_test(cli_test nlohmann_json::nlohmann_json)
target_compile_definitions(cli_test PRIVATE FLOTILLA_BINARY="$<TARGET_FILE:flotilla>")
add_dependencies(cli_test flotilla)
flotilla_test(scale_test flotilla_sim)
target_compile_definitions(scale_test PRIVATE FLOTILLA_BINARY="$<TARGET_FILE:flotilla>")
add_dependencies(scale_test flotilla)
flotilla_test(render_test nlohmann_json::nlohmann_json)
target_compile_definitions(render_test PRIVATE FLOTILLA_BINARY="$<TARGET_FILE:flotilla>")
add_dependencies(render_test flotilla)

# every model file loads with MuJoCo's own compiler, no plugin involved
if(MUJOCO_COMPILE)
  file(GLOB model_files ${FLOTILLA_SOURCE_DIR}/models/*.xml)
  foreach(file ${model_files})
    get_filename_component(stem ${file} NAME_WE)
    add_test(NAME mujoco_compile.models.${stem}
             COMMAND ${MUJOCO_COMPILE} ${file} ${CMAKE_BINARY_DIR}/tests/${stem}.mjb)
    set_tests_properties(mujoco_compile.models.${stem} PROPERTIES
                         FAIL_REGULAR_EXPRESSION "Error|error")
  endforeach()
  file(GLOB scene_files ${FLOTILLA_SOURCE_DIR}/scenes/*.xml)
  foreach(file ${scene_files})
    get_filename_component(stem ${file} NAME_WE)
    add_test(NAME mujoco_compile.scenes.${stem}
             COMMAND ${MUJOCO_COMPILE} ${file} ${CMAKE_BINARY_DIR}/tests/${stem}.mjb)
    set_tests_properties(mujoco_compile.scenes.${stem} PROPERTIES
                         FAIL_REGULAR_EXPRESSION "Error|error")
  endforeach()
endif()
