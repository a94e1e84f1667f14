// irradiance.exr: the focal-plane irradiance per band, photometric Y, variance and AOVs.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/spectrum.h"
#include "core/irradiance_image.h"

namespace camsim {

/// \brief Writes `img` as float32 OpenEXR channels: E.bNN (W/m², band NN), Y (lx),
/// var.E (variance of the pixel mean of total irradiance, (W/m²)²), depth.Z (m),
/// N.X/N.Y/N.Z (world normal) and id.object/id.material (uint, 0 = none).
/// With `camera`, the header also carries OpenEXR's standard worldToCamera and worldToNDC
/// matrices (the undistorted pinhole projection of the camera's intrinsics).
void writeIrradianceExr(const std::string& path, const IrradianceImage& img,
                        const WavelengthGrid& grid, const BandValues& photopic, int threads = 1,
                        const class Camera* camera = nullptr);

/// \brief Reads every channel of an EXR file as float (for tests and tools).
struct ExrChannels {
  int width = 0, height = 0;
  std::map<std::string, std::vector<float>> channels;
  std::map<std::string, std::string> stringAttributes;
  std::map<std::string, std::vector<float>> floatVectorAttributes;
  std::map<std::string, int> intAttributes;
  std::map<std::string, std::vector<float>> matrixAttributes;  ///< m44f, row-major (Imath's m[i][j] at 4i + j)
};
ExrChannels readExr(const std::string& path, double memoryLimit_MiB = 8192.0);

/// Writes float32 channels (name, data) of one size as an EXR, with `units` in camsim.units.
void writeFloatChannelsExr(const std::string& path, int width, int height,
                           const std::vector<std::pair<std::string, const std::vector<float>*>>& channels,
                           const std::string& units);
/// Writes one float32 channel `name` (e.g. mean electrons) as an EXR.
void writeScalarExr(const std::string& path, int width, int height, const std::vector<float>& data,
                    const std::string& name, const std::string& units);

}  // namespace camsim
