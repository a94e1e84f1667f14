#include "sim/config.h"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "scene/geometry.h"
#include "core/photometry.h"
#include "scene/scene.h"
#include "core/units.h"

namespace camsim {

using nlohmann::json;

Override parseOverride(const std::string& arg) {
  const auto eq = arg.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(fmt::format("--set {}: expected key.path=value", arg));
  Override o{arg.substr(0, eq), arg.substr(eq + 1), "--set " + arg};
  if (o.path.front() == '.' || o.path.back() == '.' || o.path.find("..") != std::string::npos)
    throw ConfigError(fmt::format("--set {}: malformed key path '{}'", arg, o.path));
  return o;
}

namespace {

struct Context {
  std::string fileName;
  std::string baseDir;
  std::vector<Override> overrides;
  std::vector<YAML::Node> overrideNodes;
  std::vector<bool> used;
  double minNm = 380.0, maxNm = 730.0;
};

/// A config value with its key path and where it came from (file position or a --set).
struct CNode {
  YAML::Node y{YAML::NodeType::Undefined};  // undefined when absent
  std::string path;
  int source = -1;       // -1: the file; i ≥ 0: override i
  YAML::Mark fallback;   // the parent's position, for errors about absent keys
  const Context* ctx = nullptr;
  std::string file;      // the file this node is from, when not the config itself (a preset)

  bool present() const { return y.IsDefined(); }
  YAML::Mark mark() const {
    if (!present()) return fallback;
    const YAML::Mark m = y.Mark();
    return m.is_null() ? fallback : m;
  }
  std::string where() const {
    if (source >= 0) return ctx->overrides[source].text;
    const YAML::Mark m = mark();
    return fmt::format("{}:{}:{}", file.empty() ? ctx->fileName : file, m.line + 1, m.column + 1);
  }
  [[noreturn]] void fail(const std::string& msg) const {
    throw ConfigError(fmt::format("{}: {}: {}", where(), path.empty() ? "(top level)" : path, msg));
  }
  std::string text() const {
    if (!present()) return "nothing";
    if (y.IsScalar()) return "'" + y.Scalar() + "'";
    if (y.IsSequence()) return "a list";
    if (y.IsMap()) return "a map";
    return "null";
  }
};

std::string joinPath(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }

CNode childOf(const CNode& parent, const std::string& key, const YAML::Node& fileChild) {
  Context* ctx = const_cast<Context*>(parent.ctx);
  const std::string path = joinPath(parent.path, key);
  CNode c;
  c.path = path;
  c.ctx = ctx;
  c.fallback = parent.mark();
  c.source = parent.source;
  c.file = parent.file;
  for (size_t i = 0; i < ctx->overrides.size(); ++i)
    if (ctx->overrides[i].path == path) {
      ctx->used[i] = true;
      c.y.reset(ctx->overrideNodes[i]);
      c.source = static_cast<int>(i);
      return c;
    }
  c.y.reset(fileChild);
  return c;
}

double toNumber(const CNode& n) {
  if (!n.present() || !n.y.IsScalar()) n.fail("expected a number, got " + n.text());
  double v;
  try {
    v = n.y.as<double>();
  } catch (const YAML::Exception&) {
    n.fail("expected a number, got " + n.text());
  }
  if (!std::isfinite(v)) n.fail("expected a finite number, got " + n.text());
  return v;
}

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool loOpen = false, hiOpen = false;
  bool contains(double v) const {
    return (loOpen ? v > lo : v >= lo) && (hiOpen ? v < hi : v <= hi);
  }
  std::string text() const {
    auto num = [](double x) {
      if (std::isinf(x)) return std::string(x < 0 ? "-inf" : "inf");
      return fmt::format("{}", x);
    };
    return fmt::format("{}{}, {}{}", loOpen ? "(" : "[", num(lo), num(hi), hiOpen ? ")" : "]");
  }
};
constexpr double kInf = std::numeric_limits<double>::infinity();
const Range kPositive{0.0, kInf, true, false};
const Range kNonNegative{0.0, kInf, false, false};
const Range kUnit{0.0, 1.0, false, false};

double checkedNumber(const CNode& n, const Range& r) {
  const double v = toNumber(n);
  if (!r.contains(v)) n.fail(fmt::format("out of range: {} is not in {}", n.y.Scalar(), r.text()));
  return v;
}

/// Reads one map section, remembering which keys it knows, so that leftovers are reported.
class MapReader {
 public:
  MapReader(CNode node, json& out) : node_(std::move(node)), out_(out) {
    if (node_.present() && !node_.y.IsMap() && !node_.y.IsNull())
      node_.fail("expected a map of keys, got " + node_.text());
    if (!out_.is_object()) out_ = json::object();
    if (node_.present() && node_.y.IsMap()) {
      std::set<std::string> seen;
      for (auto it = node_.y.begin(); it != node_.y.end(); ++it)
        if (!seen.insert(it->first.Scalar()).second) {
          CNode k = node_;
          k.y.reset(it->first);
          k.path = joinPath(node_.path, it->first.Scalar());
          k.fail("duplicate key");
        }
    }
  }

  const CNode& node() const { return node_; }
  /// Keys absent here are looked up in `base` (a preset) before falling back to defaults. With
  /// `winsOverFile` (a preset named by --set) the preset's keys also beat this map's own; a --set
  /// key beats both.
  void setBase(CNode base, bool winsOverFile = false) {
    if (!base.y.IsMap()) base.fail("expected a map of keys, got " + base.text());
    base_ = std::move(base);
    baseWinsOverFile_ = winsOverFile;
  }
  CNode child(const std::string& key) {
    known_.insert(key);
    if (base_.present() && (baseWinsOverFile_ || !hasOwn(key)) && !overridden(key))
      for (auto it = base_.y.begin(); it != base_.y.end(); ++it)
        if (it->first.Scalar() == key) {
          CNode c = base_;
          c.y.reset(it->second);
          c.path = joinPath(node_.path, key);
          return c;
        }
    // Found by iteration: yaml-cpp's operator[] inserts missing keys (non-const) or returns a
    // node that cannot be assigned (const).
    YAML::Node fileChild(YAML::NodeType::Undefined);
    if (node_.present() && node_.y.IsMap())
      for (auto it = node_.y.begin(); it != node_.y.end(); ++it)
        if (it->first.Scalar() == key) fileChild.reset(it->second);
    return childOf(node_, key, fileChild);
  }
  bool has(const std::string& key) { return child(key).present(); }

