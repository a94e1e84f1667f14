// The config's sensor section: the pixel array, a preset, the EMVA 1288 model's parameters, the noise switches.
#include "sim/config/sections.h"

#include <cmath>
#include <filesystem>

#include "core/input_file.h"
#include "core/units.h"
#include "sensor/qe_curves.h"
#include "sim/config/values.h"

namespace camsim::config {

namespace {

// qe: a spectrum for a mono sensor; {r, g, b} spectra (colour filter included) for a Bayer one.
void parseQe(const CNode& n, json& out, SensorDesc& sd) {
  const bool colour = sd.cfa != Cfa::Mono;
  if (!n.present()) {
    if (colour && sd.qe.size() != 3) sd.qe = genericColourQe();
    if (!colour && sd.qe.size() != 1) sd.qe = {genericMonoQe()};
    if (colour) out = {{"r", spectrumJson(sd.qe[0])}, {"g", spectrumJson(sd.qe[1])}, {"b", spectrumJson(sd.qe[2])}};
    else out = spectrumJson(sd.qe[0]);
    return;
  }
  if (!colour) {
    sd.qe = {parseSpectrum(n, out, SpectrumUse::Response)};
    return;
  }
  if (!n.y.IsMap() || !n.y["r"].IsDefined())
    n.fail("a Bayer sensor takes one QE curve per channel: {r: ..., g: ..., b: ...}");
  MapReader r(n, out);
  sd.qe.clear();
  for (const char* c : {"r", "g", "b"}) {
    const CNode ch = r.child(c);
    if (!ch.present()) ch.fail("required key is missing");
    sd.qe.push_back(parseSpectrum(ch, out[c], SpectrumUse::Response));
  }
  r.finish();
}

std::string findPreset(const CNode& c, const std::string& file, const Context& ctx) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // Found when something is there (a folder or a FIFO is then refused, with its reason).
  const auto there = [&](const fs::path& q) { return fs::exists(fs::symlink_status(q, ec)); };
  fs::path p(file);
  if (p.is_relative()) {
    const fs::path local = fs::path(ctx.baseDir) / p;
    // The source tree's configs/, then the installed copy (an installed camsim whose source
    // tree is gone).
    const fs::path shipped = fs::path(CAMSIM_CONFIG_DIR) / p, installed = fs::path(CAMSIM_INSTALLED_CONFIG_DIR) / p;
    if (there(local)) p = local;
    else if (there(shipped)) p = shipped;
    else if (there(installed)) p = installed;
    else c.fail(fmt::format("cannot open sensor preset '{}' (looked in '{}', '{}' and '{}')", file,
                            ctx.baseDir, CAMSIM_CONFIG_DIR, CAMSIM_INSTALLED_CONFIG_DIR));
  } else if (!there(p)) {
    c.fail(fmt::format("cannot open sensor preset '{}'", file));
  }
  return p.string();
}

// sensor.preset: a file of sensor keys (looked up beside the config, then in the shipped
// configs/) under this section.
void applyPreset(MapReader& r, ParseState& st) {
  const CNode preset = r.child("preset");
  if (preset.present()) {
    const std::string file = findPreset(preset, r.string("preset", ""), st.ctx);
    std::string text;
    try {
      text = readInputFile(file, kMaxTextFileBytes, "sensor preset");
    } catch (const InputFileError& e) {
      preset.fail(e.what());
    }
    const YAML::Node doc = loadYamlDocument(text, file);
    CNode top;
    top.y.reset(doc);
    top.ctx = &st.ctx;
    top.file = file;
    top.path = "sensor";
    top.fallback.line = top.fallback.column = 0;
    if (!doc.IsMap() || !doc["sensor"].IsDefined()) top.fail("a sensor preset holds one map, `sensor:`");
    for (auto it = doc.begin(); it != doc.end(); ++it)
      if (it->first.Scalar() != "sensor") {
        CNode k = top;
        k.y.reset(it->first);
        k.path = it->first.Scalar();
        k.fail("unknown key: a sensor preset holds only `sensor:`");
      }
    CNode base = top;
    for (auto it = doc.begin(); it != doc.end(); ++it) base.y.reset(it->second);
    // A preset chosen on the command line (--set sensor.preset=…) replaces the keys the
    // config's sensor section shares with it: `camsim render --set sensor.preset=X` gives
    // sensor X, not the config's sensor with X's leftovers. A preset written in the config
    // is a base that the keys beside it override.
    r.setBase(base, preset.source >= 0);
  }
}

// The pixel array: resolution, pitch (or the sensor's size), fill factor, region of interest.
void parsePixelArray(MapReader& r, json& out, PixelArray& f, ParseState& st) {
  const CNode res = r.child("resolution_px");
  if (res.present()) st.resolution = res;
  std::array<double, 2> wh = {static_cast<double>(f.width), static_cast<double>(f.height)};
  if (res.present()) {
    if (!res.y.IsSequence() || res.y.size() != 2) res.fail("expected [width, height]");
    for (int i = 0; i < 2; ++i) {
      CNode e = res;
      e.y.reset(res.y[i]);
      e.path = fmt::format("{}[{}]", res.path, i);
      wh[i] = static_cast<double>(MapReader::toInteger(e, 1, 65536));
    }
  }
  f.width = static_cast<int>(wh[0]);
  f.height = static_cast<int>(wh[1]);
  out["resolution_px"] = {f.width, f.height};
  const CNode pitch = r.child("pixel_pitch_um");
  const CNode size = r.child("sensor_size_mm");
  if (pitch.present() && size.present()) size.fail("give pixel_pitch_um or sensor_size_mm, not both");
  if (size.present()) {
    const auto s = r.vector<2>("sensor_size_mm", {0, 0}, Range{1e-3, 1e6, false, false, "1 µm to 1 km"});
    f.pitchX_m = units::mmToM(s[0]) / f.width;
    f.pitchY_m = units::mmToM(s[1]) / f.height;
  } else {
    const double p = r.number("pixel_pitch_um", f.pitchX_m * 1e6, Range{1e-3, 1e5, true, false});
    f.pitchX_m = f.pitchY_m = units::umToM(p);
  }
  f.fillFactor = r.number("fill_factor", f.fillFactor, Range{0.0, 1.0, true, false});
  const CNode roi = r.child("roi_px");
  if (roi.present()) {
    if (!roi.y.IsSequence() || roi.y.size() != 4) roi.fail("expected [x0, y0, width, height] in pixels");
    long long v[4];
    for (int i = 0; i < 4; ++i) {
      CNode e = roi;
      e.y.reset(roi.y[i]);
      e.path = fmt::format("{}[{}]", roi.path, i);
      v[i] = MapReader::toInteger(e, i < 2 ? 0 : 1, 65536);
    }
    if (v[0] + v[2] > f.width || v[1] + v[3] > f.height)
      roi.fail(fmt::format("[{}, {}, {}, {}] does not fit the {}×{} sensor", v[0], v[1], v[2], v[3], f.width, f.height));
    f.roiX0 = static_cast<int>(v[0]);
    f.roiY0 = static_cast<int>(v[1]);
    f.roiWidth = static_cast<int>(v[2]);
    f.roiHeight = static_cast<int>(v[3]);
    out["roi_px"] = {v[0], v[1], v[2], v[3]};
    st.roi = roi;
  } else {
    out["roi_px"] = "full";
  }
}

}  // namespace

