// The config's materials: Lambert, normalised Phong and emissive, with their textures.
#include "sim/config/sections.h"

#include "core/image_header.h"
#include "core/input_file.h"
#include "core/units.h"
#include "scene/material.h"
#include "scene/texture.h"
#include "sim/config/values.h"

namespace camsim::config {

namespace {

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
      const CNode f = c.child("file");
      if (!f.present()) f.fail("required key is missing");
      t.imagePath = resolvePath(f, c.string("file", ""));
      // The size from the header, before a decoder allocates it: decoded 8- to 32-bit channels,
      // the float copy and the texture's own RGB, about 40 bytes a texel.
      ImageHeader h;
      try {
        h = readImageHeader(t.imagePath);
      } catch (const InputFileError& e) {
        f.fail(e.what());
      }
      if (h.width < 1 || h.height < 1 || h.width > 65536 || h.height > 65536)
        f.fail(fmt::format("the {} header says {}×{} px; a texture is 1 to 65536 px on a side", h.format, h.width, h.height));
      const double mib = static_cast<double>(h.width) * static_cast<double>(h.height) * 40.0 / 1048576.0;
      if (mib > memoryLimit_MiB)
        f.fail(fmt::format("a {}×{} texture needs about {:.0f} MiB to decode, more than render.memory_limit_MiB = {:g}",
                           h.width, h.height, mib, memoryLimit_MiB));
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
    const std::string type = r.choice("type", "lambert", {"lambert", "phong", "emissive"});
    if (type == "lambert" || type == "phong") {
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
