#include "sim/config/values.h"

#include <filesystem>
#include <glm/geometric.hpp>
#include <stdexcept>

#include "core/input_file.h"
#include "core/photometry.h"
#include "core/units.h"

namespace camsim::config {

json spectrumJson(const Spectrum& s) {
  struct V {
    json operator()(const Spectrum::Constant& c) const { return c.value; }
    json operator()(const Spectrum::Tabulated& t) const {
      json a = json::array();
      for (size_t i = 0; i < t.nm.size(); ++i) a.push_back({t.nm[i], t.value[i]});
      return {{"tabulated", a}};
    }
    json operator()(const Spectrum::Blackbody& b) const { return {{"blackbody_K", b.temperature_K}}; }
    json operator()(const Spectrum::CieD65&) const { return {{"cie", "D65"}}; }
    json operator()(const Spectrum::CieA&) const { return {{"cie", "A"}}; }
    json operator()(const Spectrum::Monochromatic& m) const { return {{"monochromatic_nm", m.wavelength_nm}}; }
  };
  return std::visit(V{}, s.kind());
}

Spectrum parseSpectrum(const CNode& n, json& out, SpectrumUse use) {
  const Context& ctx = *n.ctx;
  constexpr Range kIndex{0.0, 100.0, false, false, "an optical constant; metals' n and k stay below 100 in 0.2–2.5 µm"};
  constexpr Range kCoefficient{0.0, 1e6, false, false, "per metre: 10⁶ m⁻¹ is a micrometre's mean free path"};
  const Range valueRange = use == SpectrumUse::Emission ? kEmissionValue
                           : use == SpectrumUse::Index   ? kIndex
                           : use == SpectrumUse::Coefficient ? kCoefficient
                                                         : kUnit;
  // An emitter's constant spectrum is equal energy over the reference range, zero outside it,
  // so that an automatic grid reaching into the near infrared adds no power it was not given.
  const auto constant = [&](double v) {
    return use == SpectrumUse::Emission ? Spectrum(Spectrum::Constant{v, ctx.minNm, ctx.maxNm}) : Spectrum::constant(v);
  };
  if (n.y.IsScalar()) {
    const double v = checkedNumber(n, valueRange);
    out = v;
    return constant(v);
  }
  if (!n.y.IsMap())
    n.fail("expected a spectrum: a number or a map with one of constant, blackbody_K, cie, "
           "tabulated, monochromatic_nm");
  MapReader r(n, out);
  const std::vector<std::string> kinds = {"constant", "blackbody_K", "cie", "tabulated",
                                          "monochromatic_nm"};
  std::vector<std::string> given;
  for (const auto& k : kinds)
    if (r.has(k)) given.push_back(k);
  r.finish();
  if (given.size() != 1)
    n.fail(fmt::format("a spectrum needs exactly one of: {}", fmt::join(kinds, ", ")));
  const std::string kind = given[0];
  Spectrum s;
  if (kind == "constant") {
    s = constant(r.number("constant", valueRange));
  } else if (kind == "blackbody_K") {
    if (use != SpectrumUse::Emission) r.child(kind).fail("a blackbody is an emission spectrum");
    s = Spectrum(Spectrum::Blackbody{r.number("blackbody_K", Range{1.0, 1e6})});
  } else if (kind == "cie") {
    if (use != SpectrumUse::Emission) r.child(kind).fail("a CIE illuminant is an emission spectrum");
    const std::string which = r.choice("cie", "", {"D65", "A"});
    s = which == "D65" ? Spectrum(Spectrum::CieD65{}) : Spectrum(Spectrum::CieA{});
  } else if (kind == "monochromatic_nm") {
    if (use != SpectrumUse::Emission) r.child(kind).fail("a spectral line is an emission spectrum");
    const CNode c = r.child(kind);
    const double nm = r.number(kind, Range::derived(ctx.minNm, ctx.extentMaxNm, false, true, "",
                                                    ctx.extentMaxNm > ctx.maxNm ? "[render.wavelength_min_nm, 2500 nm) with an automatic wavelength_max_nm"
                                                                               : "[render.wavelength_min_nm, render.wavelength_max_nm)"));
    (void)c;
    s = Spectrum(Spectrum::Monochromatic{nm});
  } else {
    const CNode t = r.child("tabulated");
    if (!t.y.IsSequence() || t.y.size() < 2)
      t.fail("expected a list of at least two [wavelength_nm, value] pairs");
    Spectrum::Tabulated tab;
    json arr = json::array();
    for (size_t i = 0; i < t.y.size(); ++i) {
      CNode e = t;
      e.y.reset(t.y[i]);
      e.path = fmt::format("{}[{}]", t.path, i);
      const auto pair = MapReader::toVector<2>(e, Range{0.0, 1e15, false, false, "pairs [nm > 0, value]; the value in the spectrum's range"});
      if (pair[0] <= 0.0) e.fail("wavelength must be positive");
      if (!valueRange.contains(pair[1]))
        e.fail(fmt::format("out of range: value {} is not in {}", pair[1], valueRange.text()));
      if (!tab.nm.empty() && pair[0] <= tab.nm.back()) e.fail("wavelengths must increase");
      tab.nm.push_back(pair[0]);
      tab.value.push_back(pair[1]);
      arr.push_back(pair);
    }
    out["tabulated"] = arr;
    if (use == SpectrumUse::Reflectance || use == SpectrumUse::Index || use == SpectrumUse::Coefficient)
      ctx.reflectanceTables.push_back({t.where(), t.path, tab.nm.front(), tab.nm.back()});
    s = Spectrum(tab);
  }
  if (use == SpectrumUse::Emission && !s.isMonochromatic() && !(s.integral(ctx.minNm, ctx.maxNm) > 0.0))
    n.fail(fmt::format("the spectrum has no power between {} and {} nm, the range its radiometric quantity is a total over{}",
                       ctx.minNm, ctx.maxNm, ctx.extentMaxNm > ctx.maxNm ? " (render.wavelength_max_nm is auto: give it to move the range)" : ""));
  return s;
}

void spectrumKey(const CNode& n, json& out, SpectrumUse use, Spectrum& value) {
  if (n.present()) {
    value = parseSpectrum(n, out, use);
    return;
  }
  out = spectrumJson(value);
  // A default constant emission, like a given one, is equal energy over the reference range.
  if (const auto* c = std::get_if<Spectrum::Constant>(&value.kind()); c && use == SpectrumUse::Emission)
    value = Spectrum(Spectrum::Constant{c->value, n.ctx->minNm, n.ctx->maxNm});
}

std::string resolvePath(const CNode& c, const std::string& file) {
  namespace fs = std::filesystem;
  fs::path p(file);
  if (p.is_relative()) p = fs::path(c.ctx->baseDir) / p;
  // The same check as every input file camsim reads (a regular file within the mesh and image
  // bound), here when the config is read, so a bad path fails before anything is built.
  try {
    checkInputFile(p.string(), kMaxMeshFileBytes, "file");
  } catch (const InputFileError& e) {
    c.fail(e.what());
  }
  return p.string();
}

TransformDesc parseTransform(const CNode& n, json& out) {
  TransformDesc t;
  MapReader r(n, out);
  t.translate_m = v3(r.vector<3>("translate_m", a3(t.translate_m), kCoordinate_m));
  t.rotate_deg = v3(r.vector<3>("rotate_deg", a3(t.rotate_deg), kRotation_deg));
  const CNode s = r.child("scale");
  if (s.present()) {
    if (s.y.IsScalar()) {
      const double k = checkedNumber(s, kScale);
      t.scale = {k, k, k};
      out["scale"] = k;
    } else {
      t.scale = v3(MapReader::toVector<3>(s, kScale));
      out["scale"] = a3(t.scale);
    }
  } else {
    out["scale"] = 1.0;
  }
  r.finish();
  return t;
}

glm::dvec3 unitVector(MapReader& r, const std::string& key, const glm::dvec3& def) {
  const CNode c = r.child(key);
  const glm::dvec3 v = v3(r.vector<3>(key, a3(def), kDirection));
  const double len = glm::length(v);
  if (!(len > 0.0)) c.fail("a direction must not be the zero vector");
  return v / len;
}

// A light's or emitter's quantity: below what float accumulation of the image holds, far above
// any real source (the sun: 3.8·10²⁶ W in all, 2·10⁷ W·sr⁻¹·m⁻² radiance, 1.4 kW/m² at the earth).
Range quantityRange(const std::string& key) {
  constexpr const char* why = "float accumulation; beyond any real source";
  if (key == "power_W" || key == "intensity_W_per_sr") return Range{0.0, 1e15, false, false, why};
  if (key == "power_lm" || key == "intensity_cd") return Range{0.0, 1e18, false, false, why};
  if (key == "irradiance_W_per_m2") return Range{0.0, 1e8, false, false, why};
  if (key == "illuminance_lux") return Range{0.0, 1e11, false, false, why};
  if (key == "radiance_W_per_sr_m2") return Range{0.0, 1e12, false, false, why};
  if (key == "luminance_cd_per_m2") return Range{0.0, 1e15, false, false, why};
  throw std::logic_error("no range for the quantity " + key);
}

Quantity exactlyOneOf(MapReader& r, const CNode& parent, const std::vector<std::string>& keys) {
  // The chosen key by its index: a CNode is not assigned (yaml-cpp's Node assignment merges
  // the whole document's node memory into the target's each time).
  size_t chosen = keys.size();
  for (size_t i = 0; i < keys.size(); ++i) {
    const CNode c = r.child(keys[i]);
    if (!c.present()) continue;
    if (chosen < keys.size())
      c.fail(fmt::format("give only one of: {}", fmt::join(keys.begin(), keys.begin() + static_cast<long>(i) + 1, ", ")));
    chosen = i;
  }
  if (chosen == keys.size()) parent.fail(fmt::format("needs one of: {}", fmt::join(keys, ", ")));
  const std::string& key = keys[chosen];
  const double value = r.number(key, quantityRange(key));
  return Quantity{key, value, r.child(key)};
}

double inWatts(const Quantity& q, bool photometric, const Spectrum& shape) {
  if (!photometric) return q.value;
  const Context& ctx = *q.node.ctx;
  const double K = luminousEfficacy_lmPerW(shape, ctx.minNm, ctx.maxNm);
  if (!(K > 0.0)) q.node.fail("the spectrum has no visible power, so a photometric quantity cannot set it");
  return q.value / K;
}

}  // namespace camsim::config
