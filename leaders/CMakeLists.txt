add_library(flotilla_leaders leader_motion.cc)
target_include_directories(flotilla_leaders PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:include>)
target_link_libraries(flotilla_leaders PUBLIC flotilla_vessel Eigen3::Eigen)
flotilla_warnings(flotilla_leaders)
