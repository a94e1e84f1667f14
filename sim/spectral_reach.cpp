#include "sim/spectral_reach.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <type_traits>
#include <variant>

namespace camsim {

namespace {

struct Emitter {
  std::string key;
  const Spectrum* spectrum;
};

std::vector<Emitter> emittersOf(const SceneDesc& scene) {
  std::vector<Emitter> e;
  for (size_t i = 0; i < scene.lights.size(); ++i) e.push_back({"lights." + std::to_string(i), &scene.lights[i].spectrum});
  for (const auto& m : scene.materials)
    if (m.type == MaterialDesc::Type::Emissive) e.push_back({"materials." + m.name + ".emission", &m.emission});
  return e;
}

// One emitter's signal in one channel, as a cumulative sum over 1 nm cells from kReachMin_nm
// (cell i is [200 + i, 201 + i] nm, evaluated at its midpoint), or a line's one cell.
struct Signal {
  std::vector<double> cumulative;  // cumulative[i]: the signal below 200 + i nm
  double total() const { return cumulative.back(); }
  double below(double nm) const {
    const double x = std::clamp(nm - kReachMin_nm, 0.0, static_cast<double>(cumulative.size() - 1));
    const size_t i = static_cast<size_t>(x);
    if (i + 1 >= cumulative.size()) return cumulative.back();
    return cumulative[i] + (cumulative[i + 1] - cumulative[i]) * (x - i);
  }
};

// A channel's response over the same 1 nm cells, λ·QE·IR-cut·lens at each midpoint (photons
// per joule go as λ): the same for every emitter, so worked out once per channel.
std::vector<double> responseOf(const Spectrum& qe, const Spectrum& irCut, const Spectrum& lens) {
  const int cells = static_cast<int>(kReachMax_nm - kReachMin_nm);
  std::vector<double> r(cells);
  for (int i = 0; i < cells; ++i) {
    const double nm = kReachMin_nm + i + 0.5;
    r[i] = nm * qe.eval(nm) * irCut.eval(nm) * lens.eval(nm);
  }
  return r;
}

std::vector<std::vector<double>> responsesOf(const SensorDesc& sensor, const Spectrum& lens) {
  std::vector<std::vector<double>> r;
  for (const Spectrum& qe : sensor.qe) r.push_back(responseOf(qe, sensor.irCut, lens));
  return r;
}

// An emitter's spectrum over the cells: evaluated once, whatever the channels.
std::vector<double> emissionOf(const Spectrum& s) {
  const int cells = static_cast<int>(kReachMax_nm - kReachMin_nm);
  std::vector<double> e(cells, 0.0);
  if (s.isMonochromatic()) return e;
  for (int i = 0; i < cells; ++i) e[i] = s.eval(kReachMin_nm + i + 0.5);
  return e;
}

Signal signalOf(const Spectrum& s, const std::vector<double>& emission, const std::vector<double>& response,
                const Spectrum& qe, const Spectrum& irCut, const Spectrum& lens) {
  const int cells = static_cast<int>(kReachMax_nm - kReachMin_nm);
  Signal sig;
  sig.cumulative.assign(cells + 1, 0.0);
  if (const auto* line = std::get_if<Spectrum::Monochromatic>(&s.kind())) {
    const double nm = line->wavelength_nm;
    const double r = nm * qe.eval(nm) * irCut.eval(nm) * lens.eval(nm);
    const int cell = std::clamp(static_cast<int>(nm - kReachMin_nm), 0, cells - 1);
    // A line is at its wavelength, not spread over its cell: put its step exactly there by
    // making the cell's cumulative jump at the cell's start when the line is at or past it.
    for (int i = cell + 1; i <= cells; ++i) sig.cumulative[i] = r;
    return sig;
  }
  double acc = 0.0;
  for (int i = 0; i < cells; ++i) {
    acc += response[i] * emission[i];
    sig.cumulative[i + 1] = acc;
  }
  return sig;
}

double outsideShare(const Signal& s, const Spectrum& spectrum, double lo, double hi) {
  const double total = s.total();
  if (!(total > 0.0)) return 0.0;
  if (const auto* line = std::get_if<Spectrum::Monochromatic>(&spectrum.kind()))
    return (line->wavelength_nm >= lo && line->wavelength_nm < hi) ? 0.0 : 1.0;
  const double inside = s.below(hi) - s.below(lo);
  return std::max(0.0, 1.0 - inside / total);
}

}  // namespace

SignalOutside signalOutsideGrid(const SceneDesc& scene, const SensorDesc& sensor, const Spectrum& lens, double lo_nm, double hi_nm) {
  SignalOutside out;
  out.fraction.assign(sensor.qe.size(), 0.0);
  out.worst.assign(sensor.qe.size(), "");
  const auto responses = responsesOf(sensor, lens);
  for (const Emitter& e : emittersOf(scene)) {
    const std::vector<double> emission = emissionOf(*e.spectrum);
    for (size_t c = 0; c < sensor.qe.size(); ++c) {
      const double f =
          outsideShare(signalOf(*e.spectrum, emission, responses[c], sensor.qe[c], sensor.irCut, lens), *e.spectrum, lo_nm, hi_nm);
      if (f > out.fraction[c]) out.fraction[c] = f, out.worst[c] = e.key;
    }
  }
  return out;
}

namespace {

// Everything a spectrum is, as numbers: its kind, then its parameters (a table's samples).
void appendKey(std::vector<double>& key, const Spectrum& s) {
  key.push_back(static_cast<double>(s.kind().index()));
  std::visit(
      [&key](const auto& k) {
        using K = std::decay_t<decltype(k)>;
        if constexpr (std::is_same_v<K, Spectrum::Constant>) {
          key.insert(key.end(), {k.value, k.from_nm, k.to_nm});
        } else if constexpr (std::is_same_v<K, Spectrum::Tabulated>) {
          key.push_back(static_cast<double>(k.nm.size()));
          key.insert(key.end(), k.nm.begin(), k.nm.end());
          key.insert(key.end(), k.value.begin(), k.value.end());
        } else if constexpr (std::is_same_v<K, Spectrum::Blackbody>) {
          key.push_back(k.temperature_K);
        } else if constexpr (std::is_same_v<K, Spectrum::Monochromatic>) {
          key.push_back(k.wavelength_nm);
        }
      },
      s.kind());
}

double searchWavelengthMax(const SceneDesc& scene, const SensorDesc& sensor, const Spectrum& lens,
                           double reference_max_nm, double step_nm, double limit_nm);

}  // namespace

double automaticWavelengthMax(const SceneDesc& scene, const SensorDesc& sensor, const Spectrum& lens,
                              double reference_max_nm, double step_nm, double limit_nm) {
  // A pure function of these numbers, remembered: a sweep's configs differ in their exposure or
  // gain, not in their spectra, and the search costs each of them ~1 ms (2300 cells per channel
  // and emitter, and their first touch of fresh memory).
  std::vector<double> key = {reference_max_nm, step_nm, limit_nm};
  for (const Emitter& e : emittersOf(scene)) appendKey(key, *e.spectrum);
  key.push_back(-1.0);  // the emitters end here
  for (const Spectrum& qe : sensor.qe) appendKey(key, qe);
  appendKey(key, sensor.irCut);
  appendKey(key, lens);
  static std::mutex mutex;
  static std::map<std::vector<double>, double> known;
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (auto it = known.find(key); it != known.end()) return it->second;
  }
  const double edge = searchWavelengthMax(scene, sensor, lens, reference_max_nm, step_nm, limit_nm);
  std::lock_guard<std::mutex> lock(mutex);
  if (known.size() >= 64) known.clear();  // a bound on what a long-lived caller keeps
  known.emplace(std::move(key), edge);
  return edge;
}

