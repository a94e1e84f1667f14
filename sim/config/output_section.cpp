// The config's output section: which files a render writes.
#include "sim/config/sections.h"

namespace camsim::config {

void parseOutputSection(const CNode& n, json& out, OutputDesc& o) {
  MapReader r(n, out);
  o.irradianceExr = r.boolean("irradiance_exr", o.irradianceExr);
  o.previewPng = r.boolean("preview_png", o.previewPng);
  o.rawPng = r.boolean("raw_png", o.rawPng);
  o.electronsExr = r.boolean("electrons_exr", o.electronsExr);
  o.dng = r.boolean("dng", o.dng);
  r.finish();
}

}  // namespace camsim::config
