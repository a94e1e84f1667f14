#include "sim/dng.h"

#include <tiffio.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <vector>

#include "core/photometry.h"
#include "generated/version.h"
#include "sim/errors.h"

namespace camsim {

namespace {

// TIFF/EP's CFA colour codes (0 red, 1 green, 2 blue) of the 2×2 pattern, row by row.
std::array<uint8_t, 4> cfaCodes(Cfa c) {
  switch (c) {
    case Cfa::RGGB: return {0, 1, 1, 2};
    case Cfa::BGGR: return {2, 1, 1, 0};
    case Cfa::GRBG: return {1, 0, 2, 1};
    case Cfa::GBRG: return {1, 2, 0, 1};
    case Cfa::Mono: break;
  }
  return {0, 0, 0, 0};
}

// Closes the file on every path; a failed write removes nothing itself (the output folder is
// staged and discarded as a whole).
struct TiffFile {
  TIFF* t = nullptr;
  ~TiffFile() {
    if (t) TIFFClose(t);
  }
};

void require(bool ok, const std::string& path, const char* what) {
  if (!ok) throw RunError(fmt::format("cannot write '{}': libtiff failed to {}", path, what));
}

}  // namespace

void writeDng(const std::string& path, const RawFrame& raw, const DngDescription& d) {
  if (raw.width <= 0 || raw.height <= 0 || raw.dn.size() != static_cast<size_t>(raw.width) * raw.height)
    throw RunError(fmt::format("cannot write '{}': the raw frame is empty", path));
  TiffFile f;
  f.t = TIFFOpen(path.c_str(), "w");
  require(f.t != nullptr, path, "open the file");
  TIFF* t = f.t;
  const bool mono = d.cfa == Cfa::Mono;
  const uint32_t W = static_cast<uint32_t>(raw.width), H = static_cast<uint32_t>(raw.height);
  const std::string unique = "camsim " + d.model;
  bool ok = TIFFSetField(t, TIFFTAG_SUBFILETYPE, 0) && TIFFSetField(t, TIFFTAG_IMAGEWIDTH, W) &&
            TIFFSetField(t, TIFFTAG_IMAGELENGTH, H) && TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 16) &&
            TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 1) && TIFFSetField(t, TIFFTAG_COMPRESSION, COMPRESSION_NONE) &&
            TIFFSetField(t, TIFFTAG_PHOTOMETRIC, mono ? PHOTOMETRIC_MINISBLACK : PHOTOMETRIC_CFA) &&
            TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG) && TIFFSetField(t, TIFFTAG_ORIENTATION, ORIENTATION_TOPLEFT) &&
            TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, std::max<uint32_t>(1, std::min<uint32_t>(H, (1u << 20) / (2 * W) + 1))) &&
            TIFFSetField(t, TIFFTAG_MAKE, "camsim") && TIFFSetField(t, TIFFTAG_MODEL, d.model.c_str()) &&
            TIFFSetField(t, TIFFTAG_SOFTWARE, "camsim " CAMSIM_VERSION) &&
            TIFFSetField(t, TIFFTAG_UNIQUECAMERAMODEL, unique.c_str());
  const uint8_t version[4] = {1, 4, 0, 0}, backward[4] = {1, 3, 0, 0};
  ok = ok && TIFFSetField(t, TIFFTAG_DNGVERSION, version) && TIFFSetField(t, TIFFTAG_DNGBACKWARDVERSION, backward);
  if (!mono) {
    const uint16_t dim[2] = {2, 2};
    const std::array<uint8_t, 4> codes = cfaCodes(d.cfa);
    const uint8_t planes[3] = {0, 1, 2};
    ok = ok && TIFFSetField(t, TIFFTAG_CFAREPEATPATTERNDIM, dim) && TIFFSetField(t, TIFFTAG_CFAPATTERN, 4, codes.data()) &&
         TIFFSetField(t, TIFFTAG_CFAPLANECOLOR, 3, planes) && TIFFSetField(t, TIFFTAG_CFALAYOUT, 1);
    float cm[9], neutral[3];
    for (int r = 0; r < 3; ++r) {
      neutral[r] = static_cast<float>(d.asShotNeutral[r]);
      for (int c = 0; c < 3; ++c) cm[3 * r + c] = static_cast<float>(d.xyzToCamera[r][c]);
    }
    ok = ok && TIFFSetField(t, TIFFTAG_COLORMATRIX1, 9, cm) && TIFFSetField(t, TIFFTAG_CALIBRATIONILLUMINANT1, 21) &&
         TIFFSetField(t, TIFFTAG_ASSHOTNEUTRAL, 3, neutral);
  }
  const uint16_t blackDim[2] = {1, 1};
  const float black = static_cast<float>(d.blackLevel_DN);
  const uint32_t white = static_cast<uint32_t>((1u << raw.bits) - 1u);
  ok = ok && TIFFSetField(t, TIFFTAG_BLACKLEVELREPEATDIM, blackDim) && TIFFSetField(t, TIFFTAG_BLACKLEVEL, 1, &black) &&
       TIFFSetField(t, TIFFTAG_WHITELEVEL, 1, &white);
  // A placeholder for the EXIF directory's offset, set once that directory is written.
  ok = ok && TIFFSetField(t, TIFFTAG_EXIFIFD, static_cast<uint64_t>(0));
  require(ok, path, "set the DNG tags");
  std::vector<uint16_t> row(W);
  for (uint32_t y = 0; y < H; ++y) {
    std::copy_n(raw.dn.begin() + static_cast<ptrdiff_t>(y) * W, W, row.begin());
    require(TIFFWriteScanline(t, row.data(), y, 0) == 1, path, "write the image");
  }
  require(TIFFWriteDirectory(t) == 1, path, "write the main directory");
  require(TIFFCreateEXIFDirectory(t) == 0, path, "create the EXIF directory");
  const uint8_t exifVersion[4] = {'0', '2', '3', '0'};
  // The gain has no EXIF tag of its own: the ISO speed it gives, and the words in UserComment
  // (ASCII, after its 8-byte character code). No ImageDescription: dcraw reads 512 bytes there.
  std::string comment = std::string("ASCII\0\0\0", 8) + d.description;
  ok = TIFFSetField(t, EXIFTAG_EXIFVERSION, exifVersion) && TIFFSetField(t, EXIFTAG_EXPOSURETIME, d.exposureTime_s) &&
       TIFFSetField(t, EXIFTAG_USERCOMMENT, static_cast<int>(comment.size()), comment.data());
  if (d.isoSpeed > 0) {
    const uint16_t iso16 = static_cast<uint16_t>(std::clamp(std::lround(d.isoSpeed), 1L, 65535L));
    ok = ok && TIFFSetField(t, EXIFTAG_ISOSPEEDRATINGS, 1, &iso16) && TIFFSetField(t, EXIFTAG_SENSITIVITYTYPE, 3) &&
         TIFFSetField(t, EXIFTAG_ISOSPEED, static_cast<uint32_t>(std::lround(d.isoSpeed)));
  }
  require(ok, path, "set the EXIF tags");
  uint64_t exifOffset = 0;
  require(TIFFWriteCustomDirectory(t, &exifOffset) == 1, path, "write the EXIF directory");
  require(TIFFSetDirectory(t, 0) == 1, path, "return to the main directory");
  require(TIFFSetField(t, TIFFTAG_EXIFIFD, exifOffset) == 1, path, "point to the EXIF directory");
  require(TIFFRewriteDirectory(t) == 1, path, "rewrite the main directory");
  TIFFClose(t);
  f.t = nullptr;
}

