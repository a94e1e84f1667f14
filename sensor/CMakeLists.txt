add_library(camsim_sensor STATIC qe_curves.cpp sensor.cpp sensor_metadata.cpp)
target_link_libraries(camsim_sensor PUBLIC camsim_core nlohmann_json::nlohmann_json PRIVATE TBB::tbb)
# The expose loop's per-lane phases are written as plain loops for the compiler to vectorise
# (one source for every lane and every target): selects between doubles become blends only when
# floating-point traps are not modelled (camsim never enables them).
set_source_files_properties(sensor.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
