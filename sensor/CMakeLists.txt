add_library(camsim_sensor STATIC qe_curves.cpp sensor.cpp sensor_metadata.cpp)
target_link_libraries(camsim_sensor PUBLIC camsim_core nlohmann_json::nlohmann_json PRIVATE TBB::tbb)
