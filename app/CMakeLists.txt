add_library(flotilla_app_lib STATIC check.cc run.cc)
target_include_directories(flotilla_app_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flotilla_app_lib PUBLIC flotilla_scene flotilla_sim flotilla_render nlohmann_json::nlohmann_json)
flotilla_warnings(flotilla_app_lib)

add_executable(flotilla main.cc)
target_link_libraries(flotilla PRIVATE flotilla_app_lib CLI11::CLI11)
set_target_properties(flotilla PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
flotilla_warnings(flotilla)
