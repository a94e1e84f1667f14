#include "render/camera_packet.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace camsim {

CameraPacket::CameraPacket() {
  initRayPacket(rh);
  for (float& t : time) t = 0.0f;
  for (float& a : spread) a = 0.0f;
}

Sampler CameraPacket::sampler(uint64_t seed, int i, int sample) const {
  if (sobol) return Sampler::sobolFromKey(seed, pixel[i], sobolSample, sobolKey[i], 3);
  const uint32_t first[4] = {block[0][i], block[1][i], block[2][i], block[3][i]};
  Sampler smp(seed, pixel[i], static_cast<uint32_t>(sample), first);
  smp.next2D();
  smp.next2D();
  return smp;
}

CameraRayGenerator::CameraRayGenerator(const Camera& camera, uint64_t seed, int spp, const FrameTiming* timing, bool sobol)
    : camera_(camera), seed_(seed), timing_(timing), sobol_(sobol) {
  strataX_ = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(spp))));
  strataY_ = (spp + strataX_ - 1) / strataX_;
  activeSide_ = std::sqrt(camera.pixels().fillFactor);
  // A stratum is activeSide/√(strata) pixels wide: on axis that is this angle (fx, fy in pixels).
  stratumAngle_ = activeSide_ / std::sqrt(camera.intrinsics().fx * camera.intrinsics().fy * strataX_ * strataY_);
  invStrataX_ = 1.0 / strataX_;
  invStrataY_ = 1.0 / strataY_;
  const int cells = strataX_ * strataY_;
  for (int c = 0; c < cells; ++c) {
    cellX_.push_back(c % strataX_);
    cellY_.push_back(c / strataX_);
  }
  lensStride_ = 7919;  // a prime; stepped up until coprime with the cell count
  while (std::gcd(lensStride_, static_cast<uint64_t>(cells)) != 1) lensStride_ += 2;
  timeStride_ = 104729;  // another prime, for the time strata
  // Coprime with the cells, and (when there is room) a different step from the lens strata's.
  while (std::gcd(timeStride_, static_cast<uint64_t>(cells)) != 1 || (cells > 2 && timeStride_ % cells == lensStride_ % cells))
    timeStride_ += 2;

}

void CameraRayGenerator::strataRotation(const Tile& t, std::vector<uint32_t>& rotation, uint32_t stream) const {
  const int npx = t.pixels();
  if (sobol_) {  // Sobol points need no strata (fill does not read the rotation)
    rotation.clear();
    return;
  }
  rotation.resize(3 * static_cast<size_t>(npx));  // pixel strata, aperture strata, time strata
  const uint32_t cells = static_cast<uint32_t>(strataX_ * strataY_);
  // The first words of Philox at counter {pixel, 0xFFFFFFFF, 0}, a packet of pixels at a time.
  for (int k0 = 0; k0 < npx; k0 += kPacketSize) {
    uint32_t ctr[4][kPacketSize], out[4][kPacketSize];
    for (int i = 0; i < kPacketSize; ++i) {
      const uint64_t pix = pixelKey(t, std::min(k0 + i, npx - 1));
      ctr[0][i] = static_cast<uint32_t>(pix);
      ctr[1][i] = static_cast<uint32_t>(pix >> 32);
      ctr[2][i] = 0xFFFFFFFFu;
      ctr[3][i] = stream;
    }
    philox4x32x10Lanes(ctr, static_cast<uint32_t>(seed_), static_cast<uint32_t>(seed_ >> 32), out);
    for (int i = 0; i < kPacketSize && k0 + i < npx; ++i) {
      rotation[k0 + i] = out[0][i] % cells;
      rotation[npx + k0 + i] = out[1][i] % cells;
      rotation[2 * npx + k0 + i] = out[2][i] % cells;
    }
  }
}

