#include "optics/camera.h"

#include <cmath>
#include <limits>

#include <stdexcept>

namespace camsim {

namespace {

std::variant<Pinhole, ThinLens> makeModel(const CameraDesc& cam) {
  if (cam.model == CameraDesc::Model::ThinLens) return ThinLens(cam);
  return Pinhole(cam);
}

}  // namespace

Camera::Camera(const CameraDesc& cam, const PixelArray& pixels, const WavelengthGrid& grid)
    : desc_(cam), model_(makeModel(cam)) {
  CameraFrame& f = frame_;
  f.position = cam.position_m;
  f.axis = glm::normalize(cam.lookAt_m - cam.position_m);
  f.right = glm::cross(f.axis, cam.up);
  const double len = glm::length(f.right);
  if (!(len > 1e-12)) throw std::invalid_argument("camera up is parallel to the viewing direction");
  f.right /= len;
  f.down = glm::cross(f.axis, f.right);  // completes x right, y down, z forward
  f.pixels = pixels;
  Intrinsics& K = f.K;
  K.width = pixels.imageWidth();
  K.height = pixels.imageHeight();
  const double v = imageDistance_m();
  K.fx = v / pixels.pitchX_m;
  K.fy = v / pixels.pitchY_m;
  // OpenCV puts pixel centres at integers, so the full array's geometric centre is
  // ((W−1)/2, (H−1)/2); a region of interest moves it by the region's origin.
  const glm::dvec2 c = cam.principalPoint_px.value_or(glm::dvec2(0.5 * (pixels.width - 1), 0.5 * (pixels.height - 1)));
  K.cx = pixels.hasRoi() ? c.x - pixels.roiX0 : c.x;
  K.cy = pixels.hasRoi() ? c.y - pixels.roiY0 : c.y;
  f.invFx = 1.0 / K.fx;
  f.invFy = 1.0 / K.fy;
  T_ = cam.transmittance.bandAverages(grid);
  f.distortion = Distortion(cam.distortion);
  if (f.distortion.enabled()) {
    if (samplesAperture() && cam.distortion.model == DistortionDesc::Model::KannalaBrandt)
      throw std::invalid_argument("the fisheye (Kannala–Brandt) model needs model: pinhole");
    f.distortion.checkInvertible(K);
  }
}

double Camera::imageSideNA() const {
  if (!samplesAperture()) return 0.5 / fNumber();
  const double R = 0.5 * apertureDiameter_m(), v = imageDistance_m();
  return R / std::sqrt(R * R + v * v);
}

double Camera::paraxialWorkingFNumber() const {
  return samplesAperture() ? imageDistance_m() / apertureDiameter_m() : fNumber();
}

double Camera::entrancePupilDiameter_m() const {
  if (samplesAperture()) return apertureDiameter_m();
  const double na = imageSideNA();
  return 2.0 * focalLength_m() * na / std::sqrt(1.0 - na * na);
}

namespace {
// The object distance a thin lens of focal length f images at v (lens equation); +inf at v ≤ f.
double objectDistance(double f, double v) { return v > f ? 1.0 / (1.0 / f - 1.0 / v) : std::numeric_limits<double>::infinity(); }
}  // namespace

double Camera::nearLimit_m(double coc_m) const {
  const double A = entrancePupilDiameter_m(), v = imageDistance_m(), f = focalLength_m();
  if (!(A > coc_m)) return f;  // a stop smaller than the blur circle: sharp from the lens on
  return objectDistance(f, v * A / (A - coc_m));
}

double Camera::farLimit_m(double coc_m) const {
  const double A = entrancePupilDiameter_m(), v = imageDistance_m(), f = focalLength_m();
  return objectDistance(f, v * A / (A + coc_m));
}

CameraRay Camera::chiefRay(double x, double y) const {
  double ox, oy, oz, dx, dy, dz;
  CameraRay r;
  rays<double, 1>(&x, &y, nullptr, nullptr, &ox, &oy, &oz, &dx, &dy, &dz, &r.weight);
  r.origin = {ox, oy, oz};
  r.direction = {dx, dy, dz};
  return r;
}

}  // namespace camsim
