// Internal to the config parser: reading YAML with file:line:column errors, unknown-key
// hints and --set overrides. One reader for every section parser (sim/config/*_section.cpp).
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <array>
#include <fmt/format.h>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "sim/config.h"

namespace camsim::config {

using nlohmann::json;

struct Context {
  std::string fileName;
  std::string baseDir;
  std::vector<Override> overrides;
  std::vector<YAML::Node> overrideNodes;
  std::vector<bool> used;
  /// The radiometric reference range (the grid's lower edge to render.wavelength_max_nm, or to
  /// 730 nm when that is auto), and the largest wavelength the grid may reach.
  double minNm = 380.0, maxNm = 730.0, extentMaxNm = 730.0;
  /// A reflectance table and the wavelengths it covers: checked against the resolved grid,
  /// which it must cover (a table is zero outside its samples, which would blacken a surface).
  struct Coverage {
    std::string where, path;  // as CNode::where() and CNode::path give them
    double lo, hi;
  };
  mutable std::vector<Coverage> reflectanceTables;
  /// Every numeric key read, by its path with list indices and material names generalised
  /// ("lights.N.position_m", "materials.NAME.exponent"), and the range it was checked against.
  mutable std::map<std::string, std::string> bounds;
};

/// The undefined node every absent CNode holds (one, never written: made once, shared, so an
/// absent key costs no allocation).
inline const YAML::Node& absentNode() {
  static const YAML::Node n(YAML::NodeType::Undefined);
  return n;
}

/// A config value with its key path and where it came from (file position or a --set).
struct CNode {
  YAML::Node y = absentNode();  // undefined when absent
  std::string path;
  int source = -1;       // -1: the file; i ≥ 0: override i
  YAML::Mark fallback;   // the parent's position, for errors about absent keys
  const Context* ctx = nullptr;
  std::string file;      // the file this node is from, when not the config itself (a preset)

  CNode() = default;
  CNode(const CNode&) = default;
  CNode(CNode&&) = default;
  // Assignment takes the other's node as a handle (Node::reset). yaml-cpp's own Node assignment
  // would write through this one: make the node it holds (the shared absent node, or a file's)
  // an alias of the other's and merge the two documents' memory.
  CNode& operator=(const CNode& o) {
    if (this != &o) {
      y.reset(o.y);
      path = o.path, source = o.source, fallback = o.fallback, ctx = o.ctx, file = o.file;
    }
    return *this;
  }
  CNode& operator=(CNode&& o) {
    y.reset(o.y);
    path = std::move(o.path), source = o.source, fallback = o.fallback, ctx = o.ctx, file = std::move(o.file);
    return *this;
  }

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

inline std::string joinPath(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }

/// The one YAML document in `text` (a null node if there is none). A syntax error, or a second
/// document after `---`, is a ConfigError naming `name`:line:column.
YAML::Node loadYamlDocument(const std::string& text, const std::string& name);
/// The whole of a config-like input file (a regular file within kMaxTextFileBytes), or a
/// ConfigError "`name`:1:1: <reason>".
std::string readConfigText(const std::string& path, const std::string& what);

/// The child `key` of `parent`: a --set override of its path if there is one, else the file's node.
CNode childOf(const CNode& parent, const std::string& key, const YAML::Node& fileChild);
/// A finite number, or a ConfigError naming the node.
double toNumber(const CNode& n);

/// \brief The interval a numeric key must lie in. Every bound is finite: the constructor is
/// consteval and does not compile with an infinite bound (or one beyond ±10³⁰), so no key is
/// left unbounded; a bound computed from other keys (the render's wavelength range) is made with
/// Range::derived. `why` says where the bound comes from (docs/config.md lists them).
class Range {
 public:
  static constexpr double kLimit = 1e30;
  consteval Range(double lo, double hi, bool loOpen = false, bool hiOpen = false, const char* why = "")
      : lo(lo), hi(hi), loOpen(loOpen), hiOpen(hiOpen), why(why) {
    if (!(lo >= -kLimit && hi <= kLimit && lo <= hi)) throw "a config range needs finite bounds, lo <= hi";
  }
  /// A range from other keys' values; `shown` is how docs/config.md names it.
  static Range derived(double lo, double hi, bool loOpen, bool hiOpen, const char* why, const char* shown);

  double lo, hi;
  bool loOpen, hiOpen;
  const char* why;
  const char* shown = nullptr;

  bool contains(double v) const {
    return (loOpen ? v > lo : v >= lo) && (hiOpen ? v < hi : v <= hi);
  }
  /// "(0, 10000]", "[1e-9, 1e6]": integers as they are below 10⁵, others in the shortest %g form.
  static std::string number(double x) {
    if (x == std::floor(x) && std::fabs(x) < 1e5) return fmt::format("{}", x);
    std::string t = fmt::format("{:g}", x);
    const auto e = t.find('e');
    if (e != std::string::npos) {
      std::string exp = t.substr(e + 1);
      const bool neg = exp[0] == '-';
      exp = exp.substr(exp[0] == '-' || exp[0] == '+' ? 1 : 0);
      exp.erase(0, std::min(exp.find_first_not_of('0'), exp.size() - 1));
      t = t.substr(0, e + 1) + (neg ? "-" : "") + exp;
    }
    return t;
  }
  std::string text() const {
    return fmt::format("{}{}, {}{}", loOpen ? "(" : "[", number(lo), number(hi), hiOpen ? ")" : "]");
  }
  std::string docText() const { return shown ? std::string(shown) : text(); }

