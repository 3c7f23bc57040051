pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil libswscale)

# What the app and studies link: the interface, and the loader of the render module
add_library(flotilla_render_api api/render_api.cc)
target_include_directories(flotilla_render_api PUBLIC api/include)
target_link_libraries(flotilla_render_api PUBLIC flotilla_sim flotilla_io)
flotilla_warnings(flotilla_render_api)

add_library(flotilla_render_objects OBJECT offscreen.cc encoders.cc formation_video.cc module.cc)
target_include_directories(flotilla_render_objects PUBLIC include)
target_link_libraries(flotilla_render_objects PUBLIC flotilla_render_api mujoco::mujoco PRIVATE PkgConfig::OSMESA PkgConfig::LIBAV)
flotilla_warnings(flotilla_render_objects)

# the renderer linked in (the Python module, tests)
add_library(flotilla_render STATIC)
target_link_libraries(flotilla_render PUBLIC flotilla_render_objects PkgConfig::OSMESA PkgConfig::LIBAV)

# the render module, next to the flotilla executable, which it takes everything else from
# (the executable exports its symbols): one copy of Flotilla's code and state in the process
add_library(flotilla_render_module MODULE $<TARGET_OBJECTS:flotilla_render_objects>)
target_link_libraries(flotilla_render_module PRIVATE mujoco::mujoco PkgConfig::OSMESA PkgConfig::LIBAV)
set_target_properties(flotilla_render_module PROPERTIES PREFIX "lib" OUTPUT_NAME flotilla_render_module
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# a finished run's figures, drawn by gnuplot from the run's files: no MuJoCo, no OpenGL
add_library(flotilla_figures figures/figures.cc)
target_include_directories(flotilla_figures PUBLIC figures/include)
target_link_libraries(flotilla_figures PUBLIC nlohmann_json::nlohmann_json)
flotilla_warnings(flotilla_figures)

# the replay and report pages: web/src bundled by esbuild (web/node_modules, npm ci) into one
# template each, embedded in the binary
find_program(FLOTILLA_NODE node)
set(FLOTILLA_WEB ${CMAKE_SOURCE_DIR}/web)
if(NOT FLOTILLA_NODE OR NOT EXISTS ${FLOTILLA_WEB}/node_modules/esbuild/package.json OR NOT EXISTS ${FLOTILLA_WEB}/node_modules/uplot/package.json)
  message(FATAL_ERROR "the replay and report pages need node and web/node_modules (esbuild, uPlot): run scripts/setup, or (cd web && npm ci)")
endif()
file(GLOB_RECURSE FLOTILLA_WEB_SOURCES CONFIGURE_DEPENDS ${FLOTILLA_WEB}/src/*)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/web/pages.cc
                   COMMAND ${FLOTILLA_NODE} ${FLOTILLA_WEB}/build.mjs ${CMAKE_BINARY_DIR}/web/pages.cc ${CMAKE_BINARY_DIR}/web
                   DEPENDS ${FLOTILLA_WEB_SOURCES} ${FLOTILLA_WEB}/build.mjs ${FLOTILLA_WEB}/package-lock.json
                   COMMENT "Bundling the replay and report pages (esbuild)" VERBATIM)
add_library(flotilla_replay replay/replay.cc replay/report.cc replay/page.cc ${CMAKE_BINARY_DIR}/web/pages.cc)
target_include_directories(flotilla_replay PUBLIC replay/include)
target_link_libraries(flotilla_replay PUBLIC flotilla_sim flotilla_io nlohmann_json::nlohmann_json)
flotilla_warnings(flotilla_replay)
