#include "sim/config/reader.h"

#include "core/input_file.h"

#include <algorithm>
#include <list>
#include <stdexcept>

namespace camsim::config {

namespace {

// A YAML document marker: "---" or "..." at column 0, alone or followed by a space.
bool isMarker(const std::string& line, const char* m) {
  return line.compare(0, 3, m) == 0 && (line.size() == 3 || line[3] == ' ' || line[3] == '\t' || line[3] == '\r');
}
bool isBlankOrComment(const std::string& line) {
  const size_t p = line.find_first_not_of(" \t\r");
  return p == std::string::npos || line[p] == '#';
}

YAML::Node parseYamlDocument(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}:{}:{}: YAML syntax error: {}", name, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  // A second document: found by its markers (at column 0 they end any scalar, so the text shows
  // them), not with YAML::LoadAll, which loops without end on some malformed input (yaml-cpp
  // 0.7; found by fuzz_config).
  bool content = false, ended = false;
  int line = 0, firstContent = 0;
  for (size_t p = 0; p <= text.size(); ++line) {
    const size_t e = std::min(text.find('\n', p), text.size());
    const std::string l = text.substr(p, e - p);
    p = e + 1;
    if (isMarker(l, "---")) {
      if (content || ended) throw ConfigError(fmt::format("{}:{}:1: a second YAML document (after '---'): a file holds one", name, line + 1));
      content = true;  // an explicit start of the first document
      const std::string rest = l.substr(3);
      if (isBlankOrComment(rest)) content = false;
      continue;
    }
    if (isMarker(l, "...")) {
      ended = true;
      continue;
    }
    if (l.rfind('%', 0) == 0 && !content) continue;  // a directive
    if (isBlankOrComment(l)) continue;
    if (ended) throw ConfigError(fmt::format("{}:{}:1: a second YAML document (after '...'): a file holds one", name, line + 1));
    if (!content && firstContent == 0) firstContent = line + 1;
    content = true;
  }
  // yaml-cpp reads some malformed text (a line starting with ", 1]") as an empty document:
  // text that is there but gave nothing is an error, not an empty config.
  if (firstContent > 0 && (!root.IsDefined() || root.IsNull()))
    throw ConfigError(fmt::format("{}:{}:1: YAML syntax error: the text parses to nothing (not a map of keys)", name,
                                  firstContent));
  return root.IsDefined() ? root : YAML::Node(YAML::NodeType::Null);
}

// The documents this thread loaded last, by name and text: a sweep parses the same base config
// for every point, and YAML parsing is a quarter of a config's parse. A document is read, not
// changed, by the parsers (they look keys up by iteration or on maps only, so yaml-cpp adds no
// nodes but an absent key's once); its node memory can still grow (a rig's merged sections
// join it), so an entry serves a bounded number of loads before it is parsed afresh.
struct DocumentCache {
  struct Entry {
    std::string name, text;
    YAML::Node doc;
    int uses = 0;
  };
  static constexpr size_t kEntries = 4;
  static constexpr int kUses = 64;
  // A list: erasing from a vector would move entries by assignment, and yaml-cpp's Node
  // assignment makes the assigned-to document an alias of the other's.
  std::list<Entry> entries;  // the latest last
};

}  // namespace

YAML::Node loadYamlDocument(const std::string& text, const std::string& name) {
  thread_local DocumentCache cache;
  auto& e = cache.entries;
  for (auto it = e.begin(); it != e.end(); ++it)
    if (it->text == text && it->name == name) {
      if (++it->uses > DocumentCache::kUses) {
        e.erase(it);
        break;
      }
      return it->doc;
    }
  YAML::Node doc = parseYamlDocument(text, name);
  if (e.size() == DocumentCache::kEntries) e.pop_front();
  e.push_back({name, text, doc, 1});
  return doc;
}

std::string readConfigText(const std::string& path, const std::string& what) {
  try {
    return readInputFile(path, kMaxTextFileBytes, what);
  } catch (const InputFileError& e) {
    throw ConfigError(fmt::format("{}:1:1: {}", path, e.what()));
  }
}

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

size_t invalidUtf8At(const std::string& s) {
  const auto* b = reinterpret_cast<const unsigned char*>(s.data());
  const size_t n = s.size();
  for (size_t i = 0; i < n;) {
    const unsigned char c = b[i];
    size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (len == 0 || i + len > n) return i;
    for (size_t k = 1; k < len; ++k)
      if ((b[i + k] >> 6) != 0x2) return i;
    // Overlong forms, UTF-16 surrogates and code points past U+10FFFF are not UTF-8 either.
    const unsigned cp = len == 1 ? c
                        : len == 2 ? ((c & 0x1Fu) << 6) | (b[i + 1] & 0x3Fu)
                        : len == 3 ? ((c & 0x0Fu) << 12) | ((b[i + 1] & 0x3Fu) << 6) | (b[i + 2] & 0x3Fu)
                                   : ((c & 0x07u) << 18) | ((b[i + 1] & 0x3Fu) << 12) | ((b[i + 2] & 0x3Fu) << 6) |
                                         (b[i + 3] & 0x3Fu);
    if ((len == 2 && cp < 0x80) || (len == 3 && cp < 0x800) || (len == 4 && cp < 0x10000) ||
        (cp >= 0xD800 && cp <= 0xDFFF) || cp > 0x10FFFF)
      return i;
    i += len;
  }
  return std::string::npos;
}

void requireUtf8(const CNode& n, const std::string& s) {
  const size_t at = invalidUtf8At(s);
  if (at != std::string::npos)
    n.fail(fmt::format("not valid UTF-8 (byte {} is 0x{:02X}); names and paths are written to JSON", at,
                       static_cast<unsigned char>(s[at])));
}

Range Range::derived(double lo, double hi, bool loOpen, bool hiOpen, const char* why, const char* shown) {
  if (!(lo >= -kLimit && hi <= kLimit && lo <= hi))
    throw std::logic_error(fmt::format("config range [{}, {}] is not bounded", lo, hi));
  Range r;
  r.lo = lo;
  r.hi = hi;
  r.loOpen = loOpen;
  r.hiOpen = hiOpen;
  r.why = why;
  r.shown = shown;
  return r;
}

void recordBound(const CNode& n, const std::string& range, const std::string& why) {
  // "lights.3.position_m[1]" → "lights.N.position_m"; "materials.red.exponent" → "materials.NAME.exponent".
  std::string path = n.path;
  if (const auto b = path.find('['); b != std::string::npos) path.erase(b);
  std::string out, seg;
  int i = 0;
  std::string first;
  for (size_t p = 0; p <= path.size(); ++p) {
    if (p < path.size() && path[p] != '.') {
      seg += path[p];
      continue;
    }
    const bool index = !seg.empty() && seg.find_first_not_of("0123456789") == std::string::npos;
    if (i == 0) first = seg;
    std::string g = index ? "N" : (i == 1 && first == "materials") ? "NAME" : seg;
    out += (out.empty() ? "" : ".") + g;
    seg.clear();
    ++i;
  }
  auto& text = n.ctx->bounds[out];
  const std::string entry = why.empty() ? range : range + " (" + why + ")";
  if (text.empty()) text = entry;
  else if (text.find(entry) == std::string::npos) text += " or " + entry;
}

double checkedNumber(const CNode& n, const Range& r) {
  const double v = toNumber(n);
  recordBound(n, r);
  if (!r.contains(v)) n.fail(fmt::format("out of range: {} is not in {}", n.y.Scalar(), r.text()));
  return v;
}

}  // namespace camsim::config