double saturationIsoSpeed(const Sensor& sensor, const WavelengthGrid& g) {
  const SensorDesc& sd = sensor.desc();
  // D65 band powers scaled to 1 lx (E_v = Σ photopic weight × band irradiance).
  const BandValues d65 = Spectrum(Spectrum::CieD65{}).bandAverages(g), photopic = photopicWeights(g);
  std::vector<double> power(g.bands());
  double lux = 0.0;
  for (int b = 0; b < g.bands(); ++b) {
    power[b] = d65[b] * (g.upper_nm(b) - g.lower_nm(b));
    lux += photopic[b] * power[b];
  }
  if (!(lux > 0.0) || !(sd.exposureTime_s > 0.0)) return 0.0;
  double perLuxSecond = 0.0;  // the most sensitive channel's electrons per lx·s
  for (const BandValues& w : sensor.electronsPerIrradiance()) {
    double e = 0.0;
    for (int b = 0; b < g.bands(); ++b) e += power[b] / lux * w[b];
    perLuxSecond = std::max(perLuxSecond, e / sd.exposureTime_s);
  }
  const double topCharge = (std::ldexp(1.0, sd.adcBits) - 1.0 - sd.blackLevel_DN) / sd.K();
  const double saturation_e = std::min(sd.fullWell_e, topCharge);
  if (!(perLuxSecond > 0.0) || !(saturation_e > 0.0)) return 0.0;
  return 78.0 * perLuxSecond / saturation_e;
}

