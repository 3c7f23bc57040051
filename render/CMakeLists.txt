pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil libswscale)

add_library(flotilla_render offscreen.cc encoders.cc formation_video.cc)
target_include_directories(flotilla_render PUBLIC include)
target_link_libraries(flotilla_render PUBLIC flotilla_sim mujoco::mujoco PRIVATE PkgConfig::OSMESA PkgConfig::LIBAV)
flotilla_warnings(flotilla_render)
