# render: the render stage — camera rays and packets, the per-pixel sample loop, adaptive
# sampling and the noise budget, tiles, accumulation, and the one frame job every caller uses.
add_library(camsim_render STATIC
  accumulator.cpp
  adaptive.cpp
  camera_packet.cpp
  error_estimate.cpp
  frame_job.cpp
  memory_model.cpp
  render_metadata.cpp
  sample_loop.cpp
)
target_link_libraries(camsim_render PUBLIC camsim_scene camsim_optics nlohmann_json::nlohmann_json PRIVATE TBB::tbb)
# The stage's files compile as one translation unit (they share Embree's and the scene's headers).
set_target_properties(camsim_render PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
