# What runs, checks and comparisons report (summary.json, check and compare JSON): below the app,
# so that the command line, Python and studies write the same bytes from one place.
add_library(flotilla_reports STATIC check.cc summary.cc)
target_include_directories(flotilla_reports PUBLIC include)
target_compile_definitions(flotilla_reports PRIVATE FLOTILLA_VERSION="${PROJECT_VERSION}")
target_link_libraries(flotilla_reports PUBLIC flotilla_scene flotilla_sim nlohmann_json::nlohmann_json)
flotilla_warnings(flotilla_reports)