namespace {

double searchWavelengthMax(const SceneDesc& scene, const SensorDesc& sensor, const Spectrum& lens,
                           double reference_max_nm, double step_nm, double limit_nm) {
  std::vector<std::pair<Signal, const Spectrum*>> signals;
  const auto responses = responsesOf(sensor, lens);
  for (const Emitter& e : emittersOf(scene)) {
    const std::vector<double> emission = emissionOf(*e.spectrum);
    for (size_t c = 0; c < sensor.qe.size(); ++c)
      signals.emplace_back(signalOf(*e.spectrum, emission, responses[c], sensor.qe[c], sensor.irCut, lens), e.spectrum);
  }
  for (int k = 0;; ++k) {
    const double hi = reference_max_nm + k * step_nm;
    bool enough = true;
    for (const auto& [s, spectrum] : signals) {
      // Only what lies beyond the upper edge counts here: the lower edge is the config's.
      const double total = s.total();
      if (!(total > 0.0)) continue;
      double beyond;
      if (const auto* line = std::get_if<Spectrum::Monochromatic>(&spectrum->kind()))
        beyond = line->wavelength_nm >= hi ? 1.0 : 0.0;
      else
        beyond = (total - s.below(hi)) / total;
      if (beyond > kAutoGridTolerance) enough = false;
    }
    if (enough || hi + step_nm > limit_nm + 1e-9) return hi;
  }
}

}  // namespace

}  // namespace camsim