 private:
  Range() = default;
};

// Bounds shared by many keys, each with its reason.
/// Positions and translations: 10⁶ m (1000 km) from the origin, where single precision (the
/// ray tracer's) still resolves 6 cm; Embree refuses rays from beyond about 1.8·10¹⁸ m.
constexpr Range kCoordinate_m{-kWorldExtent_m, kWorldExtent_m, false, false, "float32 resolves 6 cm at 10⁶ m (Embree)"};
/// A direction's components (normalised after): any scale whose length does not overflow.
constexpr Range kDirection{-1e6, 1e6, false, false, "its length must not overflow"};
/// Sizes and radii: 1 nm to 1000 km.
constexpr Range kSize_m{1e-9, 1e6, false, false, "1 nm to 1000 km: float32 geometry"};
/// A distance at which an illuminance is given.
constexpr Range kDistance_m{1e-9, 1e6, false, false, "1 nm to 1000 km"};
/// Reflectances and transmittances: energy conservation.
constexpr Range kUnit{0.0, 1.0, false, false, "energy conservation"};
/// An emission spectrum's relative values (only its shape matters).
constexpr Range kEmissionValue{0.0, 1e15, false, false, "relative shape; float accumulation"};
/// Angles of rotation.
constexpr Range kRotation_deg{-3600.0, 3600.0, false, false, "ten turns"};
/// A transform's scale factors.
constexpr Range kScale{1e-6, 1e6, false, false, "sizes stay within kSize_m"};
/// Noise in electrons (rms).
constexpr Range kNoise_e{0.0, 1e6, false, false, "10⁶ e⁻ rms: beyond any full well but 10¹²"};

/// A finite number within r, or a ConfigError naming the node./// A finite number within r, or a ConfigError naming the node.
double checkedNumber(const CNode& n, const Range& r);
/// The byte offset of the first invalid UTF-8 sequence in s, or npos: names go to JSON output.
size_t invalidUtf8At(const std::string& s);
/// A ConfigError naming n unless s is valid UTF-8.
void requireUtf8(const CNode& n, const std::string& s);

/// Notes the range a key was checked against in its context's bounds.
void recordBound(const CNode& n, const std::string& range, const std::string& why);
inline void recordBound(const CNode& n, const Range& r) { recordBound(n, r.docText(), r.why); }

/// Reads one map section, remembering which keys it knows, so that leftovers are reported.
class MapReader {
 public:
  MapReader(CNode node, json& out) : node_(std::move(node)), out_(out) {
    if (node_.present() && !node_.y.IsMap() && !node_.y.IsNull())
      node_.fail("expected a map of keys, got " + node_.text());
    if (!out_.is_object()) out_ = json::object();
    if (node_.present() && node_.y.IsMap()) {
      std::set<std::string> seen;
      for (auto it = node_.y.begin(); it != node_.y.end(); ++it) {
        if (!seen.insert(it->first.Scalar()).second) {
          CNode k = node_;
          k.y.reset(it->first);
          k.path = joinPath(node_.path, it->first.Scalar());
          k.fail("duplicate key");
        }
        own_.emplace_back(it->first.Scalar(), it->second);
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
    baseKeys_.clear();
    for (auto it = base_.y.begin(); it != base_.y.end(); ++it) baseKeys_.emplace_back(it->first.Scalar(), it->second);
  }
  CNode child(const std::string& key) {
    known_.insert(key);
    if (base_.present() && (baseWinsOverFile_ || !hasOwn(key)) && !overridden(key))
      if (const YAML::Node* v = find(baseKeys_, key)) {
        CNode c = base_;
        c.y.reset(*v);
        c.path = joinPath(node_.path, key);
        return c;
      }
    const YAML::Node* v = find(own_, key);
    return childOf(node_, key, v ? *v : absentNode());
  }
  bool has(const std::string& key) { return child(key).present(); }

  double number(const std::string& key, double def, const Range& r) {
    const CNode c = child(key);
    if (!c.present()) recordBound(c, r);  // a present key is recorded by checkedNumber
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
    recordBound(c, fmt::format("[{}, {}]", lo, hi), "");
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
      requireUtf8(c, v);
    }
    out_[key] = v;
    return v;
  }
  template <int N>
  std::array<double, N> vector(const std::string& key, const std::array<double, N>& def, const Range& r) {
    const CNode c = child(key);
    if (!c.present()) recordBound(c, r);  // present: each element through checkedNumber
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
  // A map's keys and values, read once by iteration (yaml-cpp's operator[] inserts missing keys,
  // non-const, or returns a node that cannot be assigned, const; and each step of an iteration
  // copies node handles).
  using Keys = std::vector<std::pair<std::string, YAML::Node>>;
  static const YAML::Node* find(const Keys& keys, const std::string& key) {
    for (const auto& [k, v] : keys)
      if (k == key) return &v;
    return nullptr;
  }
  bool hasOwn(const std::string& key) const { return find(own_, key) != nullptr; }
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
    recordBound(c, fmt::format("[{}, {}]", lo, hi), "");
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
  Keys own_, baseKeys_;  // node_'s keys and values, base_'s
  bool baseWinsOverFile_ = false;
  json& out_;
  std::set<std::string> known_;
};

}  // namespace camsim::config
