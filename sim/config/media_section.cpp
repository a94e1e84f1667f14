// The config's media: homogeneous participating media (haze, fog, smoke, murky water), each of
// spectral absorption and scattering coefficients or a meteorological visibility, with a
// Henyey–Greenstein phase function. One may fill the scene; objects enclose the others.
#include "sim/config/sections.h"

#include <cmath>

#include "scene/medium.h"
#include "sim/config/values.h"

namespace camsim::config {

void parseMediaSection(const CNode& n, json& out, SceneDesc& scene, ParseState& st) {
  out = json::object();
  if (!n.present() || n.y.IsNull()) return;
  if (!n.y.IsMap()) n.fail("expected a map from medium name to medium");
  MapReader all(n, out);
  std::optional<CNode> filling;
  for (auto it = n.y.begin(); it != n.y.end(); ++it) {
    const std::string name = it->first.Scalar();
    const CNode m = all.child(name);
    requireUtf8(m, name);
    if (!m.y.IsMap()) m.fail("expected a medium: a map of sigma_a_per_m, sigma_s_per_m (or visibility_m), g, fills_scene");
    MapReader r(m, out[name]);
    MediumDesc md;
    md.name = name;
    const bool byVisibility = r.has("visibility_m");
    if (byVisibility) {
      if (r.has("sigma_a_per_m") || r.has("sigma_s_per_m"))
        m.fail("a medium takes visibility_m (with albedo) or its sigma_a_per_m and sigma_s_per_m, not both");
      // Koschmieder: σ_ext = ln 50 / V, grey; the albedo splits it into scattering and absorption.
      const double v = r.number("visibility_m", Range{1e-3, 1e9, false, false, "1 mm (milk) to 10⁶ km"});
      const double albedo = r.number("albedo", 1.0, kUnit);
      const double ext = std::log(50.0) / v;
      md.sigmaS_per_m = Spectrum::constant(albedo * ext);
      md.sigmaA_per_m = Spectrum::constant((1.0 - albedo) * ext);
    } else {
      if (r.has("albedo")) r.child("albedo").fail("albedo goes with visibility_m; give sigma_s_per_m and sigma_a_per_m instead");
      spectrumKey(r.child("sigma_a_per_m"), out[name]["sigma_a_per_m"], SpectrumUse::Coefficient, md.sigmaA_per_m);
      spectrumKey(r.child("sigma_s_per_m"), out[name]["sigma_s_per_m"], SpectrumUse::Coefficient, md.sigmaS_per_m);
      const double lo = st.ctx.minNm, hi = st.ctx.extentMaxNm;
      if (!(md.sigmaA_per_m.maxOver(lo, hi) > 0.0) && !(md.sigmaS_per_m.maxOver(lo, hi) > 0.0))
        m.fail("the medium neither absorbs nor scatters (sigma_a_per_m and sigma_s_per_m are 0): leave it out");
    }
    if (const CNode dn = r.child("density"); dn.present()) {
      // A heterogeneous medium: the coefficients per unit density of an OpenVDB float grid.
      MapReader dr(dn, out[name]["density"]);
      const CNode f = dr.child("file");
      if (!f.present()) f.fail("required key is missing: an OpenVDB file (.vdb) with a float density grid");
      const std::string path = resolvePath(f, dr.string("file", ""));
      const CNode gn = dr.child("grid");
      const std::string grid = dr.string("grid", "density");
      dr.finish();
      try {
        md.density = loadVdbDensity(path, grid, st.memoryLimit_MiB);
      } catch (const MissingGridError& e) {
        (gn.present() ? gn : f).fail(e.what());
      } catch (const std::exception& e) {
        f.fail(e.what());
      }
      if (!(md.density->maxValue > 0.0f)) f.fail(fmt::format("{}: the grid's densities are all 0", md.density->source));
    }
    if (md.density) {
      // The trackers step at the majorant (largest density × largest σ_t): it must stay within
      // the coefficients' own bound, and a crossing of the grid within 10⁷ expected steps.
      const double lo = st.ctx.minNm, hi = st.ctx.extentMaxNm;
      const double sigmaMax = md.sigmaA_per_m.maxOver(lo, hi) + md.sigmaS_per_m.maxOver(lo, hi);
      const double majorant = sigmaMax * md.density->maxValue;
      const DensityGridDesc& g = *md.density;
      const double diagonal_m = g.voxelSize_m * std::sqrt(double(g.n[0]) * g.n[0] + double(g.n[1]) * g.n[1] + double(g.n[2]) * g.n[2]);
      if (majorant > 1e6)
        r.child("density").fail(fmt::format("{}: its largest density {:g} times the largest σ_t {:g} m⁻¹ is {:g} m⁻¹, beyond "
                                            "10⁶ m⁻¹ (a micrometre's mean free path)", g.source, g.maxValue, sigmaMax, majorant));
      if (majorant * diagonal_m > 1e7)
        r.child("density").fail(fmt::format("{}: crossing its {:g} m diagonal takes {:.3g} tracking steps at the majorant {:g} "
                                            "m⁻¹, beyond 10⁷: scale the coefficients or the grid down", g.source, diagonal_m,
                                            majorant * diagonal_m, majorant));
    }
    // |g| < 1: at ±1 the phase function is a delta and its density diverges.
    md.g = r.number("g", 0.0, Range{-0.99, 0.99, false, false, "Henyey–Greenstein: g → ±1 is a delta lobe"});
    const CNode fillNode = r.child("fills_scene");
    if (r.boolean("fills_scene", false)) {
      if (filling) fillNode.fail(fmt::format("only one medium fills the scene; {} already does", filling->where()));
      filling = fillNode;
      scene.sceneMedium = static_cast<int>(scene.media.size());
    }
    r.finish();
    st.mediumIndex[name] = static_cast<int>(scene.media.size());
    scene.media.push_back(std::move(md));
  }
}

}  // namespace camsim::config
