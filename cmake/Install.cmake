# `cmake --install build --prefix P` installs the flotilla app, the law API's headers and
# libraries (vessel, formation, leaders, geometry, controllers: Eigen only) with P/lib/cmake/Flotilla, and
# the models and scenes under P/share/flotilla. find_package(Flotilla) then gives
# Flotilla::controllers, Flotilla::flotilla and flotilla_add_law_library().
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(flotilla_api_libraries flotilla_vessel flotilla_formation flotilla_leaders flotilla_geometry flotilla_controllers)
foreach(library ${flotilla_api_libraries})
  string(REPLACE "flotilla_" "" short ${library})
  set_target_properties(${library} PROPERTIES EXPORT_NAME ${short})
endforeach()
set_target_properties(flotilla PROPERTIES EXPORT_NAME flotilla)
install(TARGETS ${flotilla_api_libraries} flotilla EXPORT FlotillaTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# the modules the app opens on first use (module_loader.h): bindir/../lib/flotilla
install(TARGETS flotilla_render_module LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/flotilla)
if(TARGET flotilla_mpi_module)
  install(TARGETS flotilla_mpi_module LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/flotilla)
endif()
foreach(dir vessel formation leaders geometry controllers)
  install(DIRECTORY ${FLOTILLA_SOURCE_DIR}/${dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(DIRECTORY ${FLOTILLA_SOURCE_DIR}/models ${FLOTILLA_SOURCE_DIR}/scenes DESTINATION ${CMAKE_INSTALL_DATADIR}/flotilla)

set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/Flotilla)
install(EXPORT FlotillaTargets NAMESPACE Flotilla:: DESTINATION ${config_dir})
configure_package_config_file(${FLOTILLA_SOURCE_DIR}/cmake/FlotillaConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/FlotillaConfig.cmake INSTALL_DESTINATION ${config_dir}
                              PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/FlotillaConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/FlotillaConfig.cmake ${CMAKE_BINARY_DIR}/FlotillaConfigVersion.cmake
              ${FLOTILLA_SOURCE_DIR}/cmake/FlotillaLawLibrary.cmake DESTINATION ${config_dir})
