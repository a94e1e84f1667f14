add_library(camsim_sensor STATIC qe_curves.cpp sensor.cpp)
target_link_libraries(camsim_sensor PUBLIC camsim_core PRIVATE TBB::tbb)
