// The one file that includes tiny_gltf.h.
#include "scene/gltf.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <tiny_gltf.h>

#include "core/input_file.h"

namespace camsim {

namespace {

using tinygltf::Model;

// Buffers and images that the asset names by URI are read as camsim reads every input: regular
// files within a size bound (a FIFO or /dev/zero named as a buffer cannot block or fill memory).
bool readWhole(std::vector<unsigned char>* out, std::string* err, const std::string& path, void*) {
  try {
    const std::string bytes = readInputFile(path, kMaxMeshFileBytes, "glTF buffer or image");
    out->assign(bytes.begin(), bytes.end());
    return true;
  } catch (const std::exception& e) {
    if (err) *err += e.what();
    return false;
  }
}
bool fileExists(const std::string& path, void*) { return std::filesystem::is_regular_file(path); }
std::string expandPath(const std::string& path, void*) { return path; }
bool writeWhole(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "camsim does not write glTF files";
  return false;
}
// Images are kept as their file's bytes, decoded when the scene is built (as camsim's own image
// textures are, by OpenCV).
bool keepImageBytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int, const unsigned char* bytes,
                    int size, void*) {
  image->image.assign(bytes, bytes + size);
  image->width = image->height = 0;
  return true;
}

// tinygltf names the part at fault as "buffer[2]" or "image[0]": as a JSON pointer, /buffers/2.
std::string withPointers(const std::string& message) {
  static const std::regex part(R"((buffer|bufferView|image|accessor|mesh|node|material|texture|scene|camera)\[(\d+)\])");
  std::smatch m;
  if (std::regex_search(message, m, part)) return "/" + m[1].str() + "s/" + m[2].str() + ": " + message;
  return message;
}

// A .gltf's buffers and images that name files: each must be a readable regular file, or the
// error names its JSON pointer (tinygltf's own message does not).
void checkUris(const std::string& text, const std::string& path, const std::string& dir) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw GltfError(path + ": not JSON: " + e.what());
  }
  if (!j.is_object()) throw GltfError(path + ": /: a glTF document is a JSON object");
  for (const char* list : {"buffers", "images"}) {
    if (!j.contains(list) || !j[list].is_array()) continue;
    for (size_t i = 0; i < j[list].size(); ++i) {
      const nlohmann::json& e = j[list][i];
      if (!e.is_object() || !e.contains("uri") || !e["uri"].is_string()) continue;
      std::string uri = e["uri"].get<std::string>();
      if (uri.rfind("data:", 0) == 0) continue;
      // Percent-decoding (RFC 3986), as glTF's URIs are.
      std::string file;
      for (size_t k = 0; k < uri.size(); ++k) {
        if (uri[k] == '%' && k + 2 < uri.size() && std::isxdigit(static_cast<unsigned char>(uri[k + 1])) &&
            std::isxdigit(static_cast<unsigned char>(uri[k + 2]))) {
          file.push_back(static_cast<char>(std::stoi(uri.substr(k + 1, 2), nullptr, 16)));
          k += 2;
        } else {
          file.push_back(uri[k]);
        }
      }
      const std::string full = (std::filesystem::path(dir) / file).string();
      try {
        checkInputFile(full, kMaxMeshFileBytes, std::string(list) == "buffers" ? "glTF buffer" : "glTF image");
      } catch (const InputFileError& err) {
        throw GltfError(fmt::format("{}: /{}/{}/uri: {}", path, list, i, err.what()));
      }
    }
  }
}

