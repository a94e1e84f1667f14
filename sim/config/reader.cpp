#include "sim/config/reader.h"

namespace camsim::config {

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

double checkedNumber(const CNode& n, const Range& r) {
  const double v = toNumber(n);
  if (!r.contains(v)) n.fail(fmt::format("out of range: {} is not in {}", n.y.Scalar(), r.text()));
  return v;
}

}  // namespace camsim::config