void CameraRayGenerator::fill(const Tile& t, int k0, int s, const uint32_t* rotation, CameraPacket& cp, uint32_t stream,
                              int indexBase) const {
  constexpr int N = kPacketSize;
  const int tw = t.width(), npx = t.pixels();
  const uint32_t cells = static_cast<uint32_t>(strataX_ * strataY_);
  // Embree writes only tfar and the hit; the other ray fields keep their initial values.
  for (int i = 0; i < N; ++i) {
    cp.rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
    cp.rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    cp.rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  cp.lanes = std::min(N, npx - k0);
  // Pixel coordinates of the lanes, stepping along the tile's rows (no divisions per lane).
  // Masked lanes past the tile only feed the RNG counter.
  double x[N], y[N];
  int row[N];  // the lanes' image rows, before the jitter (a rolling shutter's row times)
  {
    int xi = t.x0 + k0 % tw, yi = t.y0 + k0 / tw;
    for (int i = 0; i < N; ++i) {
      x[i] = xi;
      y[i] = yi;
      row[i] = yi;
      cp.pixel[i] = camera_.pixels().keyOf(xi, yi);
      if (++xi == t.x1) {
        xi = t.x0;
        ++yi;
      }
    }
  }
  double lu[N], lv[N];
  cp.sobol = sobol_;
  if (sobol_) {
    // Each lane's Sobol point: pixel (dimension 0), aperture (1), time (2).
    const uint32_t sample = static_cast<uint32_t>(s - indexBase);
    cp.sobolSample = sample;
    for (int i = 0; i < N; ++i) {
      const uint64_t key = Sampler::sobolKey(seed_, cp.pixel[i], sample, stream);
      cp.sobolKey[i] = key;
      const glm::dvec2 u = Sampler::sobol2D(key, sample, 0);
      x[i] += (u.x - 0.5) * activeSide_;
      y[i] += (u.y - 0.5) * activeSide_;
    }
    if (camera_.samplesAperture()) {
      for (int i = 0; i < N; ++i) {
        const glm::dvec2 u = Sampler::sobol2D(cp.sobolKey[i], sample, 1);
        lu[i] = u.x;
        lv[i] = u.y;
      }
    }
    double tu[N];
    if (timing_)
      for (int i = 0; i < N; ++i) tu[i] = Sampler::sobol1D(cp.sobolKey[i], sample, 2);
    finishRays(row, x, y, lu, lv, tu, cp);
    return;
  }
  // The first random block of every lane in one vectorised Philox call.
  uint32_t ctr[4][N];
  for (int i = 0; i < N; ++i) {
    ctr[0][i] = static_cast<uint32_t>(cp.pixel[i]);
    ctr[1][i] = static_cast<uint32_t>(cp.pixel[i] >> 32);
    ctr[2][i] = static_cast<uint32_t>(s);
    ctr[3][i] = 0u;
  }
  philox4x32x10Lanes(ctr, static_cast<uint32_t>(seed_), static_cast<uint32_t>(seed_ >> 32), cp.block);
  for (int i = 0; i < N; ++i) {
    const int k = std::min(k0 + i, npx - 1);
    // Sample indices may run past the strata (a caller sizing them for fewer samples than it takes):
    // they take the strata again, rotated by their own stream.
    const uint32_t cell = (static_cast<uint32_t>(s) % cells + rotation[k]) % cells;
    const double sx = (cellX_[cell] + cp.block[0][i] * 0x1p-32) * invStrataX_;
    const double sy = (cellY_[cell] + cp.block[1][i] * 0x1p-32) * invStrataY_;
    // Samples cover the pixel's active area: a centred square of side √(fill factor).
    x[i] += (sx - 0.5) * activeSide_;
    y[i] += (sy - 0.5) * activeSide_;
  }
  if (camera_.samplesAperture()) {
    // Aperture samples are stratified too, in a stride through the cells that decorrelates
    // them from the pixel strata. A pinhole samples no aperture.
    const uint64_t step = static_cast<uint64_t>(s) * lensStride_ % cells;
    for (int i = 0; i < N; ++i) {
      const int k = std::min(k0 + i, npx - 1);
      uint32_t lensCell = static_cast<uint32_t>(step) + rotation[npx + k];
      if (lensCell >= cells) lensCell -= cells;
      lu[i] = (cellX_[lensCell] + cp.block[2][i] * 0x1p-32) * invStrataX_;
      lv[i] = (cellY_[lensCell] + cp.block[3][i] * 0x1p-32) * invStrataY_;
    }
  }
  double tu[N];
  if (timing_) {
    // Each ray's time within its row's exposure: strata of the exposure in a third stride
    // through the cells, jittered by a Philox block of its own (counter word 3 = 1), so that
    // the shading stream is the same as without a timing.
    uint32_t tctr[4][N], tout[4][N];
    for (int i = 0; i < N; ++i) {
      tctr[0][i] = ctr[0][i];
      tctr[1][i] = ctr[1][i];
      tctr[2][i] = ctr[2][i];
      tctr[3][i] = 1u;
    }
    philox4x32x10Lanes(tctr, static_cast<uint32_t>(seed_), static_cast<uint32_t>(seed_ >> 32), tout);
    const uint64_t step = static_cast<uint64_t>(s) * timeStride_ % cells;
    for (int i = 0; i < N; ++i) {
      const int k = std::min(k0 + i, npx - 1);
      uint32_t timeCell = static_cast<uint32_t>(step) + rotation[2 * npx + k];
      if (timeCell >= cells) timeCell -= cells;
      tu[i] = (timeCell + tout[0][i] * 0x1p-32) / cells;
    }
  }
  finishRays(row, x, y, lu, lv, tu, cp);
}

void CameraRayGenerator::finishRays(const int* row, const double* x, const double* y, const double* lu, const double* lv,
                                    const double* tu, CameraPacket& cp) const {
  constexpr int N = kPacketSize;
  camera_.generate<N>(x, y, lu, lv, cp.ox, cp.oy, cp.oz, cp.dx, cp.dy, cp.dz, cp.weight);
  // Off axis a pixel's solid angle falls as cos³θ (a pinhole's image plane), its width as cos^1.5.
  const glm::dvec3& axis = camera_.axis();
  for (int i = 0; i < N; ++i) {
    const double c = std::max(0.0, cp.dx[i] * axis.x + cp.dy[i] * axis.y + cp.dz[i] * axis.z);
    cp.spread[i] = static_cast<float>(stratumAngle_ * c * std::sqrt(c));
  }
  if (timing_) {
    for (int i = 0; i < N; ++i) cp.time[i] = timing_->rayTime(row[i], timing_->motionBlur ? tu[i] : 0.5);
    if (timing_->cameraMoves) {
      for (int i = 0; i < N; ++i) {
        const Pose d = timing_->cameraDelta(cp.time[i]);
        const glm::dvec3 o = d.point(glm::dvec3(cp.ox[i], cp.oy[i], cp.oz[i]));
        const glm::dvec3 v = d.q.rotate(glm::dvec3(cp.dx[i], cp.dy[i], cp.dz[i]));
        cp.ox[i] = static_cast<float>(o.x), cp.oy[i] = static_cast<float>(o.y), cp.oz[i] = static_cast<float>(o.z);
        cp.dx[i] = static_cast<float>(v.x), cp.dy[i] = static_cast<float>(v.y), cp.dz[i] = static_cast<float>(v.z);
      }
    }
  }
  for (int i = 0; i < N; ++i) {
    cp.rh.ray.time[i] = cp.time[i];
    cp.valid[i] = i < cp.lanes ? -1 : 0;
    cp.rh.ray.org_x[i] = cp.ox[i];
    cp.rh.ray.org_y[i] = cp.oy[i];
    cp.rh.ray.org_z[i] = cp.oz[i];
    cp.rh.ray.dir_x[i] = cp.dx[i];
    cp.rh.ray.dir_y[i] = cp.dy[i];
    cp.rh.ray.dir_z[i] = cp.dz[i];
  }
}

}  // namespace camsim
