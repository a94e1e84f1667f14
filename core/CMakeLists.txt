# core: what every stage shares and nothing that traces rays — spectra and the CIE tables,
# photometry and units, the counter-based sampler and the random variates.
add_library(camsim_core STATIC
  cie_tables.cpp
  finite_check.cpp
  huge_pages.cpp
  image_header.cpp
  input_file.cpp
  colour_chart.cpp
  cpus.cpp
  photometry.cpp
  poisson_lanes.cpp
  random_variates.cpp
  spectrum.cpp
)
target_include_directories(camsim_core PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> ${RANDOM123_INCLUDE_DIR})
target_link_libraries(camsim_core PUBLIC glm::glm)
