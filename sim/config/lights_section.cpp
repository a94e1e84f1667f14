// The config's lights: point, spot, directional, sphere and rectangle area lights, the environment; radiometric or photometric.
#include "sim/config/sections.h"

#include "core/units.h"
#include "core/photometry.h"
#include "scene/light_units.h"
#include "scene/sky.h"
#include "sim/config/values.h"
#include "sim/exr_io.h"

#include <cmath>
#include <optional>

namespace camsim::config {

namespace {

constexpr Range kRadiance{0.0, 1e12, false, false, "float accumulation; beyond any real source"};

// {file, rotate_deg}: an EXR of R, G, B (or Y) channels, linear, ≥ 0 and finite.
std::shared_ptr<const EnvironmentMapDesc> parseEnvironmentMap(const CNode& n, json& out, double memoryLimit_MiB) {
  MapReader r(n, out);
  const CNode f = r.child("file");
  if (!f.present()) f.fail("required key is missing: an equirectangular OpenEXR file (R, G, B or Y)");
  const std::string path = resolvePath(f, r.string("file", ""));
  auto m = std::make_shared<EnvironmentMapDesc>();
  m->rotate_rad = units::degToRad(r.number("rotate_deg", 0.0, Range{-360.0, 360.0}));
  m->importance = r.choice("sampling", "importance", {"importance", "uniform"}) == "importance";
  r.finish();
  ExrChannels c;
  try {
    c = readExr(path, memoryLimit_MiB);
  } catch (const std::exception& e) {
    f.fail(e.what());
  }
  const bool rgb = c.channels.count("R") && c.channels.count("G") && c.channels.count("B");
  if (!rgb && !c.channels.count("Y")) f.fail(fmt::format("{} has no R, G, B or Y channels", path));
  if (c.width < 2 || c.height < 1) f.fail(fmt::format("{} is {}×{} px: a map is at least 2×1", path, c.width, c.height));
  m->width = c.width;
  m->height = c.height;
  const size_t texels = static_cast<size_t>(c.width) * c.height;
  m->rgb.resize(texels * 3);
  const char* names[3] = {"R", "G", "B"};
  for (int ch = 0; ch < 3; ++ch) {
    const std::vector<float>& v = c.channels.at(rgb ? names[ch] : "Y");
    for (size_t i = 0; i < texels; ++i) {
      if (!(v[i] >= 0.0f) || !std::isfinite(v[i]))
        f.fail(fmt::format("{}: pixel ({}, {}) of channel {} is {}: a radiance map holds finite values ≥ 0", path,
                           i % c.width, i / c.width, rgb ? names[ch] : "Y", v[i]));
      m->rgb[i * 3 + ch] = v[i];
    }
  }
  double total = 0.0;
  for (float v : m->rgb) total += v;
  if (!(total > 0.0)) f.fail(fmt::format("{} is black: an environment map needs some radiance", path));
  return m;
}

// type: sky (Preetham et al. 1999): the environment `d` becomes the sky; with `sun: true` (the
// default) the sun's disc, of the model's transmitted spectrum, is returned as a directional light.
std::optional<LightDesc> parseSky(const CNode& l, MapReader& r, LightDesc& d, const ParseState& st) {
  d.type = LightDesc::Type::Environment;
  auto k = std::make_shared<SkyDesc>();
  const double elevation = units::degToRad(r.number("sun_elevation_deg", Range{0.0, 90.0, false, false, "the model holds for a sun above the horizon"}));
  const double azimuth = units::degToRad(r.number("sun_azimuth_deg", 0.0, Range{-360.0, 360.0}));
  k->toSun = {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};
  k->turbidity = r.number("turbidity", 3.0, Range{sky::kMinTurbidity, sky::kMaxTurbidity, false, false,
                                                  "Preetham et al.'s fit: 2 is very clear, 10 hazy"});
  k->groundAlbedo = r.number("ground_albedo", 0.0, Range{0.0, 1.0});
  const bool withSun = r.boolean("sun", true);
  k->groundSeesSun = withSun;
  k->importance = r.choice("sampling", "importance", {"importance", "uniform"}) == "importance";
  // The model's tables cover 380–800 nm. An automatic grid follows the sky's spectra, which end
  // there (its last band may reach past 800 nm, where the sky and sun are dark).
  const double lo = st.ctx.minNm, hi = st.ctx.maxNm;
  if (lo < sky::kMin_nm - 1e-9 || hi > sky::kMax_nm + 1e-9)
    r.child("type").fail(fmt::format("the sky model covers {}–{} nm but render.wavelength_min_nm … wavelength_max_nm is {}–{} nm: "
                                     "set the grid within it", sky::kMin_nm, sky::kMax_nm, lo, hi));
  // For metadata and the automatic grid: the zenith's spectrum and its radiance over the
  // reference range.
  try {
    const sky::Preetham model(k->turbidity, k->toSun);
    double x, y, Y, m1, m2;
    model.xyY({0.0, 0.0, 1.0}, x, y, Y);
    sky::daylightWeights(x, y, m1, m2);
    Spectrum::Tabulated z;
    for (double nm = sky::kMin_nm; nm <= sky::kMax_nm + 1e-9; nm += 5.0) {
      z.nm.push_back(nm);
      z.value.push_back(std::max(0.0, sky::daylightComponent(0).eval(nm) + m1 * sky::daylightComponent(1).eval(nm) +
                                          m2 * sky::daylightComponent(2).eval(nm)));
    }
    d.spectrum = Spectrum(z);
    const double K = luminousEfficacy_lmPerW(d.spectrum, lo, hi);
    d.radiance_W_per_sr_m2 = Y / K;
  } catch (const std::exception& e) {
    l.fail(e.what());
  }
  d.sky = k;
  if (!withSun) return std::nullopt;
  LightDesc sun;
  sun.name = d.name + "_sun";
  sun.type = LightDesc::Type::Directional;
  sun.direction = -k->toSun;
  sun.angularDiameter_rad = sky::kSunAngularDiameter_rad;
  sun.spectrum = sky::sunIrradiance(k->turbidity, units::kPi / 2.0 - elevation);
  sun.irradiance_W_per_m2 = sun.spectrum.integral(lo, hi);
  return sun;
}

}  // namespace

void parseLightsSection(const CNode& n, json& out, SceneDesc& scene, ParseState& st) {
  out = json::array();
  if (!n.present() || n.y.IsNull()) return;
  if (!n.y.IsSequence()) n.fail("expected a list of lights");
  bool haveEnv = false;
  std::vector<LightDesc> sunLights;
  for (size_t i = 0; i < n.y.size(); ++i) {
    const CNode l = childOf(n, std::to_string(i), n.y[i]);
    json& lj = out.emplace_back(json::object());
    MapReader r(l, lj);
    LightDesc d;
    d.name = r.string("name", fmt::format("light{}", i));
    const CNode typeNode = r.child("type");
    const std::string type =
        r.choice("type", "", {"point", "spot", "directional", "sphere", "rectangle", "environment", "sky"});
    spectrumKey(r.child("spectrum"), lj["spectrum"], SpectrumUse::Emission, d.spectrum);
    namespace lu = light_units;
    if (type == "point" || type == "spot") {
      d.type = type == "point" ? LightDesc::Type::Point : LightDesc::Type::Spot;
      d.position_m = v3(r.vector<3>("position_m", a3(d.position_m), kCoordinate_m));
      double solidAngle = lu::pointSolidAngle_sr();  // flux per unit intensity
      if (d.type == LightDesc::Type::Spot) {
        d.direction = unitVector(r, "direction", d.direction);
        const CNode inner = r.child("inner_angle_deg");
        const double innerDeg = r.number("inner_angle_deg", d.innerAngle_rad * 180.0 / units::kPi, Range{0.0, 180.0});
        const double outerDeg =
            r.number("outer_angle_deg", d.outerAngle_rad * 180.0 / units::kPi, Range{0.0, 180.0, true, false});
        if (innerDeg >= outerDeg) inner.fail("must be less than outer_angle_deg");
        d.innerAngle_rad = units::degToRad(innerDeg);
        d.outerAngle_rad = units::degToRad(outerDeg);
        solidAngle = lu::spotSolidAngle_sr(d.innerAngle_rad, d.outerAngle_rad);
      }
      const CNode dist = r.child("distance_m");
      const bool byIlluminance = r.child("illuminance_lux").present();
      double distance_m = 1.0;
      if (byIlluminance) {
        if (!dist.present()) dist.fail("illuminance_lux needs distance_m, where it is measured");
        distance_m = r.number("distance_m", kDistance_m);
      } else if (dist.present()) {
        dist.fail("distance_m goes with illuminance_lux only");
      }
      const Quantity q = exactlyOneOf(r, l, {"intensity_W_per_sr", "power_W", "intensity_cd", "power_lm", "illuminance_lux"});
      const double v = inWatts(q, q.key == "intensity_cd" || q.key == "power_lm" || q.key == "illuminance_lux", d.spectrum);
      d.intensity_W_per_sr = q.key == "power_W" || q.key == "power_lm" ? lu::intensityFromFlux(v, solidAngle)
                             : q.key == "illuminance_lux"             ? lu::intensityFromIlluminance(v, distance_m)
                                                                      : v;
    } else if (type == "directional") {
      d.type = LightDesc::Type::Directional;
      d.direction = unitVector(r, "direction", d.direction);
      // A disc of this angular diameter (the sun's 0.53°), or 0: a delta direction.
      d.angularDiameter_rad = units::degToRad(
          r.number("angular_diameter_deg", 0.0, Range{0.0, 20.0, false, false, "the sun is 0.53°; wider discs are area lights"}));
      const Quantity q = exactlyOneOf(r, l, {"irradiance_W_per_m2", "illuminance_lux"});
      d.irradiance_W_per_m2 = inWatts(q, q.key == "illuminance_lux", d.spectrum);
    } else if (type == "sphere" || type == "rectangle") {
      double area_m2;
      if (type == "sphere") {
        d.type = LightDesc::Type::SphereArea;
        d.position_m = v3(r.vector<3>("position_m", a3(d.position_m), kCoordinate_m));
        d.radius_m = r.number("radius_m", kSize_m);
        area_m2 = lu::sphereArea_m2(d.radius_m);
      } else {
        d.type = LightDesc::Type::RectArea;
        d.size_m = v2(r.vector<2>("size_m", a2(d.size_m), kSize_m));
        d.transform = parseTransform(r.child("transform"), lj["transform"]);
        const glm::dvec3 s = d.transform.scale;
        area_m2 = lu::rectangleArea_m2(d.size_m, s);
        if (s.z != s.x || s.y != s.x) r.child("transform").fail("an area light takes a uniform scale only");
        d.solidAngleSampling = r.choice("sampling", "solid_angle", {"solid_angle", "area"}) == "solid_angle";
      }
      const Quantity q = exactlyOneOf(r, l, {"radiance_W_per_sr_m2", "power_W", "luminance_cd_per_m2", "power_lm"});
      const double v = inWatts(q, q.key == "luminance_cd_per_m2" || q.key == "power_lm", d.spectrum);
      d.radiance_W_per_sr_m2 = q.key == "power_W" || q.key == "power_lm" ? lu::radianceFromFlux(v, area_m2) : v;
    } else if (type == "sky") {
      if (haveEnv) typeNode.fail("only one environment light (environment or sky) is allowed");
      haveEnv = true;
      if (r.has("spectrum")) r.child("spectrum").fail("the sky's spectrum follows from its colour: spectrum does not apply");
      if (std::optional<LightDesc> sun = parseSky(l, r, d, st)) sunLights.push_back(std::move(*sun));
    } else {
      d.type = LightDesc::Type::Environment;
      if (haveEnv) typeNode.fail("only one environment light (environment or sky) is allowed");
      haveEnv = true;
      if (const CNode mapNode = r.child("map"); mapNode.present()) {
        // An equirectangular map: its RGB gives the shape, radiance_W_per_sr_m2 its mean.
        d.map = parseEnvironmentMap(mapNode, lj["map"], st.memoryLimit_MiB);
        if (r.has("spectrum")) r.child("spectrum").fail("a map's texels give its spectrum: spectrum does not apply");
        d.radiance_W_per_sr_m2 = r.number("radiance_W_per_sr_m2", kRadiance);
      } else {
        const Quantity q = exactlyOneOf(r, l, {"radiance_W_per_sr_m2", "luminance_cd_per_m2"});
        d.radiance_W_per_sr_m2 = inWatts(q, q.key == "luminance_cd_per_m2", d.spectrum);
        d.cosineSampling = r.choice("sampling", "cosine", {"cosine", "uniform"}) == "cosine";
      }
    }
    if (const CNode m = r.child("motion"); m.present()) {
      parseLightMotion(m, lj["motion"], d);
      if (!st.objectMotionNode) st.objectMotionNode = m;
    }
    if (const CNode fl = r.child("flicker"); fl.present()) {
      // Power modulated in time: 1 + depth·cos(2π·f·t + φ), so the light's given power is its mean.
      MapReader fr(fl, lj["flicker"]);
      d.flickerFrequency_Hz = fr.number("frequency_Hz", Range{0.0, 1e9, true, false, "up to 1 GHz"});
      d.flickerDepth = fr.number("depth", 1.0, Range{0.0, 1.0, false, false, "the power stays non-negative"});
      d.flickerPhase_rad = fr.number("phase_deg", 0.0, Range{-360.0, 360.0}) * units::kPi / 180.0;
      fr.finish();
      if (!st.flickerNode) st.flickerNode = fl;
    }
    r.finish();
    scene.lights.push_back(std::move(d));
  }
  // A sky's sun comes after the config's lights, so that their indices stay the entries'.
  for (LightDesc& sun : sunLights) scene.lights.push_back(std::move(sun));
}

}  // namespace camsim::config
