// The config's render section: samples, bounces, seed, bands, tiles, adaptive sampling, memory.
#include "sim/config/sections.h"

#include "core/spectrum.h"

namespace camsim::config {

namespace {

// "auto" (stored as -1) or an integer in [lo, hi].
int autoOrInt(MapReader& r, const std::string& key, int def, long long lo, long long hi) {
  const CNode c = r.child(key);
  int v = def;
  if (c.present()) {
    if (c.y.IsScalar() && c.y.Scalar() == "auto") v = -1;
    else v = static_cast<int>(MapReader::toInteger(c, lo, hi));
  }
  r.out()[key] = v < 0 ? json("auto") : json(v);
  return v;
}

}  // namespace

void parseRenderSection(const CNode& n, json& out, RenderDesc& d, ParseState& st) {
  MapReader r(n, out);
  d.spp = static_cast<int>(r.integer("spp", d.spp, 1, 1 << 20));
  d.maxBounces = autoOrInt(r, "max_bounces", d.maxBounces, 0, 1024);
  d.rouletteDepth = static_cast<int>(r.integer("roulette_depth", d.rouletteDepth, 1, 1024));
  d.seed = static_cast<uint64_t>(r.integer("seed", static_cast<long long>(d.seed), 0,
                                           std::numeric_limits<long long>::max()));
  d.bands = autoOrInt(r, "bands", d.bands == 0 ? -1 : d.bands, 1, kMaxBands);
  if (d.bands < 0) d.bands = 0;
  d.wavelengthMin_nm = r.number("wavelength_min_nm", d.wavelengthMin_nm, Range{200.0, 2500.0});
  const CNode maxNode = r.child("wavelength_max_nm");
  d.wavelengthMaxAuto = !maxNode.present() || (maxNode.y.IsScalar() && maxNode.y.Scalar() == "auto");
  if (d.wavelengthMaxAuto) {
    r.out()["wavelength_max_nm"] = "auto";
    // Radiometric quantities stay totals over [min, 730] nm; the grid reaches beyond as far as
    // the sensor sees the lights (resolved once the scene and the sensor are read).
    d.referenceMax_nm = kAutoReferenceMax_nm;
    if (!(d.referenceMax_nm > d.wavelengthMin_nm))
      r.child("wavelength_min_nm").fail(fmt::format("with an automatic wavelength_max_nm the lower edge must be below {} nm "
                                                    "(the reference range's upper edge): give wavelength_max_nm too",
                                                    kAutoReferenceMax_nm));
  } else {
    d.wavelengthMax_nm = r.number("wavelength_max_nm", d.wavelengthMax_nm, Range{200.0, 2500.0});
    if (!(d.wavelengthMax_nm > d.wavelengthMin_nm))
      maxNode.fail(fmt::format("must exceed wavelength_min_nm ({})", d.wavelengthMin_nm));
    d.referenceMax_nm = d.wavelengthMax_nm;
  }
  d.wavelengthMax_nm = d.referenceMax_nm;  // the automatic grid's upper edge is resolved later
  d.tileSize_px = static_cast<int>(r.integer("tile_size_px", d.tileSize_px, 4, 256));
  d.targetRelativeError = r.number("target_relative_error", d.targetRelativeError, Range{0.0, 1.0, false, true});
  const CNode ms = r.child("max_spp");
  d.maxSpp = static_cast<int>(r.integer("max_spp", d.maxSpp, 1, 1 << 20));
  if (d.targetRelativeError > 0.0 && d.maxSpp < d.spp)
    ms.fail(fmt::format("must be at least render.spp ({}), where adaptive sampling starts", d.spp));
  d.maxSeconds = r.number("max_seconds", d.maxSeconds, Range{0.0, 1e7, false, false, "about 4 months"});
  const CNode nbNode = r.child("noise_budget");
  d.noiseBudget = r.number("noise_budget", d.noiseBudget, Range{0.0, 1.0});
  if (d.noiseBudget > 0.0 && d.targetRelativeError > 0.0)
    nbNode.fail("give render.noise_budget or render.target_relative_error, not both");
  if (d.noiseBudget > 0.0 && d.maxSpp < d.spp)
    ms.fail(fmt::format("must be at least render.spp ({}), where adaptive sampling starts", d.spp));
  st.noiseBudget = d.noiseBudget > 0.0 ? std::optional<CNode>(nbNode) : std::nullopt;
  d.memoryLimit_MiB = r.number("memory_limit_MiB", d.memoryLimit_MiB, Range{16.0, 1048576.0});
  st.memoryLimit_MiB = d.memoryLimit_MiB;
  d.textureFootprint = r.choice("texture_filter", d.textureFootprint ? "footprint" : "point", {"footprint", "point"}) == "footprint";
  d.sobol = r.choice("sampler", d.sobol ? "sobol" : "stratified", {"sobol", "stratified"}) == "sobol";
  {
    const std::string ls = r.choice("light_selection", "auto", {"auto", "all", "contribution"});
    using LS = RenderDesc::LightSelection;
    d.lightSelection = ls == "auto" ? LS::Auto : ls == "all" ? LS::All : LS::Contribution;
  }
  r.finish();
  st.ctx.minNm = d.wavelengthMin_nm;
  st.ctx.maxNm = d.referenceMax_nm;
  st.ctx.extentMaxNm = d.wavelengthMaxAuto ? 2500.0 : d.referenceMax_nm;
  st.wavelengthMax = maxNode;
}

}  // namespace camsim::config
