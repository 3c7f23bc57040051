add_library(flotilla_formation formation.cc)
target_include_directories(flotilla_formation PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:include>)
target_link_libraries(flotilla_formation PUBLIC Eigen3::Eigen)
flotilla_warnings(flotilla_formation)
