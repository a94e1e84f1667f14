# cmake --install: the camsim command, the six stage libraries and their headers, a CMake
# package (find_package(camsim) → camsim::camsim and camsim::core … camsim::sim, imported
# targets that carry their dependencies) and a pkg-config file (camsim.pc). Consumers include
# headers as the sources do ("sim/pipeline.h", "sensor/sensor.h"), from <prefix>/include/camsim.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(CAMSIM_STAGE_LIBS camsim_core camsim_scene camsim_optics camsim_sensor camsim_render camsim_sim)
foreach(lib IN LISTS CAMSIM_STAGE_LIBS)
  string(REPLACE "camsim_" "" short ${lib})
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${short})
endforeach()
# camsim::camsim: everything (the top stage links the others).
add_library(camsim_package INTERFACE)
set_target_properties(camsim_package PROPERTIES EXPORT_NAME camsim)
target_link_libraries(camsim_package INTERFACE camsim_sim)
add_library(camsim::camsim ALIAS camsim_package)

install(TARGETS ${CAMSIM_STAGE_LIBS} camsim_package EXPORT camsimTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/camsim)
install(TARGETS camsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir core scene optics sensor render sim)
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/${dir} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/camsim
          FILES_MATCHING PATTERN "*.h")
endforeach()
install(FILES ${CMAKE_BINARY_DIR}/generated/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/camsim/generated)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/camsim/configs)

set(CAMSIM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/camsim)
install(EXPORT camsimTargets NAMESPACE camsim:: DESTINATION ${CAMSIM_CMAKE_DIR})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/camsimConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/camsimConfig.cmake INSTALL_DESTINATION ${CAMSIM_CMAKE_DIR}
                              PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/camsimConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/camsimConfig.cmake ${CMAKE_BINARY_DIR}/camsimConfigVersion.cmake
        DESTINATION ${CAMSIM_CMAKE_DIR})

# pkg-config: static libraries, so every dependency is public (Requires, Libs).
set(CAMSIM_PC_REQUIRES "tbb OpenEXR opencv4 yaml-cpp fmt spdlog libtiff-4 zlib nlohmann_json glm tinyobjloader")
if(CAMSIM_HAVE_LIBCAMERA)
  string(APPEND CAMSIM_PC_REQUIRES " libcamera")
endif()
configure_file(${CMAKE_SOURCE_DIR}/cmake/camsim.pc.in ${CMAKE_BINARY_DIR}/camsim.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/camsim.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
