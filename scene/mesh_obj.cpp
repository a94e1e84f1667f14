// Triangle meshes from Wavefront OBJ files, through Debian's tinyobjloader.
#include <tiny_obj_loader.h>

#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <glm/geometric.hpp>
#include <stdexcept>

#include "core/input_file.h"
#include "scene/light.h"
#include "scene/scene.h"

namespace camsim {

MeshData loadObjMesh(const std::string& path, const TransformDesc& transform) {
  // Read here, bounded; parsed from memory with no material text, so an `mtllib` line opens no
  // file (camsim's materials come from the config).
  return parseObjMesh(readInputFile(path, kMaxMeshFileBytes, "mesh"), path, transform);
}

namespace {

// tinyobjloader reads a number it cannot parse ("nan", "1e400", "x") as 0 without a word: each
// coordinate of a v, vn or vt line must be a finite number, or the mesh is refused with its line.
void checkObjNumbers(const std::string& text, const std::string& path) {
  size_t line = 0, pos = 0;
  while (pos < text.size()) {
    ++line;
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    size_t i = text.find_first_not_of(" \t", pos);
    if (i < end && text[i] == 'v' && i + 1 < end && (text[i + 1] == ' ' || text[i + 1] == '\t' ||
                                                     ((text[i + 1] == 'n' || text[i + 1] == 't') && i + 2 < end &&
                                                      (text[i + 2] == ' ' || text[i + 2] == '\t')))) {
      i = text.find_first_of(" \t", i);
      for (;;) {
        i = text.find_first_not_of(" \t\r", i);
        if (i >= end || text[i] == '#') break;
        size_t j = text.find_first_of(" \t\r\n#", i);
        if (j == std::string::npos || j > end) j = end;
        // strtod reads in place (the text ends in a NUL) and stops at the token's end if the
        // whole token is a number; only an error copies it.
        char* stop = nullptr;
        const double x = std::strtod(text.c_str() + i, &stop);
        if (stop != text.c_str() + j || !std::isfinite(x) || std::abs(x) > 3.4e38) {
          const std::string tok = text.substr(i, j - i);
          throw std::runtime_error(fmt::format("mesh '{}' line {}: '{}' is not a finite float", path, line,
                                               tok.size() > 40 ? tok.substr(0, 40) + "…" : tok));
        }
        i = j;
      }
    }
    pos = end + 1;
  }
}

}  // namespace

MeshData parseObjMesh(const std::string& text, const std::string& path, const TransformDesc& transform) {
  checkObjNumbers(text, path);
  tinyobj::ObjReaderConfig cfg;
  cfg.triangulate = true;
  cfg.vertex_color = false;
  cfg.mtl_search_path = "";
  tinyobj::ObjReader reader;
  if (!reader.ParseFromString(text, "", cfg)) {
    std::string why = reader.Error();
    while (!why.empty() && (why.back() == '\n' || why.back() == '\r')) why.pop_back();
    throw std::runtime_error("cannot load mesh '" + path + "': " + (why.empty() ? "unreadable" : why));
  }
  const tinyobj::attrib_t& a = reader.GetAttrib();
  const Affine xf = Affine::from(transform);
  MeshData m;
  bool haveNormals = !a.normals.empty();
  // Every index the faces name must exist (tinyobjloader does not check them): a normal or
  // texture index past the end was read out of bounds (found by fuzz_obj).
  for (const auto& shape : reader.GetShapes())
    for (const auto& idx : shape.mesh.indices) {
      if (idx.normal_index < 0) haveNormals = false;
      if (idx.normal_index >= 0 && 3 * static_cast<size_t>(idx.normal_index) + 2 >= a.normals.size())
        throw std::runtime_error("mesh '" + path + "': normal index out of range");
      if (idx.texcoord_index >= 0 && 2 * static_cast<size_t>(idx.texcoord_index) + 1 >= a.texcoords.size())
        throw std::runtime_error("mesh '" + path + "': texture coordinate index out of range");
    }

  // One vertex per face corner: keeps mixed position/normal/uv indices simple. Corners that
  // share a position get bit-identical coordinates, so the mesh stays watertight.
  for (const auto& shape : reader.GetShapes()) {
    for (const auto& idx : shape.mesh.indices) {
      if (idx.vertex_index < 0 || 3 * static_cast<size_t>(idx.vertex_index) + 2 >= a.vertices.size())
        throw std::runtime_error("mesh '" + path + "': vertex index out of range");
      const glm::dvec3 p(a.vertices[3 * idx.vertex_index], a.vertices[3 * idx.vertex_index + 1],
                         a.vertices[3 * idx.vertex_index + 2]);
      const glm::dvec3 w = xf.point(p);
      // Placed in the world, every vertex stays where single precision resolves it; a vertex of
      // 1e30 or nan would trip Embree or give non-finite hits.
      if (!(std::abs(w.x) <= kWorldExtent_m && std::abs(w.y) <= kWorldExtent_m && std::abs(w.z) <= kWorldExtent_m))
        throw std::runtime_error(fmt::format(
            "mesh '{}': vertex {} ({:g}, {:g}, {:g}) lies at ({:.3g}, {:.3g}, {:.3g}) m in the world, beyond the "
            "{:g} m from the origin that single precision resolves (6 cm there)",
            path, idx.vertex_index + 1, p.x, p.y, p.z, w.x, w.y, w.z, kWorldExtent_m));
      m.positions.push_back(static_cast<float>(w.x));
      m.positions.push_back(static_cast<float>(w.y));
      m.positions.push_back(static_cast<float>(w.z));
      glm::vec2 uv(0.0f);
      if (idx.texcoord_index >= 0 && 2 * static_cast<size_t>(idx.texcoord_index) + 1 < a.texcoords.size())
        uv = {a.texcoords[2 * idx.texcoord_index], a.texcoords[2 * idx.texcoord_index + 1]};
      m.uv01.push_back(uv);
      m.uv_m.push_back(uv);  // OBJ texture coordinates have no metric scale: used as given
      if (haveNormals) {
        const glm::dvec3 n(a.normals[3 * idx.normal_index], a.normals[3 * idx.normal_index + 1],
                           a.normals[3 * idx.normal_index + 2]);
        // A normal must have a direction: zero, nan or inf would make the shading non-finite.
        const double len = glm::length(n);
        if (!(len > 0.0 && len < 1e30))
          throw std::runtime_error(fmt::format("mesh '{}': normal {} ({:g}, {:g}, {:g}) has no direction",
                                               path, idx.normal_index + 1, n.x, n.y, n.z));
        m.normals.push_back(glm::vec3(xf.normal(n)));
      }
      m.indices.push_back(static_cast<unsigned>(m.indices.size()));
    }
  }
  if (m.indices.empty()) throw std::runtime_error("mesh '" + path + "' has no faces");
  return m;
}

}  // namespace camsim