DngDescription dngDescription(const Sensor& sensor, const WavelengthGrid& grid, const ColourRendering& cr) {
  const SensorDesc& sd = sensor.desc();
  DngDescription d;
  d.cfa = sensor.frameCfa();
  d.blackLevel_DN = sd.blackLevel_DN;
  d.exposureTime_s = sd.exposureTime_s;
  d.analogueGain = sd.analogueGain;
  d.isoSpeed = saturationIsoSpeed(sensor, grid);
  d.model = sd.model;
  d.description = fmt::format("camsim raw frame: exposure {:g} s, analogue gain {:g}, K {:g} DN/e-, black level {:g} DN, {} bits",
                              sd.exposureTime_s, sd.analogueGain, sd.K(), sd.blackLevel_DN, sd.adcBits);
  if (d.cfa == Cfa::Mono) return d;
  // camera(raw) = diag(1/g) · camera(balanced); camera(balanced) = M⁻¹ · sRGB; sRGB = T · XYZ
  // with T IEC 61966-2-1's XYZ → linear sRGB.
  const double T[3][3] = {{3.2406, -1.5372, -0.4986}, {-0.9689, 1.8758, 0.0415}, {0.0557, -0.2040, 1.0570}};
  const auto& M = cr.cameraToSrgb;
  const double det = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                     M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
  if (!(std::abs(det) > 1e-12)) throw RunError("raw.dng: the colour matrix is singular");
  double inv[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      inv[r][c] = (M[r1][c1] * M[r2][c2] - M[r1][c2] * M[r2][c1]) / det;
    }
  std::array<std::array<double, 3>, 3> cm{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double s = 0.0;
      for (int k = 0; k < 3; ++k) s += inv[r][k] * T[k][c];
      cm[r][c] = s / cr.whiteBalance[r];
    }
  // The least-squares matrix maps D65's white near, not onto, the camera's neutral; raw
  // converters derive their white balance for the calibration illuminant from ColorMatrix1, so
  // each row is scaled to map the white (D65, Y = 1) exactly onto the neutral the sensor's
  // response gives (AsShotNeutral), whose largest value is 1 (Adobe's scale).
  const double white[3] = {0.95047, 1.0, 1.08883};
  double peak = 0.0;
  for (int c = 0; c < 3; ++c) peak = std::max(peak, 1.0 / cr.whiteBalance[c]);
  for (int r = 0; r < 3; ++r) {
    d.asShotNeutral[r] = 1.0 / cr.whiteBalance[r] / peak;
    const double v = cm[r][0] * white[0] + cm[r][1] * white[1] + cm[r][2] * white[2];
    if (!(v > 0.0)) throw RunError("raw.dng: the colour matrix maps white to no signal in a channel");
    for (double& x : cm[r]) x *= d.asShotNeutral[r] / v;
  }
  d.xyzToCamera = cm;
  return d;
}

}  // namespace camsim