class Reader {
 public:
  Reader(const Model& model, std::string file) : m_(model), file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& pointer, const std::string& what) const {
    throw GltfError(fmt::format("{}: {}: {}", file_, pointer, what));
  }

  // Accessor `index` as `comps` floats per element (integer components normalised when the
  // accessor says so, or always for texture coordinates, as glTF requires of them).
  std::vector<float> floats(int index, int comps, const std::string& ptr) const {
    const tinygltf::Accessor& a = accessor(index, ptr);
    if (tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type)) != comps)
      fail(ptr, fmt::format("accessor {} has {} components an element, {} wanted", index,
                            tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type)), comps));
    const unsigned char* base = nullptr;
    size_t stride = 0;
    elements(a, index, base, stride);  // every element inside its buffer, before allocating
    if (!base && a.count > (size_t{1} << 26))
      fail(ptr, fmt::format("accessor {} has {} elements and no buffer view: at most 2^26 implicit zeros", index, a.count));
    std::vector<float> out(a.count * comps, 0.0f);
    if (!base) return out;  // no buffer view: zeros, as the specification says
    for (size_t i = 0; i < a.count; ++i)
      for (int c = 0; c < comps; ++c) {
        const unsigned char* p = base + i * stride;
        float v = 0.0f;
        switch (a.componentType) {
          case TINYGLTF_COMPONENT_TYPE_FLOAT: std::memcpy(&v, p + 4 * c, 4); break;
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: v = p[c] / 255.0f; break;
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t u;
            std::memcpy(&u, p + 2 * c, 2);
            v = u / 65535.0f;
            break;
          }
          case TINYGLTF_COMPONENT_TYPE_BYTE: v = std::max(static_cast<int8_t>(p[c]) / 127.0f, -1.0f); break;
          case TINYGLTF_COMPONENT_TYPE_SHORT: {
            int16_t u;
            std::memcpy(&u, p + 2 * c, 2);
            v = std::max(u / 32767.0f, -1.0f);
            break;
          }
          default: fail(ptr, fmt::format("accessor {} has component type {}, not a float or a normalised integer", index, a.componentType));
        }
        if (!std::isfinite(v)) fail(ptr, fmt::format("accessor {} element {} is not finite", index, i));
        out[i * comps + c] = v;
      }
    return out;
  }

  std::vector<uint32_t> indices(int index, size_t vertices, const std::string& ptr) const {
    const tinygltf::Accessor& a = accessor(index, ptr);
    if (a.type != TINYGLTF_TYPE_SCALAR) fail(ptr, fmt::format("accessor {} is not scalar", index));
    const unsigned char* base = nullptr;
    size_t stride = 0;
    elements(a, index, base, stride);
    if (!base) fail(ptr, fmt::format("accessor {} has no buffer view", index));
    std::vector<uint32_t> out(a.count);
    for (size_t i = 0; i < a.count; ++i) {
      const unsigned char* p = base + i * stride;
      uint32_t v;
      if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
        v = p[0];
      } else if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
        uint16_t u;
        std::memcpy(&u, p, 2);
        v = u;
      } else if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
        std::memcpy(&v, p, 4);
      } else {
        fail(ptr, fmt::format("accessor {} has component type {}, not an unsigned integer", index, a.componentType));
      }
      if (v >= vertices) fail(ptr, fmt::format("index {} at element {} is past the {} vertices", v, i, vertices));
      out[i] = v;
    }
    return out;
  }

  const std::string& file() const { return file_; }

 private:
  const tinygltf::Accessor& accessor(int index, const std::string& ptr) const {
    if (index < 0 || static_cast<size_t>(index) >= m_.accessors.size())
      fail(ptr, fmt::format("accessor {} does not exist ({} accessors)", index, m_.accessors.size()));
    const tinygltf::Accessor& a = m_.accessors[index];
    if (a.sparse.isSparse) fail("/accessors/" + std::to_string(index), "sparse accessors are not read");
    return a;
  }
  // The first element's address and the stride, each element checked to lie inside its buffer.
  void elements(const tinygltf::Accessor& a, int index, const unsigned char*& base, size_t& stride) const {
    base = nullptr;
    if (a.bufferView < 0) return;
    const std::string ap = "/accessors/" + std::to_string(index);
    if (static_cast<size_t>(a.bufferView) >= m_.bufferViews.size())
      fail(ap + "/bufferView", fmt::format("buffer view {} does not exist", a.bufferView));
    const tinygltf::BufferView& v = m_.bufferViews[a.bufferView];
    const std::string vp = "/bufferViews/" + std::to_string(a.bufferView);
    if (v.buffer < 0 || static_cast<size_t>(v.buffer) >= m_.buffers.size())
      fail(vp + "/buffer", fmt::format("buffer {} does not exist", v.buffer));
    const tinygltf::Buffer& b = m_.buffers[v.buffer];
    const int compSize = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
    const int comps = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
    if (compSize <= 0 || comps <= 0) fail(ap, "unknown component or element type");
    const size_t elem = static_cast<size_t>(compSize) * comps;
    stride = v.byteStride ? v.byteStride : elem;
    if (stride < elem) fail(vp + "/byteStride", fmt::format("stride {} is less than an element's {} bytes", stride, elem));
    if (v.byteOffset > b.data.size() || v.byteLength > b.data.size() - v.byteOffset)
      fail(vp, fmt::format("bytes {}–{} lie past buffer {}'s {} bytes", v.byteOffset, v.byteOffset + v.byteLength, v.buffer,
                           b.data.size()));
    if (a.count == 0) return;
    const size_t need = a.byteOffset + (a.count - 1) * stride + elem;
    if (a.byteOffset > v.byteLength || need > v.byteLength)
      fail(ap, fmt::format("{} elements from byte {} need {} bytes of buffer view {}'s {}", a.count, a.byteOffset, need,
                           a.bufferView, v.byteLength));
    base = b.data.data() + v.byteOffset + a.byteOffset;
  }

  const Model& m_;
  std::string file_;
};

