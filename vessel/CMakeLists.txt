add_library(flotilla_vessel vessel_parameters.cc)
target_include_directories(flotilla_vessel PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:include>)
target_link_libraries(flotilla_vessel PUBLIC Eigen3::Eigen)
flotilla_warnings(flotilla_vessel)