  double number(const std::string& key, double def, const Range& r) {
    const CNode c = child(key);
    const double v = c.present() ? checkedNumber(c, r) : def;
    out_[key] = v;
    return v;
  }
  /// A required number.
  double number(const std::string& key, const Range& r) {
    const CNode c = child(key);
    if (!c.present()) c.fail("required key is missing");
    const double v = checkedNumber(c, r);
    out_[key] = v;
    return v;
  }
  long long integer(const std::string& key, long long def, long long lo, long long hi) {
    const CNode c = child(key);
    long long v = def;
    if (c.present()) v = toInteger(c, lo, hi);
    out_[key] = v;
    return v;
  }
  bool boolean(const std::string& key, bool def) {
    const CNode c = child(key);
    bool v = def;
    if (c.present()) {
      if (!c.y.IsScalar()) c.fail("expected true or false, got " + c.text());
      try {
        v = c.y.as<bool>();
      } catch (const YAML::Exception&) {
        c.fail("expected true or false, got " + c.text());
      }
    }
    out_[key] = v;
    return v;
  }
  std::string choice(const std::string& key, const std::string& def,
                     const std::vector<std::string>& allowed) {
    const CNode c = child(key);
    std::string v = def;
    if (c.present()) {
      if (!c.y.IsScalar()) c.fail("expected a string, got " + c.text());
      v = c.y.Scalar();
      if (std::find(allowed.begin(), allowed.end(), v) == allowed.end())
        c.fail(fmt::format("'{}' is not one of: {}", v, fmt::join(allowed, ", ")));
    } else if (def.empty()) {
      c.fail(fmt::format("required key is missing (one of: {})", fmt::join(allowed, ", ")));
    }
    out_[key] = v;
    return v;
  }
  std::string string(const std::string& key, const std::string& def) {
    const CNode c = child(key);
    std::string v = def;
    if (c.present()) {
      if (!c.y.IsScalar()) c.fail("expected a string, got " + c.text());
      v = c.y.Scalar();
    }
    out_[key] = v;
    return v;
  }
  template <int N>
  std::array<double, N> vector(const std::string& key, const std::array<double, N>& def,
                               const Range& r = Range{}) {
    const CNode c = child(key);
    std::array<double, N> v = def;
    if (c.present()) v = toVector<N>(c, r);
    out_[key] = v;
    return v;
  }
  json& out() { return out_; }

  /// Reports the first key this section (or its preset) does not know.
  void finish() {
    if (base_.present()) checkKnown(base_);
    checkKnown(node_);
  }

 private:
  bool hasOwn(const std::string& key) const {
    if (!node_.present() || !node_.y.IsMap()) return false;
    for (auto it = node_.y.begin(); it != node_.y.end(); ++it)
      if (it->first.Scalar() == key) return true;
    return false;
  }
  bool overridden(const std::string& key) const {
    const std::string path = joinPath(node_.path, key);
    for (const auto& o : node_.ctx->overrides)
      if (o.path == path) return true;
    return false;
  }
  void checkKnown(const CNode& node_) const {
    if (!node_.present() || !node_.y.IsMap()) return;
    for (auto it = node_.y.begin(); it != node_.y.end(); ++it) {
      const std::string key = it->first.Scalar();
      if (known_.count(key)) continue;
      CNode k;
      k.y.reset(it->first);
      k.path = joinPath(node_.path, key);
      k.ctx = node_.ctx;
      k.source = node_.source;
      k.fallback = node_.mark();
      k.file = node_.file;
      k.fail(unknownKeyMessage(key));
    }
  }

 public:

  static long long toInteger(const CNode& c, long long lo, long long hi) {
    if (!c.y.IsScalar()) c.fail("expected an integer, got " + c.text());
    long long v;
    try {
      v = c.y.as<long long>();
    } catch (const YAML::Exception&) {
      c.fail("expected an integer, got " + c.text());
    }
    if (v < lo || v > hi) c.fail(fmt::format("out of range: {} is not in [{}, {}]", v, lo, hi));
    return v;
  }
  template <int N>
  static std::array<double, N> toVector(const CNode& c, const Range& r) {
    if (!c.y.IsSequence() || c.y.size() != N)
      c.fail(fmt::format("expected a list of {} numbers, got {}", N, c.text()));
    std::array<double, N> v{};
    for (int i = 0; i < N; ++i) {
      CNode e = c;
      e.y.reset(c.y[i]);
      e.path = fmt::format("{}[{}]", c.path, i);
      v[i] = checkedNumber(e, r);
    }
    return v;
  }

 private:
  std::string unknownKeyMessage(const std::string& key) const {
    // A key that differs from known ones only in its unit suffix gets a pointed message.
    std::vector<std::string> sameStem;
    size_t best = 0;
    for (const auto& k : known_) {
      size_t common = 0;
      for (size_t i = 0; i < std::min(k.size(), key.size()) && k[i] == key[i]; ++i)
        if (k[i] == '_') common = i;
      if (common == 0) continue;
      if (common > best) {
        best = common;
        sameStem.clear();
      }
      if (common == best) sameStem.push_back(k);
    }
    if (!sameStem.empty())
      return fmt::format("unknown key '{}': wrong unit suffix? '{}' takes: {}", key,
                         key.substr(0, best), fmt::join(sameStem, ", "));
    return fmt::format("unknown key '{}' (known here: {})", key, fmt::join(known_, ", "));
  }

