// The config's materials: Lambert, normalised Phong, emissive, and the physically based conductor,
// dielectric and plastic, with their textures.
#include "sim/config/sections.h"

#include <cctype>

#include "core/image_header.h"
#include "core/input_file.h"
#include "core/units.h"
#include "scene/material.h"
#include "scene/metals.h"
#include "sim/spectral_reach.h"
#include "scene/texture.h"
#include "sim/config/values.h"

namespace camsim::config {

namespace {

/// An image file key (`file` in reader c): resolved, its header read and its decode (about 40
/// bytes a texel) checked against the memory limit, before any decoder allocates it.
std::string imageFile(MapReader& c, double memoryLimit_MiB) {
  const CNode f = c.child("file");
  if (!f.present()) f.fail("required key is missing");
  const std::string path = resolvePath(f, c.string("file", ""));
  ImageHeader h;
  try {
    h = readImageHeader(path);
  } catch (const InputFileError& e) {
    f.fail(e.what());
  }
  if (h.width < 1 || h.height < 1 || h.width > 65536 || h.height > 65536)
    f.fail(fmt::format("the {} header says {}×{} px; a texture is 1 to 65536 px on a side", h.format, h.width, h.height));
  const double mib = static_cast<double>(h.width) * static_cast<double>(h.height) * 40.0 / 1048576.0;
  if (mib > memoryLimit_MiB)
    f.fail(fmt::format("a {}×{} texture needs about {:.0f} MiB to decode, more than render.memory_limit_MiB = {:g}",
                       h.width, h.height, mib, memoryLimit_MiB));
  return path;
}

/// A material's image map: {file, channel} (a scalar: r, g or b) or {file, scale} (normals).
MapDesc parseMap(MapReader& r, const std::string& key, const char* defaultChannel, double memoryLimit_MiB) {
  MapDesc d;
  const CNode n = r.child(key);
  if (!n.present()) return d;
  MapReader c(n, r.out()[key]);
  d.path = imageFile(c, memoryLimit_MiB);
  if (defaultChannel) {
    const std::string ch = c.choice("channel", defaultChannel, {"r", "g", "b"});
    d.channel = ch == "r" ? 0 : ch == "g" ? 1 : 2;
  } else {
    d.scale = c.number("scale", 1.0, Range{0.0, 100.0, false, false, "glTF's normalTexture.scale: x and y of the normal"});
  }
  c.finish();
  return d;
}

/// A reflectance: a spectrum, {checker: {...}} or {image: {...}}.
TextureDesc parseTexture(const CNode& n, json& out, double memoryLimit_MiB) {
  TextureDesc t;
  if (n.y.IsMap() && (n.y["checker"].IsDefined() || n.y["image"].IsDefined() || n.y["slanted_edge"].IsDefined() ||
                      n.y["siemens_star"].IsDefined() || n.y["colour_chart"].IsDefined())) {
    MapReader r(n, out);
    const bool checker = r.has("checker");
    const bool image = r.has("image");
    const bool edge = r.has("slanted_edge");
    const bool star = r.has("siemens_star");
    const bool chartT = r.has("colour_chart");
    if (checker + image + edge + star + chartT != 1)
      n.fail("give one of checker, image, slanted_edge, siemens_star, colour_chart");
    if (chartT) {
      t.kind = TextureDesc::Kind::ColourChart;
      MapReader c(r.child("colour_chart"), out["colour_chart"]);
      t.a = Spectrum::constant(0.03);
      spectrumKey(c.child("surround"), out["colour_chart"]["surround"], SpectrumUse::Reflectance, t.a);
      // The patches' published reflectances (Ohta) cover 380–730 nm only.
      n.ctx->reflectanceTables.push_back({n.where(), n.path + ".colour_chart (Ohta's reflectances)", 380.0, 730.0});
      c.finish();
    } else if (edge || star) {
      t.kind = edge ? TextureDesc::Kind::SlantedEdge : TextureDesc::Kind::SiemensStar;
      const char* key = edge ? "slanted_edge" : "siemens_star";
      MapReader c(r.child(key), out[key]);
      // Dark `a` and light `b`, as test charts print them.
      t.a = Spectrum::constant(0.05);
      t.b = Spectrum::constant(0.8);
      spectrumKey(c.child("a"), out[key]["a"], SpectrumUse::Reflectance, t.a);
      spectrumKey(c.child("b"), out[key]["b"], SpectrumUse::Reflectance, t.b);
      if (edge) t.edgeAngle_rad = units::degToRad(c.number("angle_deg", 5.0, Range{-90.0, 90.0}));
      else t.spokes = static_cast<int>(c.integer("spokes", t.spokes, 2, 1000));
      c.finish();
    } else if (checker) {
      t.kind = TextureDesc::Kind::Checker;
      MapReader c(r.child("checker"), out["checker"]);
      spectrumKey(c.child("a"), out["checker"]["a"], SpectrumUse::Reflectance, t.a);
      spectrumKey(c.child("b"), out["checker"]["b"], SpectrumUse::Reflectance, t.b);
      t.squareSize_m = c.number("square_size_m", t.squareSize_m, kSize_m);
      c.finish();
    } else {
      t.kind = TextureDesc::Kind::Image;
      MapReader c(r.child("image"), out["image"]);
      // Decoded 8- to 32-bit channels, the float copy, the texture's RGB and its mip-map.
      t.imagePath = imageFile(c, memoryLimit_MiB);
      t.imageSrgb = c.choice("encoding", "srgb", {"srgb", "linear"}) == "srgb";
      c.finish();
    }
    r.finish();
    return t;
  }
  t.kind = TextureDesc::Kind::Uniform;
  t.value = parseSpectrum(n, out, SpectrumUse::Reflectance);
  return t;
}

// GGX roughness: one number, or [along u, along v] (anisotropic), each in [0, 1].
glm::dvec2 parseRoughness(MapReader& r, double def) {
  const CNode c = r.child("roughness");
  constexpr Range kRough{0.0, 1.0, false, false, "α = roughness²: 0 smooth, 1 very rough"};
  if (c.present() && c.y.IsSequence()) {
    const auto v = r.vector<2>("roughness", {def, def}, kRough);
    return {v[0], v[1]};
  }
  const double v = r.number("roughness", def, kRough);
  return {v, v};
}

// Published Sellmeier coefficients (λ in µm): SCHOTT's N-BK7 datasheet, and fused silica from
// I. H. Malitson, "Interspecimen comparison of the refractive index of fused silica", J. Opt.
// Soc. Am. 55, 1205–1209 (1965).
struct GlassPreset {
  const char* name;
  double B[3], C_um2[3];
};
constexpr GlassPreset kGlasses[] = {
    {"N-BK7", {1.03961212, 0.231792344, 1.01046945}, {0.00600069867, 0.0200179144, 103.560653}},
    {"fused_silica", {0.6961663, 0.4079426, 0.8974794}, {0.0684043 * 0.0684043, 0.1162414 * 0.1162414, 9.896161 * 9.896161}},
};

// An index of refraction: a number, a glass's name, or {sellmeier: {B: [3], C_um2: [3]}}.
IorDesc parseIor(const CNode& n, json& out, double def) {
  IorDesc d;
  d.constant = def;
  constexpr Range kEta{0.2, 5.0, false, false, "relative to the outside medium: air bubbles in water to germanium"};
  if (!n.present()) {
    out = def;
    return d;
  }
  if (n.y.IsScalar() && !n.y.Scalar().empty() && (std::isalpha(static_cast<unsigned char>(n.y.Scalar()[0])))) {
    for (const GlassPreset& g : kGlasses)
      if (n.y.Scalar() == g.name) {
        d.sellmeier = true;
        std::copy(g.B, g.B + 3, d.B);
        std::copy(g.C_um2, g.C_um2 + 3, d.C_um2);
        out = g.name;
        return d;
      }
    n.fail(fmt::format("'{}' is not a known glass (N-BK7, fused_silica): give a number or {{sellmeier: {{B, C_um2}}}}", n.y.Scalar()));
  }
  if (n.y.IsScalar()) {
    d.constant = checkedNumber(n, kEta);
    out = d.constant;
    return d;
  }
  MapReader r(n, out);
  MapReader s(r.child("sellmeier"), out["sellmeier"]);
  if (!r.child("sellmeier").present()) n.fail("expected a number, a glass name or {sellmeier: {B: [B1, B2, B3], C_um2: [C1, C2, C3]}}");
  const auto B = s.vector<3>("B", {0, 0, 0}, Range{-100.0, 100.0});
  const auto C = s.vector<3>("C_um2", {0, 0, 0}, Range{-1e6, 1e6});
  s.finish();
  r.finish();
  d.sellmeier = true;
  std::copy(B.begin(), B.end(), d.B);
  std::copy(C.begin(), C.end(), d.C_um2);
  // The formula must give a real index within the bound everywhere a grid can reach (its poles
  // λ² = C outside 200–2500 nm).
  for (int i = 0; i < 3; ++i) {
    const double pole_nm = d.C_um2[i] > 0.0 ? std::sqrt(d.C_um2[i]) * 1e3 : 0.0;
    if (d.B[i] != 0.0 && pole_nm >= kReachMin_nm && pole_nm <= kReachMax_nm)
      n.fail(fmt::format("the formula has a pole at {:g} nm (λ² = C{}), inside the 200–2500 nm a grid may reach", pole_nm, i + 1));
  }
  for (double nm = kReachMin_nm; nm <= kReachMax_nm; nm += 1.0) {
    const double v = d.at(nm);
    if (!(v >= kEta.lo && v <= kEta.hi))
      n.fail(fmt::format("the formula gives n = {} at {} nm, outside {}", v, nm, kEta.text()));
  }
  return d;
}

}  // namespace

void parseMaterialsSection(const CNode& n, json& out, SceneDesc& scene, ParseState& st) {
  out = json::object();
  if (!n.present() || n.y.IsNull()) return;
  if (!n.y.IsMap()) n.fail("expected a map from material name to material");
  MapReader all(n, out);
  for (auto it = n.y.begin(); it != n.y.end(); ++it) {
    const std::string name = it->first.Scalar();
    const CNode m = all.child(name);
    requireUtf8(m, name);
    MapReader r(m, out[name]);
    MaterialDesc md;
    md.name = name;
    const std::string type =
        r.choice("type", "lambert", {"lambert", "phong", "emissive", "conductor", "dielectric", "plastic", "metallic_roughness"});
    if (type == "metallic_roughness") {
      // glTF 2.0's model, with its defaults (metallic 1, roughness 1, base colour 1).
      md.type = MaterialDesc::Type::MetallicRoughness;
      md.albedo.value = Spectrum::constant(1.0);
      const CNode a = r.child("base_color");
      if (a.present()) md.albedo = parseTexture(a, out[name]["base_color"], st.memoryLimit_MiB);
      else out[name]["base_color"] = spectrumJson(md.albedo.value);
      md.metallic = r.number("metallic", 1.0, Range{0.0, 1.0, false, false, "0 dielectric, 1 metal"});
      md.roughness = parseRoughness(r, 1.0);
      md.metallicMap = parseMap(r, "metallic_map", "b", st.memoryLimit_MiB);
    } else if (type == "conductor") {
      md.type = MaterialDesc::Type::Conductor;
      const CNode metal = r.child("metal");
      if (metal.present() == (r.has("n") || r.has("k")))
        m.fail(fmt::format("a conductor takes metal ({}) or its n and k spectra", tabulatedMetalNames()));
      if (metal.present()) {
        md.metal = r.choice("metal", "", {"Ag", "Al", "Au", "Cu"});
        const MetalIndex mi = *tabulatedMetal(md.metal);
        md.n = mi.n;
        md.k = mi.k;
        const auto [lo, hi] = mi.n.support();
        n.ctx->reflectanceTables.push_back({metal.where(), metal.path + fmt::format(" ({}, {})", md.metal, mi.source), lo, hi});
      } else {
        spectrumKey(r.child("n"), out[name]["n"], SpectrumUse::Index, md.n);
        spectrumKey(r.child("k"), out[name]["k"], SpectrumUse::Index, md.k);
      }
      md.roughness = parseRoughness(r, 0.2);
    } else if (type == "dielectric") {
      md.type = MaterialDesc::Type::Dielectric;
      md.ior = parseIor(r.child("ior"), out[name]["ior"], 1.5);
      md.roughness = parseRoughness(r, 0.0);
    } else if (type == "plastic") {
      md.type = MaterialDesc::Type::Plastic;
      const CNode a = r.child("albedo");
      if (a.present()) md.albedo = parseTexture(a, out[name]["albedo"], st.memoryLimit_MiB);
      else out[name]["albedo"] = spectrumJson(md.albedo.value);
      const CNode in = r.child("ior");
      md.ior = parseIor(in, out[name]["ior"], 1.5);
      if (md.ior.sellmeier) in.fail("a plastic's coating takes a constant index (a number)");
      md.roughness = parseRoughness(r, 0.0);
    } else if (type == "lambert" || type == "phong") {
      md.type = type == "lambert" ? MaterialDesc::Type::Lambert : MaterialDesc::Type::Phong;
      const CNode a = r.child("albedo");
      if (a.present()) md.albedo = parseTexture(a, out[name]["albedo"], st.memoryLimit_MiB);
      else out[name]["albedo"] = spectrumJson(md.albedo.value);
      if (md.type == MaterialDesc::Type::Phong) {
        const CNode s = r.child("specular");
        spectrumKey(s, out[name]["specular"], SpectrumUse::Reflectance, md.specular);
        md.exponent = r.number("exponent", md.exponent, Range{0.0, 1e7});
        // Energy conservation: exitance ≤ irradiance.
        const double bound = phongAlbedoBound(md, st.ctx.minNm, st.ctx.extentMaxNm);
        if (bound > 1.0 + 1e-9)
          s.fail(fmt::format("albedo + specular reaches {:.4g} > 1: the material would reflect more "
                             "than it receives", bound));
      }
    }
    if (type != "emissive") {
      md.normalMap = parseMap(r, "normal_map", nullptr, st.memoryLimit_MiB);
      if (type != "lambert" && type != "phong") md.roughnessMap = parseMap(r, "roughness_map", "g", st.memoryLimit_MiB);
    } else {
      md.type = MaterialDesc::Type::Emissive;
      spectrumKey(r.child("emission"), out[name]["emission"], SpectrumUse::Emission, md.emission);
      const Quantity q = exactlyOneOf(r, m, {"radiance_W_per_sr_m2", "luminance_cd_per_m2"});
      md.radiance_W_per_sr_m2 = inWatts(q, q.key == "luminance_cd_per_m2", md.emission);
    }
    r.finish();
    st.materialIndex[name] = static_cast<int>(scene.materials.size());
    scene.materials.push_back(std::move(md));
  }
}

}  // namespace camsim::config
