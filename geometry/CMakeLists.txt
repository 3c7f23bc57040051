add_library(flotilla_geometry footprint.cc separation.cc fleet_footprints.cc)
target_include_directories(flotilla_geometry PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:include>)
target_link_libraries(flotilla_geometry PUBLIC flotilla_vessel)
flotilla_warnings(flotilla_geometry)
