// Reading OpenVDB density grids (Debian's libopenvdb-dev) into dense arrays: the only file that
// includes OpenVDB, whose headers are heavy. Dense storage keeps lookups lock-free and simple;
// its size is bounded by render.memory_limit_MiB.
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <mutex>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <stdexcept>

#include "scene/scene_desc.h"

namespace camsim {

std::shared_ptr<const DensityGridDesc> loadVdbDensity(const std::string& path, const std::string& gridName,
                                                     double memoryLimit_MiB) {
  static std::once_flag init;
  std::call_once(init, [] { openvdb::initialize(); });
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error(fmt::format("{}: no such file", path));
  openvdb::GridBase::Ptr base;
  try {
    openvdb::io::File f(path);
    f.open(false);  // no delayed loading: the file may change after parsing
    if (!f.hasGrid(gridName)) {
      std::string names;
      for (auto it = f.beginName(); it != f.endName(); ++it) names += (names.empty() ? "" : ", ") + it.gridName();
      f.close();
      throw MissingGridError(fmt::format("{} has no grid named '{}' (it has: {})", path, gridName,
                                           names.empty() ? "none" : names));
    }
    base = f.readGrid(gridName);
    f.close();
  } catch (const openvdb::Exception& e) {
    throw std::runtime_error(fmt::format("{}: not a readable OpenVDB file ({})", path, e.what()));
  }
  const auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
  if (!grid) throw std::runtime_error(fmt::format("{}: grid '{}' holds {}, not float densities", path, gridName, base->valueType()));
  if (!grid->transform().isLinear())
    throw std::runtime_error(fmt::format("{}: grid '{}' has a frustum transform; a density grid needs a linear one", path, gridName));
  if (grid->background() != 0.0f)
    throw std::runtime_error(fmt::format("{}: grid '{}' has background {}: the density outside its voxels must be 0", path,
                                         gridName, grid->background()));
  auto d = std::make_shared<DensityGridDesc>();
  d->source = fmt::format("{} (grid '{}')", path, gridName);
  const openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
  if (box.empty()) throw std::runtime_error(fmt::format("{}: grid '{}' has no active voxels", path, gridName));
  for (int a = 0; a < 3; ++a) {
    d->lo[a] = box.min()[a];
    d->n[a] = box.max()[a] - box.min()[a] + 1;
  }
  const double bytes = 4.0 * d->n[0] * static_cast<double>(d->n[1]) * d->n[2];
  if (bytes > memoryLimit_MiB * 1048576.0)
    throw std::runtime_error(fmt::format("{}: grid '{}' is {}×{}×{} voxels dense, {:.0f} MiB, beyond render.memory_limit_MiB "
                                         "({:g} MiB)", path, gridName, d->n[0], d->n[1], d->n[2], bytes / 1048576.0,
                                         memoryLimit_MiB));
  d->values.assign(static_cast<size_t>(d->n[0]) * d->n[1] * d->n[2], 0.0f);
  for (auto it = grid->cbeginValueOn(); it; ++it) {
    const float v = *it;
    const openvdb::Coord c = it.getCoord();
    if (!(v >= 0.0f) || !std::isfinite(v))
      throw std::runtime_error(fmt::format("{}: grid '{}' voxel ({}, {}, {}) is {}: a density is finite and ≥ 0", path,
                                           gridName, c.x(), c.y(), c.z(), v));
    if (!it.isVoxelValue()) {
      // A tile: every voxel it covers.
      openvdb::CoordBBox tb;
      it.getBoundingBox(tb);
      for (int z = tb.min().z(); z <= tb.max().z(); ++z)
        for (int y = tb.min().y(); y <= tb.max().y(); ++y)
          for (int x = tb.min().x(); x <= tb.max().x(); ++x)
            d->values[(static_cast<size_t>(z - d->lo[2]) * d->n[1] + (y - d->lo[1])) * d->n[0] + (x - d->lo[0])] = v;
    } else {
      d->values[(static_cast<size_t>(c.z() - d->lo[2]) * d->n[1] + (c.y() - d->lo[1])) * d->n[0] + (c.x() - d->lo[0])] = v;
    }
    d->maxValue = std::max(d->maxValue, v);
  }
  // The linear world → index map, from the images of the origin and the unit vectors.
  const openvdb::math::Transform& xf = grid->transform();
  const openvdb::Vec3d o = xf.worldToIndex(openvdb::Vec3d(0, 0, 0));
  for (int c = 0; c < 3; ++c) {
    openvdb::Vec3d e(0, 0, 0);
    e[c] = 1.0;
    const openvdb::Vec3d col = xf.worldToIndex(e) - o;
    for (int r = 0; r < 3; ++r) d->worldToIndex[r * 3 + c] = col[r];
  }
  for (int r = 0; r < 3; ++r) d->worldToIndex[9 + r] = o[r];
  const openvdb::Vec3d vs = grid->voxelSize();
  d->voxelSize_m = std::max({vs.x(), vs.y(), vs.z()});
  return d;
}

}  // namespace camsim