  CNode node_, base_;
  bool baseWinsOverFile_ = false;
  json& out_;
  std::set<std::string> known_;
};

glm::dvec3 v3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
glm::dvec2 v2(const std::array<double, 2>& a) { return {a[0], a[1]}; }
std::array<double, 3> a3(const glm::dvec3& v) { return {v.x, v.y, v.z}; }
std::array<double, 2> a2(const glm::dvec2& v) { return {v.x, v.y}; }

enum class SpectrumUse { Reflectance, Emission };

/// The resolved-config form of a spectrum (for defaults, which have no YAML of their own).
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

/// A spectrum-valued key: parsed when present, else the default `value` kept and recorded.
void spectrumKey(const CNode& n, json& out, SpectrumUse use, Spectrum& value);

/// number | {constant} | {blackbody_K} | {cie: D65|A} | {tabulated: [[nm, v], ...]} | {monochromatic_nm}
Spectrum parseSpectrum(const CNode& n, json& out, SpectrumUse use) {
  const Context& ctx = *n.ctx;
  const Range valueRange = use == SpectrumUse::Reflectance ? kUnit : kNonNegative;
  if (n.y.IsScalar()) {
    const double v = checkedNumber(n, valueRange);
    out = v;
    return Spectrum::constant(v);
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
    s = Spectrum::constant(r.number("constant", valueRange));
  } else if (kind == "blackbody_K") {
    if (use == SpectrumUse::Reflectance) r.child(kind).fail("a blackbody is an emission spectrum");
    s = Spectrum(Spectrum::Blackbody{r.number("blackbody_K", Range{1.0, 1e6})});
  } else if (kind == "cie") {
    if (use == SpectrumUse::Reflectance) r.child(kind).fail("a CIE illuminant is an emission spectrum");
    const std::string which = r.choice("cie", "", {"D65", "A"});
    s = which == "D65" ? Spectrum(Spectrum::CieD65{}) : Spectrum(Spectrum::CieA{});
  } else if (kind == "monochromatic_nm") {
    if (use == SpectrumUse::Reflectance) r.child(kind).fail("a spectral line is an emission spectrum");
    const CNode c = r.child(kind);
    const double nm = r.number(kind, Range{ctx.minNm, ctx.maxNm, false, true});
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
      const auto pair = MapReader::toVector<2>(e, Range{});
      if (pair[0] <= 0.0) e.fail("wavelength must be positive");
      if (!valueRange.contains(pair[1]))
        e.fail(fmt::format("out of range: value {} is not in {}", pair[1], valueRange.text()));
      if (!tab.nm.empty() && pair[0] <= tab.nm.back()) e.fail("wavelengths must increase");
      tab.nm.push_back(pair[0]);
      tab.value.push_back(pair[1]);
      arr.push_back(pair);
    }
    out["tabulated"] = arr;
    s = Spectrum(tab);
  }
  if (use == SpectrumUse::Emission && !s.isMonochromatic() && !(s.integral(ctx.minNm, ctx.maxNm) > 0.0))
    n.fail(fmt::format("the spectrum has no power between {} and {} nm", ctx.minNm, ctx.maxNm));
  return s;
}

void spectrumKey(const CNode& n, json& out, SpectrumUse use, Spectrum& value) {
  if (n.present()) value = parseSpectrum(n, out, use);
  else out = spectrumJson(value);
}

std::string resolvePath(const CNode& c, const std::string& file) {
  namespace fs = std::filesystem;
  fs::path p(file);
  if (p.is_relative()) p = fs::path(c.ctx->baseDir) / p;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) c.fail(fmt::format("cannot open file '{}'", p.string()));
  std::ifstream probe(p);
  if (!probe) c.fail(fmt::format("cannot read file '{}'", p.string()));
  return p.string();
}