void parseSensorSection(const CNode& n, json& out, PixelArray& f, SensorDesc& sd, bool& enabled, ParseState& st) {
  MapReader r(n, out);
  applyPreset(r, st);
  enabled = r.boolean("enabled", enabled);
  parsePixelArray(r, out, f, st);

  // The camera's name in raw files (DNG Model), then the sensor model (EMVA 1288 linear camera).
  {
    const CNode m = r.child("model");
    sd.model = r.string("model", sd.model);
    if (sd.model.empty() || sd.model.size() > 120) m.fail("expected a name of 1 to 120 characters");
  }
  sd.exposureTime_s = 1e-3 * r.number("exposure_time_ms", sd.exposureTime_s * 1e3, Range{0.0, 1e6, true, false});
  const CNode cfaNode = r.child("cfa");
  const std::string cfa = r.choice("cfa", cfaName(sd.cfa), {"mono", "RGGB", "BGGR", "GRBG", "GBRG"});
  sd.cfa = cfa == "mono" ? Cfa::Mono : cfa == "RGGB" ? Cfa::RGGB : cfa == "BGGR" ? Cfa::BGGR
           : cfa == "GRBG" ? Cfa::GRBG : Cfa::GBRG;
  if (sd.cfa != Cfa::Mono && (f.width % 2 || f.height % 2))
    cfaNode.fail(fmt::format("a 2×2 {} pattern does not tile a {}×{} sensor: both sides must be even", cfa, f.width, f.height));
  if (sd.cfa != Cfa::Mono && st.roi && (f.roiWidth % 2 || f.roiHeight % 2))
    st.roi->fail(fmt::format("a {} sensor's region of interest needs an even width and height", cfa));
  parseQe(r.child("qe"), out["qe"], sd);
  spectrumKey(r.child("ir_cut"), out["ir_cut"], SpectrumUse::Response, sd.irCut);
  sd.darkCurrent_e_per_s = r.number("dark_current_e_per_s", sd.darkCurrent_e_per_s, Range{0.0, 1e9, false, false, "10⁹ e⁻/s fills any full well in 1 ms"});
  sd.darkReferenceTemperature_C = r.number("dark_reference_temperature_C", sd.darkReferenceTemperature_C, Range{-273.15, 500.0});
  sd.darkDoublingTemperature_C = r.number("dark_doubling_temperature_K", sd.darkDoublingTemperature_C, Range{0.1, 100.0});
  sd.temperature_C = r.number("temperature_C", sd.temperature_C, Range{-273.15, 500.0});
  sd.readNoise_e = r.number("read_noise_e", sd.readNoise_e, kNoise_e);
  sd.readNoiseTukey = r.choice("read_noise_shape", sd.readNoiseTukey ? "tukey_lambda" : "gaussian",
                               {"gaussian", "tukey_lambda"}) == "tukey_lambda";
  sd.tukeyLambda = r.number("tukey_lambda", sd.tukeyLambda, Range{-0.45, 10.0});
  sd.readNoisePostGain_e = r.number("read_noise_post_gain_e", sd.readNoisePostGain_e, kNoise_e);
  sd.nonlinearity = 0.01 * r.number("nonlinearity_at_full_well_percent", sd.nonlinearity * 100.0,
                                    Range{0.0, 50.0, false, true, "below 50 % the response still rises up to the full well"});
  sd.rowNoise_e = r.number("row_noise_e", sd.rowNoise_e, kNoise_e);
  sd.columnNoise_e = r.number("column_noise_e", sd.columnNoise_e, kNoise_e);
  sd.dsnu_e = r.number("dsnu_e", sd.dsnu_e, kNoise_e);
  sd.prnu = 0.01 * r.number("prnu_percent", sd.prnu * 100.0, Range{0.0, 100.0});
  sd.fullWell_e = r.number("full_well_e", sd.fullWell_e, Range{0.0, 1e12, true, false});
  sd.systemGain_DN_per_e = r.number("system_gain_DN_per_e", sd.systemGain_DN_per_e, Range{0.0, 1e6, true, false});
  sd.analogueGain = r.number("analogue_gain", sd.analogueGain, Range{1.0, 1e4});
  sd.adcBits = static_cast<int>(r.integer("adc_bits", sd.adcBits, 1, 16));
  const CNode blackNode = r.child("black_level_DN");
  sd.blackLevel_DN = r.number("black_level_DN", sd.blackLevel_DN, Range{0.0, 65535.0, false, false, "below 2^adc_bits (checked)"});
  if (sd.blackLevel_DN > std::ldexp(1.0, sd.adcBits) - 1.0)
    blackNode.fail(fmt::format("above the largest code of a {}-bit ADC", sd.adcBits));
  sd.seed = static_cast<uint64_t>(r.integer("seed", static_cast<long long>(sd.seed), 0, std::numeric_limits<long long>::max()));
  if (r.child("frame_seed").present())
    sd.frameSeed = static_cast<uint64_t>(r.integer("frame_seed", 0, 0, std::numeric_limits<long long>::max()));
  else
    out["frame_seed"] = "render.seed";
  {
    // Crosstalk: a 3×3 kernel for every site, or per Bayer site {r, gr, gb, b}; each sums to 1.
    const CNode ct = r.child("crosstalk");
    auto kernel = [&](const CNode& k, json& o) {
      if (!k.y.IsSequence() || k.y.size() != 3)
        k.fail("expected a 3×3 kernel: three rows of three fractions [[..], [.., centre, ..], [..]]");
      std::array<double, 9> v{};
      o = json::array();
      for (int row = 0; row < 3; ++row) {
        CNode e = k;
        e.y.reset(k.y[row]);
        e.path = fmt::format("{}[{}]", k.path, row);
        const auto three = MapReader::toVector<3>(e, Range{0.0, 1.0, false, false, "a fraction of the charge"});
        for (int c = 0; c < 3; ++c) v[row * 3 + c] = three[c];
        o.push_back(three);
      }
      double sum = 0.0;
      for (double x : v) sum += x;
      if (std::abs(sum - 1.0) > 1e-6)
        k.fail(fmt::format("the fractions sum to {:.9g}: crosstalk moves charge, so they must sum to 1", sum));
      return v;
    };
    sd.crosstalk.clear();
    if (ct.present() && ct.y.IsMap()) {
      if (sd.cfa == Cfa::Mono) ct.fail("a mono sensor takes one 3×3 kernel, not one per Bayer site");
      MapReader cr(ct, out["crosstalk"]);
      for (const char* site : {"r", "gr", "gb", "b"}) {
        const CNode k = cr.child(site);
        if (!k.present()) k.fail("required key is missing: the kernel of this Bayer site");
        sd.crosstalk.push_back(kernel(k, out["crosstalk"][site]));
      }
      cr.finish();
    } else if (ct.present() && !ct.y.IsNull()) {
      sd.crosstalk.push_back(kernel(ct, out["crosstalk"]));
    } else {
      out["crosstalk"] = "off";
    }
  }
  {
    // Pixel defects: rates of hot, dead and stuck pixels (their sum at most 1).
    constexpr Range kPixelFraction{0.0, 1.0, false, false, "a fraction of the pixels"};
    const CNode dn = r.child("defects");
    MapReader dr(dn, out["defects"]);
    auto& df = sd.defects;
    df.hotFraction = dr.number("hot_fraction", df.hotFraction, kPixelFraction);
    df.deadFraction = dr.number("dead_fraction", df.deadFraction, kPixelFraction);
    df.stuckFraction = dr.number("stuck_fraction", df.stuckFraction, kPixelFraction);
    df.hotDarkCurrent_e_per_s = dr.number("hot_dark_current_e_per_s", df.hotDarkCurrent_e_per_s, Range{0.0, 1e9, false, false, "10⁹ e⁻/s fills any full well in 1 ms"});
    const CNode sdn = dr.child("stuck_DN");
    if (sdn.present()) df.stuckDN = dr.number("stuck_DN", 0.0, Range{0.0, 65535.0, false, false, "a code of the ADC (checked)"});
    else out["defects"]["stuck_DN"] = "top code";
    if (df.stuckDN > std::ldexp(1.0, sd.adcBits) - 1.0)
      sdn.fail(fmt::format("above the largest code of a {}-bit ADC", sd.adcBits));
    if (df.hotFraction + df.deadFraction + df.stuckFraction > 1.0)
      dn.fail("hot_fraction + dead_fraction + stuck_fraction exceeds 1");
    dr.finish();
  }
  {
    // Readout timing: the shutter and the line time (or the whole frame's readout time).
    const CNode rn = r.child("readout");
    MapReader rr(rn, out["readout"]);
    auto& ro = sd.readout;
    ro.rolling = rr.choice("shutter", ro.rolling ? "rolling" : "global", {"global", "rolling"}) == "rolling";
    const CNode lt = rr.child("line_time_us"), tt = rr.child("total_time_ms");
    if (lt.present() && tt.present()) tt.fail("give line_time_us or total_time_ms, not both");
    const int rows = f.hasRoi() ? f.roiHeight : f.height;
    if (tt.present()) {
      const double total = 1e-3 * rr.number("total_time_ms", 0.0, Range{0.0, 1e6, false, false, "up to 1000 s"});
      ro.lineTime_s = total / rows;
      out["readout"]["line_time_us"] = ro.lineTime_s * 1e6;
    } else {
      ro.lineTime_s = 1e-6 * rr.number("line_time_us", ro.lineTime_s * 1e6, Range{0.0, 1e6, false, false, "up to 1 s per row"});
      out["readout"]["total_time_ms"] = ro.lineTime_s * rows * 1e3;
    }
    if (ro.rolling && !(ro.lineTime_s > 0.0))
      (lt.present() ? lt : rn).fail("a rolling shutter needs a line time: give line_time_us or total_time_ms (> 0)");
    rr.finish();
  }
  {
    MapReader nr(r.child("noise"), out["noise"]);
    auto& sw = sd.noise;
    sw.shot = nr.boolean("shot", sw.shot);
    sw.dark = nr.boolean("dark_current", sw.dark);
    sw.read = nr.boolean("read", sw.read);
    sw.rowColumn = nr.boolean("row_column", sw.rowColumn);
    sw.dsnu = nr.boolean("dsnu", sw.dsnu);
    sw.prnu = nr.boolean("prnu", sw.prnu);
    sw.fullWell = nr.boolean("full_well", sw.fullWell);
    nr.finish();
  }
  r.finish();
}

}  // namespace camsim::config
