add_library(flotilla_vessel vessel_parameters.cc)
target_include_directories(flotilla_vessel PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:include>)
flotilla_warnings(flotilla_vessel)