/// A reflectance: a spectrum, {checker: {...}} or {image: {...}}.
TextureDesc parseTexture(const CNode& n, json& out) {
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
      t.squareSize_m = c.number("square_size_m", t.squareSize_m, kPositive);
      c.finish();
    } else {
      t.kind = TextureDesc::Kind::Image;
      MapReader c(r.child("image"), out["image"]);
      const CNode f = c.child("file");
      if (!f.present()) f.fail("required key is missing");
      t.imagePath = resolvePath(f, c.string("file", ""));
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

TransformDesc parseTransform(const CNode& n, json& out) {
  TransformDesc t;
  MapReader r(n, out);
  t.translate_m = v3(r.vector<3>("translate_m", a3(t.translate_m)));
  t.rotate_deg = v3(r.vector<3>("rotate_deg", a3(t.rotate_deg)));
  const CNode s = r.child("scale");
  if (s.present()) {
    if (s.y.IsScalar()) {
      const double k = checkedNumber(s, kPositive);
      t.scale = {k, k, k};
      out["scale"] = k;
    } else {
      t.scale = v3(MapReader::toVector<3>(s, kPositive));
      out["scale"] = a3(t.scale);
    }
  } else {
    out["scale"] = 1.0;
  }
  r.finish();
  return t;
}

class Parser {
 public:
  explicit Parser(Context& ctx) : ctx_(ctx) {}

  Config parse(const YAML::Node& root) {
    Config cfg;
    cfg.source = ctx_.fileName;
    cfg.resolved = std::make_shared<json>(json::object());
    json& out = *cfg.resolved;
    CNode top;
    top.y.reset(root);
    top.ctx = &ctx_;
    top.fallback = YAML::Mark();
    top.fallback.line = top.fallback.column = 0;
    if (!root.IsDefined() || root.IsNull()) top.y.reset(YAML::Node(YAML::NodeType::Map));
    if (!top.y.IsMap()) top.fail("the config must be a map of sections");
    MapReader r(top, out);
    parseRender(r.child("render"), out["render"], cfg.render);
    parseMaterials(r.child("materials"), out["materials"], cfg.scene);
    parseObjects(r.child("objects"), out["objects"], cfg.scene);
    parseLights(r.child("lights"), out["lights"], cfg.scene);
    parseCamera(r.child("camera"), out["camera"], cfg.camera);
    parseSensor(r.child("sensor"), out["sensor"], cfg.pixels, cfg.sensor, cfg.sensorEnabled);
    checkPrincipalPoint(cfg);
    checkMemory(cfg, top);
    checkDistortion(cfg);
    if (noiseBudgetNode_ && !cfg.sensorEnabled)
      noiseBudgetNode_->fail("a noise budget needs the sensor stage (sensor.enabled: true)");
    {
      MapReader o(r.child("output"), out["output"]);
      cfg.output.irradianceExr = o.boolean("irradiance_exr", cfg.output.irradianceExr);
      cfg.output.previewPng = o.boolean("preview_png", cfg.output.previewPng);
      cfg.output.rawPng = o.boolean("raw_png", cfg.output.rawPng);
      cfg.output.electronsExr = o.boolean("electrons_exr", cfg.output.electronsExr);
      o.finish();
    }
    r.finish();
    for (size_t i = 0; i < ctx_.overrides.size(); ++i)
      if (!ctx_.used[i])
        throw ConfigError(fmt::format("{}: {}: unknown key: no config key has this path",
                                      ctx_.overrides[i].text, ctx_.overrides[i].path));
    return cfg;
  }

 private:
  void parseRender(const CNode& n, json& out, RenderDesc& d) {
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
    d.wavelengthMax_nm = r.number("wavelength_max_nm", d.wavelengthMax_nm, Range{200.0, 2500.0});
    if (!(d.wavelengthMax_nm > d.wavelengthMin_nm))
      maxNode.fail(fmt::format("must exceed wavelength_min_nm ({})", d.wavelengthMin_nm));
    d.tileSize_px = static_cast<int>(r.integer("tile_size_px", d.tileSize_px, 4, 256));
    d.targetRelativeError = r.number("target_relative_error", d.targetRelativeError, Range{0.0, 1.0, false, true});
    const CNode ms = r.child("max_spp");
    d.maxSpp = static_cast<int>(r.integer("max_spp", d.maxSpp, 1, 1 << 20));
    if (d.targetRelativeError > 0.0 && d.maxSpp < d.spp)
      ms.fail(fmt::format("must be at least render.spp ({}), where adaptive sampling starts", d.spp));
    d.maxSeconds = r.number("max_seconds", d.maxSeconds, kNonNegative);
    const CNode nbNode = r.child("noise_budget");
    d.noiseBudget = r.number("noise_budget", d.noiseBudget, Range{0.0, 1.0});
    if (d.noiseBudget > 0.0 && d.targetRelativeError > 0.0)
      nbNode.fail("give render.noise_budget or render.target_relative_error, not both");
    if (d.noiseBudget > 0.0 && d.maxSpp < d.spp)
      ms.fail(fmt::format("must be at least render.spp ({}), where adaptive sampling starts", d.spp));
    noiseBudgetNode_ = d.noiseBudget > 0.0 ? std::optional<CNode>(nbNode) : std::nullopt;
    d.memoryLimit_MiB = r.number("memory_limit_MiB", d.memoryLimit_MiB, Range{16.0, 1048576.0});
    r.finish();
    ctx_.minNm = d.wavelengthMin_nm;
    ctx_.maxNm = d.wavelengthMax_nm;
  }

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

  void parseMaterials(const CNode& n, json& out, SceneDesc& scene) {
    out = json::object();
    if (!n.present() || n.y.IsNull()) return;
    if (!n.y.IsMap()) n.fail("expected a map from material name to material");
    MapReader all(n, out);
    for (auto it = n.y.begin(); it != n.y.end(); ++it) {
      const std::string name = it->first.Scalar();
      const CNode m = all.child(name);
      MapReader r(m, out[name]);
      MaterialDesc md;
      md.name = name;
      const std::string type = r.choice("type", "lambert", {"lambert", "phong", "emissive"});
      if (type == "lambert" || type == "phong") {
        md.type = type == "lambert" ? MaterialDesc::Type::Lambert : MaterialDesc::Type::Phong;
        const CNode a = r.child("albedo");
        if (a.present()) md.albedo = parseTexture(a, out[name]["albedo"]);
        else out[name]["albedo"] = spectrumJson(md.albedo.value);
        if (md.type == MaterialDesc::Type::Phong) {
          const CNode s = r.child("specular");
          spectrumKey(s, out[name]["specular"], SpectrumUse::Reflectance, md.specular);
          md.exponent = r.number("exponent", md.exponent, Range{0.0, 1e7});
          // Energy conservation: kd + ks ≤ 1 at every wavelength, so exitance ≤ irradiance.
          const double kdMax = maxReflectance(md.albedo), ksMax = md.specular.maxOver(ctx_.minNm, ctx_.maxNm);
          if (kdMax + ksMax > 1.0 + 1e-9)
            s.fail(fmt::format("albedo + specular reaches {:.4g} > 1: the material would reflect more "
                               "than it receives", kdMax + ksMax));
        }
      } else {
        md.type = MaterialDesc::Type::Emissive;
        spectrumKey(r.child("emission"), out[name]["emission"], SpectrumUse::Emission, md.emission);
        md.radiance_W_per_sr_m2 = exactlyOne(r, m, md.emission,
                                             {{"radiance_W_per_sr_m2", 1.0}, {"luminance_cd_per_m2", -1.0}});
      }
      r.finish();
      materialIndex_[name] = static_cast<int>(scene.materials.size());
      scene.materials.push_back(std::move(md));
    }
  }

  double maxReflectance(const TextureDesc& t) const {
    switch (t.kind) {
      case TextureDesc::Kind::Uniform: return t.value.maxOver(ctx_.minNm, ctx_.maxNm);
      case TextureDesc::Kind::Checker:
      case TextureDesc::Kind::SlantedEdge:
      case TextureDesc::Kind::SiemensStar:
        return std::max(t.a.maxOver(ctx_.minNm, ctx_.maxNm), t.b.maxOver(ctx_.minNm, ctx_.maxNm));
      case TextureDesc::Kind::ColourChart:
        return std::max(0.891, t.a.maxOver(ctx_.minNm, ctx_.maxNm));  // the white patch's peak
      case TextureDesc::Kind::Image: return 1.0;
    }
    return 1.0;
  }

  // Exactly one of the given keys, each a radiometric (scale > 0) or photometric (scale < 0,
  // divided by the luminous efficacy of `shape`) quantity; returns the radiometric value.
  double exactlyOne(MapReader& r, const CNode& parent, const Spectrum& shape,
                    const std::vector<std::pair<std::string, double>>& keys) {
    std::vector<std::string> names;
    const std::pair<std::string, double>* chosen = nullptr;
    CNode chosenNode;
    for (const auto& k : keys) {
      names.push_back(k.first);
      const CNode c = r.child(k.first);
      if (!c.present()) continue;
      if (chosen) c.fail(fmt::format("give only one of: {}", fmt::join(names, ", ")));
      chosen = &k;
      chosenNode = c;
    }
    if (!chosen) {
      std::vector<std::string> all;
      for (const auto& k : keys) all.push_back(k.first);
      parent.fail(fmt::format("needs one of: {}", fmt::join(all, ", ")));
    }
    const double v = r.number(chosen->first, kNonNegative);
    if (chosen->second > 0.0) return v * chosen->second;
    const double K = luminousEfficacy_lmPerW(shape, ctx_.minNm, ctx_.maxNm);
    if (!(K > 0.0))
      chosenNode.fail("the spectrum has no visible power, so a photometric quantity cannot set it");
    return v / K * -chosen->second;
  }

  void parseObjects(const CNode& n, json& out, SceneDesc& scene) {
    out = json::array();
    if (!n.present() || n.y.IsNull()) return;
    if (!n.y.IsSequence()) n.fail("expected a list of objects");
    for (size_t i = 0; i < n.y.size(); ++i) {
      const CNode o = childOf(n, std::to_string(i), n.y[i]);
      json& oj = out.emplace_back(json::object());
      MapReader r(o, oj);
      ShapeDesc s;
      s.name = r.string("name", fmt::format("object{}", i));
      const std::string shape = r.choice("shape", "", {"sphere", "rectangle", "box", "mesh"});
      const CNode matNode = r.child("material");
      const std::string mat = r.string("material", "");
      if (mat.empty()) matNode.fail("required key is missing: the name of a material");
      const auto mi = materialIndex_.find(mat);
      if (mi == materialIndex_.end()) matNode.fail(fmt::format("no material named '{}'", mat));
      s.material = mi->second;
      s.transform = parseTransform(r.child("transform"), oj["transform"]);
      if (shape == "sphere") {
        s.type = ShapeDesc::Type::Sphere;
        s.radius_m = r.number("radius_m", kPositive);
        if (s.transform.scale.x != s.transform.scale.y || s.transform.scale.x != s.transform.scale.z)
          r.child("transform").fail("a sphere takes a uniform scale only (an ellipsoid is a mesh)");
      } else if (shape == "rectangle") {
        s.type = ShapeDesc::Type::Rectangle;
        s.size_m = v2(r.vector<2>("size_m", a2(s.size_m), kPositive));
      } else if (shape == "box") {
        s.type = ShapeDesc::Type::Box;
        s.boxSize_m = v3(r.vector<3>("size_m", a3(s.boxSize_m), kPositive));
      } else {
        s.type = ShapeDesc::Type::Mesh;
        const CNode f = r.child("file");
        if (!f.present()) f.fail("required key is missing: the OBJ file");
        s.meshPath = resolvePath(f, r.string("file", ""));
      }
      r.finish();
      scene.shapes.push_back(std::move(s));
    }
  }

  void parseLights(const CNode& n, json& out, SceneDesc& scene) {
    out = json::array();
    if (!n.present() || n.y.IsNull()) return;
    if (!n.y.IsSequence()) n.fail("expected a list of lights");
    bool haveEnv = false;
    for (size_t i = 0; i < n.y.size(); ++i) {
      const CNode l = childOf(n, std::to_string(i), n.y[i]);
      json& lj = out.emplace_back(json::object());
      MapReader r(l, lj);
      LightDesc d;
      d.name = r.string("name", fmt::format("light{}", i));
      const CNode typeNode = r.child("type");
      const std::string type =
          r.choice("type", "", {"point", "spot", "directional", "sphere", "rectangle", "environment"});
      spectrumKey(r.child("spectrum"), lj["spectrum"], SpectrumUse::Emission, d.spectrum);
      const double fourPi = 4.0 * kPi;
      if (type == "point" || type == "spot") {
        d.type = type == "point" ? LightDesc::Type::Point : LightDesc::Type::Spot;
        d.position_m = v3(r.vector<3>("position_m", a3(d.position_m)));
        double solidAngle = fourPi;  // flux per unit intensity
        if (d.type == LightDesc::Type::Spot) {
          d.direction = unitVector(r, "direction", d.direction);
          const CNode inner = r.child("inner_angle_deg");
          const double innerDeg = r.number("inner_angle_deg", d.innerAngle_rad * 180.0 / kPi, Range{0.0, 180.0});
          const double outerDeg = r.number("outer_angle_deg", d.outerAngle_rad * 180.0 / kPi, Range{0.0, 180.0, true, false});
          if (innerDeg >= outerDeg) inner.fail("must be less than outer_angle_deg");
          d.innerAngle_rad = units::degToRad(innerDeg);
          d.outerAngle_rad = units::degToRad(outerDeg);
          solidAngle = 2.0 * kPi * (1.0 - 0.5 * (std::cos(d.innerAngle_rad) + std::cos(d.outerAngle_rad)));
        }
        const CNode dist = r.child("distance_m");
        const bool byIlluminance = r.child("illuminance_lux").present();
        double distance2 = 1.0;
        if (byIlluminance) {
          if (!dist.present()) dist.fail("illuminance_lux needs distance_m, where it is measured");
          const double dm = r.number("distance_m", kPositive);
          distance2 = dm * dm;
        } else if (dist.present()) {
          dist.fail("distance_m goes with illuminance_lux only");
        }
        // I = P/Ω; I = E·d² (on axis); cd and lm via the spectrum's luminous efficacy.
        d.value = exactlyOne(r, l, d.spectrum,
                             {{"intensity_W_per_sr", 1.0},
                              {"power_W", 1.0 / solidAngle},
                              {"intensity_cd", -1.0},
                              {"power_lm", -1.0 / solidAngle},
                              {"illuminance_lux", -distance2}});
      } else if (type == "directional") {
        d.type = LightDesc::Type::Directional;
        d.direction = unitVector(r, "direction", d.direction);
        d.value = exactlyOne(r, l, d.spectrum, {{"irradiance_W_per_m2", 1.0}, {"illuminance_lux", -1.0}});
      } else if (type == "sphere" || type == "rectangle") {
        double area_m2;
        if (type == "sphere") {
          d.type = LightDesc::Type::SphereArea;
          d.position_m = v3(r.vector<3>("position_m", a3(d.position_m)));
          d.radius_m = r.number("radius_m", kPositive);
          area_m2 = fourPi * d.radius_m * d.radius_m;
        } else {
          d.type = LightDesc::Type::RectArea;
          d.size_m = v2(r.vector<2>("size_m", a2(d.size_m), kPositive));
          d.transform = parseTransform(r.child("transform"), lj["transform"]);
          const glm::dvec3 s = d.transform.scale;
          area_m2 = d.size_m.x * s.x * d.size_m.y * s.y;
          if (s.z != s.x || s.y != s.x)
            r.child("transform").fail("an area light takes a uniform scale only");
        }
        // A Lambertian emitter of radiance L sends P = π·L·A (one side for a rectangle).
        d.value = exactlyOne(r, l, d.spectrum,
                             {{"radiance_W_per_sr_m2", 1.0},
                              {"power_W", 1.0 / (kPi * area_m2)},
                              {"luminance_cd_per_m2", -1.0},
                              {"power_lm", -1.0 / (kPi * area_m2)}});
      } else {
        d.type = LightDesc::Type::Environment;
        if (haveEnv) typeNode.fail("only one environment light is allowed");
        haveEnv = true;
        d.value = exactlyOne(r, l, d.spectrum, {{"radiance_W_per_sr_m2", 1.0}, {"luminance_cd_per_m2", -1.0}});
      }
      r.finish();
      scene.lights.push_back(std::move(d));
    }
  }

  glm::dvec3 unitVector(MapReader& r, const std::string& key, const glm::dvec3& def) {
    const CNode c = r.child(key);
    const glm::dvec3 v = v3(r.vector<3>(key, a3(def)));
    const double len = glm::length(v);
    if (!(len > 0.0)) c.fail("a direction must not be the zero vector");
    return v / len;
  }

  void parseCamera(const CNode& n, json& out, CameraDesc& c) {
    MapReader r(n, out);
    const bool thin = r.choice("model", "pinhole", {"pinhole", "thin_lens"}) == "thin_lens";
    c.model = thin ? CameraDesc::Model::ThinLens : CameraDesc::Model::Pinhole;
    c.position_m = v3(r.vector<3>("position_m", a3(c.position_m)));
    const CNode look = r.child("look_at_m");
    c.lookAt_m = v3(r.vector<3>("look_at_m", a3(c.lookAt_m)));
    if (glm::length(c.lookAt_m - c.position_m) <= 0.0) look.fail("look_at_m equals position_m");
    const CNode up = r.child("up");
    c.up = v3(r.vector<3>("up", a3(c.up)));
    const glm::dvec3 view = glm::normalize(c.lookAt_m - c.position_m);
    const double upLen = glm::length(c.up);
    if (!(upLen > 0.0) || glm::length(glm::cross(view, c.up / upLen)) < 1e-9)
      up.fail("up must not be zero or parallel to the viewing direction");
    const CNode fl = r.child("focal_length_mm");
    c.focalLength_m = units::mmToM(r.number("focal_length_mm", c.focalLength_m * 1e3, Range{1e-3, 1e5, true, false}));
    const CNode fn = r.child("f_number"), ad = r.child("aperture_diameter_mm");
    if (fn.present() && ad.present()) ad.fail("give f_number or aperture_diameter_mm, not both");
    if (ad.present()) {
      if (!thin) ad.fail("a pinhole has no aperture diameter; its f_number is radiometric only");
      c.apertureDiameter_m = units::mmToM(r.number("aperture_diameter_mm", Range{0.0, 1e6, true, false}));
      c.fNumber = c.focalLength_m / *c.apertureDiameter_m;
    } else {
      c.fNumber = r.number("f_number", c.fNumber, Range{0.0, 1e4, true, false});
    }
    // Focus: a distance from the lens, or infinity.
    const CNode fd = r.child("focus_distance_m");
    if (fd.present() && !thin) fd.fail("a pinhole has no focus; use model: thin_lens");
    double magnification = 0.0;
    if (fd.present() && fd.y.IsScalar() && (fd.y.Scalar() == "infinity" || fd.y.Scalar() == "inf")) {
      out["focus_distance_m"] = "infinity";
    } else if (fd.present()) {
      c.focusDistance_m = checkedNumber(fd, kPositive);
      out["focus_distance_m"] = c.focusDistance_m;
      if (!(c.focusDistance_m > c.focalLength_m))
        fd.fail(fmt::format("must exceed the focal length ({} m): nothing nearer than f comes to a focus", c.focalLength_m));
      magnification = c.focalLength_m / (c.focusDistance_m - c.focalLength_m);
    } else if (thin) {
      out["focus_distance_m"] = "infinity";
    }
    if (thin && !c.apertureDiameter_m && !(c.fNumber * (1.0 + magnification) > 0.5))
      (fn.present() ? fn : fl).fail(fmt::format("the working f-number N(1+m) = {:.3g} must exceed 0.5 (sin α < 1)",
                                                c.fNumber * (1.0 + magnification)));
    if (thin) {
      c.aperture = r.choice("aperture_shape", "circle", {"circle", "polygon"}) == "polygon" ? CameraDesc::Aperture::Polygon
                                                                                        : CameraDesc::Aperture::Circle;
      c.blades = static_cast<int>(r.integer("aperture_blades", c.blades, 3, 64));
      c.bladeRotation_rad = units::degToRad(r.number("aperture_rotation_deg", 0.0, Range{-360.0, 360.0}));
    } else {
      for (const char* k : {"aperture_shape", "aperture_blades", "aperture_rotation_deg"}) {
        const CNode x = r.child(k);
        if (x.present()) x.fail("a pinhole samples no aperture; use model: thin_lens");
      }
    }
    spectrumKey(r.child("transmittance"), out["transmittance"], SpectrumUse::Reflectance, c.transmittance);
    {
      // OpenCV's distortion models with its coefficient names and order.
      const CNode dn = r.child("distortion");
      MapReader dr(dn, out["distortion"]);
      const std::string model = dr.choice("model", "none", {"none", "brown_conrady", "kannala_brandt"});
      DistortionDesc& d = c.distortion;
      const Range any{-1e3, 1e3};
      if (model == "brown_conrady") {
        d.model = DistortionDesc::Model::BrownConrady;
        d.k1 = dr.number("k1", 0.0, any);
        d.k2 = dr.number("k2", 0.0, any);
        d.p1 = dr.number("p1", 0.0, any);
        d.p2 = dr.number("p2", 0.0, any);
        d.k3 = dr.number("k3", 0.0, any);
      } else if (model == "kannala_brandt") {
        d.model = DistortionDesc::Model::KannalaBrandt;
        d.k1 = dr.number("k1", 0.0, any);
        d.k2 = dr.number("k2", 0.0, any);
        d.k3 = dr.number("k3", 0.0, any);
        d.k4 = dr.number("k4", 0.0, any);
        if (thin) dr.child("model").fail("the fisheye (Kannala–Brandt) model needs model: pinhole");
      }
      dr.finish();
      if (d.model != DistortionDesc::Model::None) distortion_ = dn;
    }
    c.diffraction = r.boolean("diffraction", c.diffraction);
    const CNode pp = r.child("principal_point_px");
    if (pp.present()) {
      c.principalPoint_px = v2(r.vector<2>("principal_point_px", {0, 0}));
      principalPoint_ = pp;
    } else {
      out["principal_point_px"] = "centre";
    }
    r.finish();
  }

  // After the sensor is known: the distortion must be invertible over the whole field.
  void checkDistortion(const Config& cfg) {
    if (!distortion_) return;
    try {
      PixelArray full = cfg.pixels;  // the whole field, whatever the region of interest
      full.roiX0 = full.roiY0 = full.roiWidth = full.roiHeight = 0;
      const Camera probe(cfg.camera, full, WavelengthGrid());
    } catch (const std::invalid_argument& e) {
      distortion_->fail(e.what());
    }
  }

  // A frame too large for the memory limit is refused before anything is allocated.
  void checkMemory(const Config& cfg, const CNode& top) {
    const double bytes = estimatedMemoryBytes(cfg), limit = cfg.render.memoryLimit_MiB * 1048576.0;
    const CNode& at = resolutionNode_ ? *resolutionNode_ : top;
    // Nor more than this machine has: past its memory a render would be killed, not refused.
    const double physical = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGE_SIZE));
    if (physical > 0 && bytes > 0.9 * physical && bytes <= limit)
      at.fail(fmt::format("a {}×{} frame needs about {:.1f} GiB ({} bands), more than 90 % of this machine's {:.1f} GiB; "
                          "use a region of interest (sensor.roi_px) or fewer bands",
                          cfg.pixels.width, cfg.pixels.height, bytes / 1073741824.0, bandsOf(cfg),
                          physical / 1073741824.0));
    if (bytes <= limit) return;
    at.fail(fmt::format("a {}×{} frame needs about {:.1f} GiB ({} bands), more than render.memory_limit_MiB = {:g} "
                        "({:.1f} GiB); use a region of interest (sensor.roi_px), fewer bands, or raise the limit",
                        cfg.pixels.width, cfg.pixels.height, bytes / 1073741824.0, bandsOf(cfg),
                        cfg.render.memoryLimit_MiB, limit / 1073741824.0));
  }

  // After the sensor is known: the principal point must lie on it.
  void checkPrincipalPoint(const Config& cfg) {
    if (!principalPoint_ || !cfg.camera.principalPoint_px) return;
    const glm::dvec2 p = *cfg.camera.principalPoint_px;
    const int W = cfg.pixels.width, H = cfg.pixels.height;
    if (p.x < -0.5 || p.x > W - 0.5 || p.y < -0.5 || p.y > H - 0.5)
      principalPoint_->fail(fmt::format("({}, {}) lies outside the {}×{} sensor ([-0.5, {}] × [-0.5, {}] px)", p.x, p.y,
                                        W, H, W - 0.5, H - 0.5));
  }

  void parseSensor(const CNode& n, json& out, PixelArray& f, SensorDesc& sd, bool& enabled) {
    MapReader r(n, out);
    const CNode preset = r.child("preset");
    if (preset.present()) {
      const std::string file = findPreset(preset, r.string("preset", ""));
      YAML::Node doc;
      try {
        doc = YAML::LoadFile(file);
      } catch (const YAML::Exception& e) {
        throw ConfigError(fmt::format("{}:{}:{}: YAML syntax error: {}", file, e.mark.line + 1, e.mark.column + 1, e.msg));
      }
      CNode top;
      top.y.reset(doc);
      top.ctx = &ctx_;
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
    enabled = r.boolean("enabled", enabled);
    const CNode res = r.child("resolution_px");
    if (res.present()) resolutionNode_ = res;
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
      const auto s = r.vector<2>("sensor_size_mm", {0, 0}, kPositive);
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
      roiNode_ = roi;
    } else {
      out["roi_px"] = "full";
    }

    // The sensor model (EMVA 1288 linear camera).
    sd.exposureTime_s = 1e-3 * r.number("exposure_time_ms", sd.exposureTime_s * 1e3, Range{0.0, 1e6, true, false});
    const CNode cfaNode = r.child("cfa");
    const std::string cfa = r.choice("cfa", cfaName(sd.cfa), {"mono", "RGGB", "BGGR", "GRBG", "GBRG"});
    sd.cfa = cfa == "mono" ? Cfa::Mono : cfa == "RGGB" ? Cfa::RGGB : cfa == "BGGR" ? Cfa::BGGR
             : cfa == "GRBG" ? Cfa::GRBG : Cfa::GBRG;
    if (sd.cfa != Cfa::Mono && (f.width % 2 || f.height % 2))
      cfaNode.fail(fmt::format("a 2×2 {} pattern does not tile a {}×{} sensor: both sides must be even", cfa, f.width, f.height));
    if (sd.cfa != Cfa::Mono && roiNode_ && (f.roiWidth % 2 || f.roiHeight % 2))
      roiNode_->fail(fmt::format("a {} sensor's region of interest needs an even width and height", cfa));
    parseQe(r.child("qe"), out["qe"], sd);
    spectrumKey(r.child("ir_cut"), out["ir_cut"], SpectrumUse::Reflectance, sd.irCut);
    sd.darkCurrent_e_per_s = r.number("dark_current_e_per_s", sd.darkCurrent_e_per_s, kNonNegative);
    sd.darkReferenceTemperature_C = r.number("dark_reference_temperature_C", sd.darkReferenceTemperature_C, Range{-273.15, 500.0});
    sd.darkDoublingTemperature_C = r.number("dark_doubling_temperature_K", sd.darkDoublingTemperature_C, Range{0.1, 100.0});
    sd.temperature_C = r.number("temperature_C", sd.temperature_C, Range{-273.15, 500.0});
    sd.readNoise_e = r.number("read_noise_e", sd.readNoise_e, kNonNegative);
    sd.readNoiseTukey = r.choice("read_noise_shape", sd.readNoiseTukey ? "tukey_lambda" : "gaussian",
                                 {"gaussian", "tukey_lambda"}) == "tukey_lambda";
    sd.tukeyLambda = r.number("tukey_lambda", sd.tukeyLambda, Range{-0.45, 10.0});
    sd.rowNoise_e = r.number("row_noise_e", sd.rowNoise_e, kNonNegative);
    sd.columnNoise_e = r.number("column_noise_e", sd.columnNoise_e, kNonNegative);
    sd.dsnu_e = r.number("dsnu_e", sd.dsnu_e, kNonNegative);
    sd.prnu = 0.01 * r.number("prnu_percent", sd.prnu * 100.0, Range{0.0, 100.0});
    sd.fullWell_e = r.number("full_well_e", sd.fullWell_e, Range{0.0, 1e12, true, false});
    sd.systemGain_DN_per_e = r.number("system_gain_DN_per_e", sd.systemGain_DN_per_e, Range{0.0, 1e6, true, false});
    sd.analogueGain = r.number("analogue_gain", sd.analogueGain, Range{1.0, 1e4});
    sd.adcBits = static_cast<int>(r.integer("adc_bits", sd.adcBits, 1, 16));
    const CNode blackNode = r.child("black_level_DN");
    sd.blackLevel_DN = r.number("black_level_DN", sd.blackLevel_DN, kNonNegative);
    if (sd.blackLevel_DN > std::ldexp(1.0, sd.adcBits) - 1.0)
      blackNode.fail(fmt::format("above the largest code of a {}-bit ADC", sd.adcBits));
    sd.seed = static_cast<uint64_t>(r.integer("seed", static_cast<long long>(sd.seed), 0, std::numeric_limits<long long>::max()));
    if (r.child("frame_seed").present())
      sd.frameSeed = static_cast<uint64_t>(r.integer("frame_seed", 0, 0, std::numeric_limits<long long>::max()));
    else
      out["frame_seed"] = "render.seed";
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

  // qe: a spectrum for a mono sensor; {r, g, b} spectra (colour filter included) for a Bayer one.
  void parseQe(const CNode& n, json& out, SensorDesc& sd) {
    const bool colour = sd.cfa != Cfa::Mono;
    if (!n.present()) {
      if (colour && sd.qe.size() != 3) sd.qe = defaultColourQe();
      if (!colour && sd.qe.size() != 1) sd.qe = {SensorDesc{}.qe[0]};
      if (colour) out = {{"r", spectrumJson(sd.qe[0])}, {"g", spectrumJson(sd.qe[1])}, {"b", spectrumJson(sd.qe[2])}};
      else out = spectrumJson(sd.qe[0]);
      return;
    }
    if (!colour) {
      sd.qe = {parseSpectrum(n, out, SpectrumUse::Reflectance)};
      return;
    }
    if (!n.y.IsMap() || !n.y["r"].IsDefined())
      n.fail("a Bayer sensor takes one QE curve per channel: {r: ..., g: ..., b: ...}");
    MapReader r(n, out);
    sd.qe.clear();
    for (const char* c : {"r", "g", "b"}) {
      const CNode ch = r.child(c);
      if (!ch.present()) ch.fail("required key is missing");
      sd.qe.push_back(parseSpectrum(ch, out[c], SpectrumUse::Reflectance));
    }
    r.finish();
  }

  // Generic colour QE (filters included), shaped like a front-illuminated CMOS sensor's
  // datasheet curves; the presets in configs/sensors/ carry real ones.
  static std::vector<Spectrum> defaultColourQe() {
    return {Spectrum(Spectrum::Tabulated{{380, 450, 520, 560, 590, 610, 650, 700, 730}, {0.02, 0.03, 0.05, 0.10, 0.35, 0.48, 0.45, 0.30, 0.20}}),
            Spectrum(Spectrum::Tabulated{{380, 440, 480, 530, 570, 600, 650, 730}, {0.03, 0.10, 0.35, 0.62, 0.50, 0.20, 0.06, 0.08}}),
            Spectrum(Spectrum::Tabulated{{380, 420, 460, 490, 520, 560, 650, 730}, {0.15, 0.45, 0.55, 0.42, 0.18, 0.04, 0.02, 0.06}})};
  }

  std::string findPreset(const CNode& c, const std::string& file) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path p(file);
    if (p.is_relative()) {
      const fs::path local = fs::path(ctx_.baseDir) / p;
      const fs::path shipped = fs::path(CAMSIM_CONFIG_DIR) / p;
      if (fs::is_regular_file(local, ec)) p = local;
      else if (fs::is_regular_file(shipped, ec)) p = shipped;
      else c.fail(fmt::format("cannot open sensor preset '{}' (looked in '{}' and '{}')", file,
                              ctx_.baseDir, CAMSIM_CONFIG_DIR));
    } else if (!fs::is_regular_file(p, ec)) {
      c.fail(fmt::format("cannot open sensor preset '{}'", file));
    }
    return p.string();
  }

  Context& ctx_;
  std::map<std::string, int> materialIndex_;
  std::optional<CNode> principalPoint_, distortion_, roiNode_, noiseBudgetNode_, resolutionNode_;
};

}  // namespace