glm::dmat4 nodeMatrix(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) {
    glm::dmat4 m;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m[c][r] = n.matrix[4 * c + r];
    return m;
  }
  glm::dmat4 t(1.0), r(1.0), s(1.0);
  if (n.translation.size() == 3) t[3] = glm::dvec4(n.translation[0], n.translation[1], n.translation[2], 1.0);
  if (n.rotation.size() == 4) {
    const double x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
    const glm::dmat3 q(1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w),  // column 0
                       2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w),  // column 1
                       2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)); // column 2
    r = glm::dmat4(q);
  }
  if (n.scale.size() == 3) s = glm::dmat4(glm::dvec4(n.scale[0], 0, 0, 0), glm::dvec4(0, n.scale[1], 0, 0),
                                          glm::dvec4(0, 0, n.scale[2], 0), glm::dvec4(0, 0, 0, 1));
  return t * r * s;
}

}  // namespace

GltfAsset loadGltf(const std::string& path, const std::string& name, const double placement[12]) {
  std::string bytes;
  try {
    bytes = readInputFile(path, kMaxMeshFileBytes, "glTF file");
  } catch (const InputFileError& e) {
    throw GltfError(e.what());
  }
  const std::string dir = std::filesystem::path(path).parent_path().string();
  const bool glb = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  if (!glb) checkUris(bytes, path, dir);
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks({&fileExists, &expandPath, &readWhole, &writeWhole, nullptr});
  loader.SetImageLoader(&keepImageBytes, nullptr);
  Model model;
  std::string err, warn;
  const bool ok = glb ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                                    static_cast<unsigned>(bytes.size()), dir)
                      : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), static_cast<unsigned>(bytes.size()), dir);
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    throw GltfError(path + ": " + withPointers(err.empty() ? "not a glTF 2.0 file" : err));
  }
  const Reader rd(model, path);
  GltfAsset out;

  // Materials: glTF's metallic-roughness, its factors multiplying its textures.
  std::map<std::pair<int, bool>, std::shared_ptr<const EncodedImage>> images;
  auto image = [&](int texture, bool srgb, const std::string& ptr) -> std::shared_ptr<const EncodedImage> {
    if (texture < 0 || static_cast<size_t>(texture) >= model.textures.size())
      rd.fail(ptr + "/index", fmt::format("texture {} does not exist", texture));
    const int src = model.textures[texture].source;
    if (src < 0 || static_cast<size_t>(src) >= model.images.size())
      rd.fail("/textures/" + std::to_string(texture) + "/source", fmt::format("image {} does not exist", src));
    auto& slot = images[{src, srgb}];
    if (!slot) {
      const tinygltf::Image& im = model.images[src];
      auto e = std::make_shared<EncodedImage>();
      e->bytes.assign(im.image.begin(), im.image.end());
      e->name = fmt::format("{} /images/{}{}", path, src, im.uri.empty() || im.uri.rfind("data:", 0) == 0 ? "" : " (" + im.uri + ")");
      if (e->bytes.empty()) rd.fail("/images/" + std::to_string(src), "the image has no data");
      slot = e;
    }
    return slot;
  };
  auto texCoord0 = [&](int texCoord, const std::string& ptr) {
    if (texCoord != 0) rd.fail(ptr + "/texCoord", fmt::format("texture coordinate set {}: only TEXCOORD_0 is read", texCoord));
  };
  for (size_t i = 0; i < model.materials.size(); ++i) {
    const tinygltf::Material& g = model.materials[i];
    const std::string ptr = "/materials/" + std::to_string(i);
    MaterialDesc d;
    d.name = name + "/" + (g.name.empty() ? std::to_string(i) : g.name);
    d.type = MaterialDesc::Type::MetallicRoughness;
    const auto& pbr = g.pbrMetallicRoughness;
    d.albedo.kind = TextureDesc::Kind::Image;
    d.albedo.imageSrgb = true;
    if (pbr.baseColorFactor.size() >= 3) d.albedo.imageFactor = {pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2]};
    for (int c = 0; c < 3; ++c)
      if (!(d.albedo.imageFactor[c] >= 0.0 && d.albedo.imageFactor[c] <= 1.0))
        rd.fail(ptr + "/pbrMetallicRoughness/baseColorFactor", "each factor must lie in [0, 1]");
    if (pbr.baseColorTexture.index >= 0) {
      texCoord0(pbr.baseColorTexture.texCoord, ptr + "/pbrMetallicRoughness/baseColorTexture");
      d.albedo.imageData = image(pbr.baseColorTexture.index, true, ptr + "/pbrMetallicRoughness/baseColorTexture");
      d.albedo.imagePath = d.albedo.imageData->name;
    }
    if (!(pbr.metallicFactor >= 0.0 && pbr.metallicFactor <= 1.0)) rd.fail(ptr + "/pbrMetallicRoughness/metallicFactor", "must lie in [0, 1]");
    if (!(pbr.roughnessFactor >= 0.0 && pbr.roughnessFactor <= 1.0)) rd.fail(ptr + "/pbrMetallicRoughness/roughnessFactor", "must lie in [0, 1]");
    d.metallic = pbr.metallicFactor;
    d.roughness = {pbr.roughnessFactor, pbr.roughnessFactor};
    if (pbr.metallicRoughnessTexture.index >= 0) {
      const std::string tp = ptr + "/pbrMetallicRoughness/metallicRoughnessTexture";
      texCoord0(pbr.metallicRoughnessTexture.texCoord, tp);
      d.roughnessMap.data = d.metallicMap.data = image(pbr.metallicRoughnessTexture.index, false, tp);
      d.roughnessMap.channel = 1;  // G
      d.metallicMap.channel = 2;   // B
    }
    if (g.normalTexture.index >= 0) {
      texCoord0(g.normalTexture.texCoord, ptr + "/normalTexture");
      d.normalMap.data = image(g.normalTexture.index, false, ptr + "/normalTexture");
      d.normalMap.scale = g.normalTexture.scale;
    }
    out.materials.push_back(std::move(d));
  }
  int defaultMaterial = -1;  // the specification's default: white, metallic 1, roughness 1
  auto materialOf = [&](int m, const std::string& ptr) {
    if (m < 0) {
      if (defaultMaterial < 0) {
        MaterialDesc d;
        d.name = name + "/default";
        d.type = MaterialDesc::Type::MetallicRoughness;
        d.albedo.value = Spectrum::constant(1.0);
        d.metallic = 1.0;
        d.roughness = {1.0, 1.0};
        defaultMaterial = static_cast<int>(out.materials.size());
        out.materials.push_back(std::move(d));
      }
      return defaultMaterial;
    }
    if (static_cast<size_t>(m) >= model.materials.size()) rd.fail(ptr + "/material", fmt::format("material {} does not exist", m));
    return m;
  };

  // Each primitive's triangles in its mesh's frame, built once however many nodes use it.
  std::map<std::pair<int, int>, std::shared_ptr<const MeshData>> built;
  auto primitive = [&](int mi, int pi) -> std::shared_ptr<const MeshData> {
    auto& slot = built[{mi, pi}];
    if (slot) return slot;
    const tinygltf::Primitive& p = model.meshes[mi].primitives[pi];
    const std::string ptr = fmt::format("/meshes/{}/primitives/{}", mi, pi);
    const auto pos = p.attributes.find("POSITION");
    if (pos == p.attributes.end()) rd.fail(ptr + "/attributes", "no POSITION");
    const std::vector<float> P = rd.floats(pos->second, 3, ptr + "/attributes/POSITION");
    const size_t nv = P.size() / 3;
    std::vector<float> N, T;
    if (auto it = p.attributes.find("NORMAL"); it != p.attributes.end()) {
      N = rd.floats(it->second, 3, ptr + "/attributes/NORMAL");
      if (N.size() != P.size()) rd.fail(ptr + "/attributes/NORMAL", "not one normal a vertex");
    }
    if (auto it = p.attributes.find("TEXCOORD_0"); it != p.attributes.end()) {
      T = rd.floats(it->second, 2, ptr + "/attributes/TEXCOORD_0");
      if (T.size() != 2 * nv) rd.fail(ptr + "/attributes/TEXCOORD_0", "not one coordinate pair a vertex");
    }
    std::vector<uint32_t> I;
    if (p.indices >= 0) {
      I = rd.indices(p.indices, nv, ptr + "/indices");
    } else {
      I.resize(nv);
      for (size_t i = 0; i < nv; ++i) I[i] = static_cast<uint32_t>(i);
    }
    if (p.mode == TINYGLTF_MODE_TRIANGLE_STRIP || p.mode == TINYGLTF_MODE_TRIANGLE_FAN) {
      // As triangles: a strip's k-th keeps the winding of the first (every other one flipped).
      std::vector<uint32_t> t;
      for (size_t k = 0; k + 2 < I.size(); ++k) {
        if (p.mode == TINYGLTF_MODE_TRIANGLE_FAN) t.insert(t.end(), {I[0], I[k + 1], I[k + 2]});
        else if (k % 2 == 0) t.insert(t.end(), {I[k], I[k + 1], I[k + 2]});
        else t.insert(t.end(), {I[k + 1], I[k], I[k + 2]});
      }
      I = std::move(t);
    }
    if (I.size() % 3 != 0) rd.fail(ptr + "/indices", fmt::format("{} indices are not whole triangles", I.size()));
    if (I.empty()) rd.fail(ptr, "the primitive has no triangles");
    auto m = std::make_shared<MeshData>();
    m->positions.assign(P.begin(), P.end());
    for (size_t i = 0; i < nv; ++i) {
      // glTF's texture coordinates start at the image's top left; camsim's (OBJ's) at its bottom.
      const glm::vec2 uv = T.empty() ? glm::vec2(0.0f) : glm::vec2(T[2 * i], 1.0f - T[2 * i + 1]);
      m->uv01.push_back(uv);
      m->uv_m.push_back(uv);
      if (!N.empty()) {
        const glm::vec3 n(N[3 * i], N[3 * i + 1], N[3 * i + 2]);
        if (!(glm::length(n) > 0.0f)) rd.fail(ptr + "/attributes/NORMAL", fmt::format("normal {} has no direction", i));
        m->normals.push_back(n);
      }
    }
    m->indices.assign(I.begin(), I.end());
    out.triangles += I.size() / 3;
    ++out.meshes;
    slot = m;
    return slot;
  };

  // The asset's frame to the world: glTF's +Y up turned to camsim's +Z up (x, y, z) → (x, −z, y),
  // as Blender imports glTF, then the config's placement.
  glm::dmat4 place(1.0);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 3; ++r) place[c][r] = placement[3 * c + r];
  const glm::dmat4 yUp(glm::dvec4(1, 0, 0, 0), glm::dvec4(0, 0, 1, 0), glm::dvec4(0, -1, 0, 0), glm::dvec4(0, 0, 0, 1));
  const glm::dmat4 root = place * yUp;

  std::vector<int> depth(model.nodes.size(), -1);
  auto visit = [&](auto&& self, int ni, const glm::dmat4& parent, int level) -> void {
    const std::string ptr = "/nodes/" + std::to_string(ni);
    if (ni < 0 || static_cast<size_t>(ni) >= model.nodes.size()) rd.fail(ptr, "the node does not exist");
    if (depth[ni] >= 0) rd.fail(ptr, "the node is reached twice: the hierarchy is not a tree");
    depth[ni] = level;
    const tinygltf::Node& n = model.nodes[ni];
    const glm::dmat4 world = parent * nodeMatrix(n);
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        if (!std::isfinite(world[c][r])) rd.fail(ptr, "its transform is not finite");
    // A node scaled to nothing (as animations hide parts) places no surface.
    const bool singular = !(std::abs(glm::determinant(glm::dmat3(world))) > 1e-30);
    if (n.mesh >= 0 && !singular) {
      if (static_cast<size_t>(n.mesh) >= model.meshes.size()) rd.fail(ptr + "/mesh", fmt::format("mesh {} does not exist", n.mesh));
      for (size_t pi = 0; pi < model.meshes[n.mesh].primitives.size(); ++pi) {
        const tinygltf::Primitive& p = model.meshes[n.mesh].primitives[pi];
        if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != -1 && p.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
            p.mode != TINYGLTF_MODE_TRIANGLE_FAN)
          continue;  // points and lines are no surfaces
        ShapeDesc s;
        s.name = fmt::format("{}/{}", name, n.name.empty() ? "node" + std::to_string(ni) : n.name);
        if (model.meshes[n.mesh].primitives.size() > 1) s.name += "/" + std::to_string(pi);
        s.type = ShapeDesc::Type::Mesh;
        s.meshData = primitive(n.mesh, static_cast<int>(pi));
        s.material = materialOf(p.material, fmt::format("/meshes/{}/primitives/{}", n.mesh, pi));
        for (int c = 0; c < 4; ++c)
          for (int r = 0; r < 3; ++r) s.placement[3 * c + r] = world[c][r];
        // Every vertex within the extent single precision resolves, once placed.
        const std::vector<float>& P = s.meshData->positions;
        for (size_t v = 0; v + 2 < P.size(); v += 3) {
          const glm::dvec4 w = world * glm::dvec4(P[v], P[v + 1], P[v + 2], 1.0);
          if (!(std::abs(w.x) <= kWorldExtent_m && std::abs(w.y) <= kWorldExtent_m && std::abs(w.z) <= kWorldExtent_m))
            rd.fail(ptr, fmt::format("vertex {} of mesh {} lies at ({:.3g}, {:.3g}, {:.3g}) m in the world, beyond the {:g} m "
                                     "single precision resolves",
                                     v / 3, n.mesh, w.x, w.y, w.z, kWorldExtent_m));
        }
        out.shapes.push_back(std::move(s));
      }
    }
    // KHR_lights_punctual: the light at the node's origin, shining along its −z.
    if (auto it = n.extensions.find("KHR_lights_punctual"); it != n.extensions.end() && it->second.Has("light")) {
      const int li = it->second.Get("light").GetNumberAsInt();
      const std::string lp = ptr + "/extensions/KHR_lights_punctual/light";
      if (li < 0 || static_cast<size_t>(li) >= model.lights.size()) rd.fail(lp, fmt::format("light {} does not exist", li));
      const tinygltf::Light& g = model.lights[li];
      const std::string gp = "/extensions/KHR_lights_punctual/lights/" + std::to_string(li);
      GltfLight l;
      l.name = fmt::format("{}/{}", name, g.name.empty() ? "light" + std::to_string(li) : g.name);
      if (g.type == "point") l.type = GltfLight::Type::Point;
      else if (g.type == "spot") l.type = GltfLight::Type::Spot;
      else if (g.type == "directional") l.type = GltfLight::Type::Directional;
      else rd.fail(gp + "/type", fmt::format("'{}' is not point, spot or directional", g.type));
      if (g.color.size() >= 3) l.colour = {g.color[0], g.color[1], g.color[2]};
      for (int c = 0; c < 3; ++c)
        if (!(l.colour[c] >= 0.0 && l.colour[c] <= 1e6)) rd.fail(gp + "/color", "each component must lie in [0, 10⁶]");
      if (!(l.colour.x + l.colour.y + l.colour.z > 0.0)) rd.fail(gp + "/color", "the colour is black");
      l.intensity = g.intensity;
      if (!(l.intensity >= 0.0 && l.intensity <= 1e18)) rd.fail(gp + "/intensity", "must lie in [0, 10¹⁸]");
      l.position_m = glm::dvec3(world[3]);
      const glm::dvec3 dir = glm::dmat3(world) * glm::dvec3(0.0, 0.0, -1.0);
      if (!(glm::length(dir) > 0.0)) rd.fail(ptr, "the light's node transform has no direction");
      l.direction = glm::normalize(dir);
      if (l.type == GltfLight::Type::Spot) {
        l.innerCone_rad = g.spot.innerConeAngle;
        l.outerCone_rad = g.spot.outerConeAngle;
        if (!(l.innerCone_rad >= 0.0 && l.innerCone_rad < l.outerCone_rad && l.outerCone_rad <= 1.5707963267948966))
          rd.fail(gp + "/spot", "0 ≤ innerConeAngle < outerConeAngle ≤ π/2 is required");
      }
      for (int c = 0; c < 3; ++c)
        if (!(std::abs(l.position_m[c]) <= kWorldExtent_m)) rd.fail(ptr, "the light lies beyond the scene's extent");
      out.lights.push_back(l);
    }
    if (n.camera >= 0) {
      if (static_cast<size_t>(n.camera) >= model.cameras.size()) rd.fail(ptr + "/camera", fmt::format("camera {} does not exist", n.camera));
      const tinygltf::Camera& g = model.cameras[n.camera];
      const std::string cp = "/cameras/" + std::to_string(n.camera);
      if (g.type != "perspective") rd.fail(cp + "/type", fmt::format("'{}': only perspective cameras are read", g.type));
      GltfCamera c;
      c.name = !g.name.empty() ? g.name : !n.name.empty() ? n.name : "camera" + std::to_string(n.camera);
      c.yfov_rad = g.perspective.yfov;
      if (!(c.yfov_rad > 0.0 && c.yfov_rad < 3.14159)) rd.fail(cp + "/perspective/yfov", "must lie in (0, π)");
      c.aspectRatio = g.perspective.aspectRatio > 0.0 ? g.perspective.aspectRatio : 0.0;
      const glm::dmat3 l(world);
      const glm::dvec3 f = l * glm::dvec3(0.0, 0.0, -1.0), u = l * glm::dvec3(0.0, 1.0, 0.0);
      if (!(glm::length(f) > 0.0) || !(glm::length(glm::cross(f, u)) > 1e-9 * glm::length(f) * glm::length(u)))
        rd.fail(ptr, "the camera's node transform gives it no viewing direction or no up");
      c.position_m = glm::dvec3(world[3]);
      c.forward = glm::normalize(f);
      c.up = glm::normalize(u);
      out.cameras.push_back(c);
    }
    if (level > 64) rd.fail(ptr, "the hierarchy is more than 64 nodes deep");
    for (size_t c = 0; c < n.children.size(); ++c) self(self, n.children[c], world, level + 1);
  };
  std::vector<int> roots;
  if (!model.scenes.empty()) {
    const int si = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (static_cast<size_t>(si) >= model.scenes.size()) rd.fail("/scene", fmt::format("scene {} does not exist", si));
    roots = model.scenes[si].nodes;
  } else {
    // No scenes: every node that is no other's child.
    std::vector<bool> child(model.nodes.size(), false);
    for (const auto& n : model.nodes)
      for (int c : n.children)
        if (c >= 0 && static_cast<size_t>(c) < child.size()) child[c] = true;
    for (size_t i = 0; i < model.nodes.size(); ++i)
      if (!child[i]) roots.push_back(static_cast<int>(i));
  }
  for (int r : roots) visit(visit, r, root, 0);
  if (out.shapes.empty() && out.lights.empty() && out.cameras.empty())
    throw GltfError(path + ": the scene holds no triangles, lights or cameras");
  return out;
}

}  // namespace camsim