Config parseConfig(const std::string& text, const std::string& name, const std::string& baseDir,
                   const std::vector<Override>& overrides) {
  Context ctx;
  ctx.fileName = name;
  ctx.baseDir = baseDir;
  ctx.overrides = overrides;
  ctx.used.assign(overrides.size(), false);
  for (const auto& o : overrides) {
    try {
      ctx.overrideNodes.push_back(YAML::Load(o.value));
    } catch (const YAML::Exception& e) {
      throw ConfigError(fmt::format("{}: {}: cannot parse the value: {}", o.text, o.path, e.msg));
    }
    if (!ctx.overrideNodes.back().IsDefined() || ctx.overrideNodes.back().IsNull())
      throw ConfigError(fmt::format("{}: {}: the value is empty", o.text, o.path));
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}:{}:{}: YAML syntax error: {}", name, e.mark.line + 1,
                                  e.mark.column + 1, e.msg));
  }
  Parser p(ctx);
  return p.parse(root);
}

Config loadConfigFile(const std::string& path, const std::vector<Override>& overrides) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw ConfigError(fmt::format("{}:1:1: cannot open config file", path));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(fmt::format("{}:1:1: cannot read config file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string base = fs::path(path).parent_path().string();
  return parseConfig(ss.str(), path, base.empty() ? "." : base, overrides);
}

int resolveMaxBounces(const Config& cfg) {
  if (cfg.render.maxBounces >= 0) return cfg.render.maxBounces;
  // Indirect light matters when a reflecting surface can see another one (or itself). A single
  // convex shape cannot; anything more gets 3 bounces, after which Russian roulette decides.
  int reflecting = 0;
  bool concave = false;
  for (const auto& s : cfg.scene.shapes) {
    if (cfg.scene.materials[s.material].type == MaterialDesc::Type::Emissive) continue;
    ++reflecting;
    if (s.type == ShapeDesc::Type::Mesh) concave = true;
  }
  return (reflecting > 1 || concave) ? 3 : 0;
}

int bandsOf(const Config& cfg) {
  return cfg.render.bands ? cfg.render.bands : (sceneIsGrey(cfg.scene) ? 1 : 16); }

double estimatedMemoryBytes(const Config& cfg) {
  const PixelArray& f = cfg.pixels;
  const double pixels = static_cast<double>(f.hasRoi() ? f.roiWidth : f.width) * (f.hasRoi() ? f.roiHeight : f.height);
  // The irradiance image (bands + variance, depth, normal, ids, spp: 4 bytes each) twice over
  // (the render's and the EXR writer's planar copy), the raw frame, the mean electrons and the
  // preview's float and 8-bit images: 1108 MiB estimated against 1069 MiB peak RSS at 2048² (bench/RESULTS.md).
  const double perPixel = 2.0 * (4.0 * bandsOf(cfg) + 32.0) + 2.0 + 4.0 + 15.0;
  return pixels * perPixel + 256.0 * 1048576.0;  // + the program, the scene and the BVH
}

}  // namespace camsim
