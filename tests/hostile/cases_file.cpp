// Files that are not what they claim: folders, FIFOs, devices, links to them, second YAML
// documents, EXR headers that claim huge images, textures with NaN texels. Each is refused with
// the file (and the key that named it) before anything is written; none blocks or fills memory.
#include <cstdint>
#include <iterator>
#include <tuple>

#include "hostile_case.h"

namespace camsim::hostile {

namespace {

// A scene whose one object or material names a file: `entry` is the YAML for it.
std::string sceneWith(const std::string& materials, const std::string& objects) {
  return std::string("render: {spp: 1, bands: 1}\n"
                     "camera: {position_m: [0, -2, 0.5], look_at_m: [0, 0, 0.3]}\n"
                     "sensor: {resolution_px: [16, 12], pixel_pitch_um: 30, cfa: mono}\n"
                     "lights: [{type: point, position_m: [0, -1, 2], power_W: 10}]\n") +
         "materials: " + materials + "\nobjects: " + objects + "\n";
}

// The special files a config can point at, made by `setup` in the case's folder.
struct Special {
  const char* tag;
  const char* path;
  const char* setup;
  const char* reason;
};
const Special kSpecials[] = {
    {"a_folder", "it", "mkdir it", "is a folder"},
    {"a_fifo", "it", "mkfifo it", "a FIFO"},
    {"dev_zero", "/dev/zero", "", "a character device"},
    {"dev_null", "/dev/null", "", "a character device"},
    {"a_link_to_dev_zero", "it", "ln -s /dev/zero it", "a character device"},
    {"a_link_to_a_fifo", "it", "mkfifo f && ln -s f it", "a FIFO"},
};

}  // namespace

void fileCases(std::vector<Case>& v) {
  static std::vector<std::string> names;  // Case holds const char*: the generated names live here
  names.reserve(256);
  auto name = [&](const std::string& n) { return names.emplace_back(n).c_str(); };
  for (const Special& s : kSpecials) {
    const std::string p = s.path;
    v.push_back({name(std::string("config_is_") + s.tag), "file", {}, "render " + p + " --out out", 2,
                 {p + ":1:1: ", s.reason}, s.setup});
    v.push_back({name(std::string("preset_is_") + s.tag), "file", {{"scene.yaml", "sensor: {preset: " + p + "}\n"}},
                 "render scene.yaml --out out", 2, {"sensor.preset", s.reason}, s.setup});
    v.push_back({name(std::string("expose_input_is_") + s.tag), "file", {}, "expose " + p + " --out out", 2,
                 {p + ": cannot read the irradiance EXR", s.reason}, s.setup});
    v.push_back({name(std::string("converge_reference_is_") + s.tag), "file", {{"scene.yaml", kScene}},
                 "converge scene.yaml --max-spp 1 --reference " + p + " --out out", 2,
                 {p + ": cannot read the reference", s.reason}, s.setup});
    v.push_back({name(std::string("characterize_config_is_") + s.tag), "file", {},
                 "characterize " + p + " --out out", 2, {p + ":1:1: ", s.reason}, s.setup});
    v.push_back({name(std::string("camera_config_is_") + s.tag), "file", {}, "cameras " + p, 2, {p, s.reason}, s.setup});
  }
  // Meshes and textures named by a config.
  for (const Special& s : kSpecials) {
    if (std::string(s.path)[0] == '/') continue;  // resolved beside the config: "it" only
    v.push_back({name(std::string("mesh_is_") + s.tag), "file",
                 {{"scene.yaml", sceneWith("{m: {type: lambert}}", "[{shape: mesh, file: it, material: m}]")}},
                 "render scene.yaml --out out", 2, {"objects.0.file", "it"}, s.setup});
    v.push_back({name(std::string("texture_is_") + s.tag), "file",
                 {{"scene.yaml", sceneWith("{m: {type: lambert, albedo: {image: it}}}",
                                           "[{shape: rectangle, size_m: [1, 1], material: m}]")}},
                 "render scene.yaml --out out", 2, {"materials.m.albedo.image", "it"}, s.setup});
  }
  // Names that are not UTF-8 (they go to metadata.json): refused when the config is read, not
  // after the render by the JSON writer.
  v.push_back({"object_name_not_utf8", "file",
               {{"scene.yaml", sceneWith("{m: {type: lambert}}", "[{name: b\xFF" "d, shape: sphere, radius_m: 1, material: m}]")}},
               "render scene.yaml --out out", 2, {"objects.0.name: not valid UTF-8 (byte 1 is 0xFF)"}});
  v.push_back({"object_name_truncated_utf8", "file",
               {{"scene.yaml", sceneWith("{m: {type: lambert}}", "[{name: b\xC3" "(d, shape: sphere, radius_m: 1, material: m}]")}},
               "render scene.yaml --out out", 2, {"objects.0.name: not valid UTF-8 (byte 1 is 0xC3)"}});
  v.push_back({"material_name_not_utf8", "file",
               {{"scene.yaml", sceneWith("{m\xFE: {type: lambert}}", "[{shape: sphere, radius_m: 1, material: m}]")}},
               "render scene.yaml --out out", 2, {"not valid UTF-8 (byte 1 is 0xFE)"}});
  v.push_back({"light_name_overlong_utf8", "file",
               {{"scene.yaml", "lights: [{type: point, name: x\xC0\xAF, power_W: 1}]\n"}},
               "render scene.yaml --out out", 2, {"lights.0.name: not valid UTF-8 (byte 1 is 0xC0)"}});
  // Image textures whose header claims more than memory allows, or no format camsim reads: the
  // size comes from the header, before OpenCV decodes (and allocates) anything.
  const auto png = [](uint32_t w, uint32_t h) {
    std::string s("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR", 16);
    for (uint32_t v : {w, h})
      for (int k = 3; k >= 0; --k) s += static_cast<char>((v >> (8 * k)) & 0xFF);
    return s + std::string("\x08\x02\0\0\0\0\0\0\0", 9) + std::string(200, 'x');
  };
  const std::string texScene = sceneWith("{m: {type: lambert, albedo: {image: {file: t.png}}}}",
                                         "[{shape: rectangle, size_m: [1, 1], material: m}]");
  v.push_back({"texture_header_claims_8000_squared", "file", {{"scene.yaml", texScene}, {"t.png", png(8000, 8000)}},
               "render scene.yaml --out out --set render.memory_limit_MiB=512", 2,
               {"materials.m.albedo.image.file: ", "a 8000×8000 texture needs about 2441 MiB to decode", "render.memory_limit_MiB = 512"}});
  v.push_back({"texture_header_claims_100000_squared", "file", {{"scene.yaml", texScene}, {"t.png", png(100000, 100000)}},
               "render scene.yaml --out out", 2, {"materials.m.albedo.image.file: ", "the PNG header says 100000×100000 px"}});
  v.push_back({"texture_header_claims_zero_width", "file", {{"scene.yaml", texScene}, {"t.png", png(0, 10)}},
               "render scene.yaml --out out", 2, {"materials.m.albedo.image.file: ", "the PNG header says 0×10 px"}});
  v.push_back({"texture_is_a_gif", "file", {{"scene.yaml", texScene}, {"t.png", "GIF89a" + std::string(100, '\0')}},
               "render scene.yaml --out out", 2, {"materials.m.albedo.image.file: ", "not a format camsim reads"}});
  v.push_back({"texture_jpeg_without_a_frame_header", "file",
               {{"scene.yaml", texScene}, {"t.png", std::string("\xFF\xD8\xFF\xE0\0\x10JFIF", 10) + std::string(64, '\0')}},
               "render scene.yaml --out out", 2, {"materials.m.albedo.image.file: ", "a damaged JPEG header"}});
  // Text yaml-cpp reads as an empty document (found by fuzz_config): an error, not an empty scene.
  v.push_back({"config_that_parses_to_nothing", "file", {{"scene.yaml", ", 1], focal_length_mm: 1}\nsensor: {a: 1}\n"}},
               "render scene.yaml --out out", 2, {"scene.yaml:1:1: YAML syntax error: the text parses to nothing"}});
  v.push_back({"config_second_document_after_an_end_marker", "file", {{"scene.yaml", std::string(kScene) + "...\nrender: {spp: 2}\n"}},
               "render scene.yaml --out out", 2, {"scene.yaml:8:1: a second YAML document (after '...')"}});
  // Face indices past the lists (found by fuzz_obj: the normal was read out of bounds).
  for (const auto& [name, obj, why] : std::vector<std::tuple<const char*, const char*, const char*>>{
           {"mesh_normal_index_out_of_range", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//2 2//1 3//1\n", "normal index out of range"},
           {"mesh_texcoord_index_out_of_range", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/5 3/1\n", "texture coordinate index out of range"},
           {"mesh_vertex_index_out_of_range", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "index out of range"},
           // Vertices beyond the world single precision resolves, or not numbers; normals without a direction.
           {"mesh_vertex_beyond_the_world", "v 0 0 0\nv 2e6 0 0\nv 0 1 0\nf 1 2 3\n", "vertex 2 (2e+06, 0, 0) lies at (2e+06, 0, -3) m"},
           {"mesh_vertex_of_1e300", "v 0 0 0\nv 1 0 0\nv 0 1e300 0\nf 1 2 3\n", "line 3: '1e300' is not a finite float"},
           {"mesh_vertex_of_1e30", "v 0 0 0\nv 1 0 0\nv 0 1e30 0\nf 1 2 3\n", "vertex 3 (0, 1e+30, 0) lies at (0, 1e+30, -3) m"},
           {"mesh_vertex_is_not_a_number", "v 0 0 0\nv 1 0 0\nv 0 1.0x 0\nf 1 2 3\n", "line 3: '1.0x' is not a finite float"},
           {"mesh_vertex_is_nan", "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n", "line 3: 'nan' is not a finite float"},
           {"mesh_normal_is_zero", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nf 1//1 2//1 3//1\n", "normal 1 (0, 0, 0) has no direction"},
           {"mesh_normal_is_nan", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 nan 1\nf 1//1 2//1 3//1\n", "line 4: 'nan' is not a finite float"}})
    v.push_back({name, "file",
                 {{"scene.yaml", sceneWith("{m: {type: lambert}}", "[{shape: mesh, file: m.obj, material: m, transform: {translate_m: [0, 0, -3]}}]")}, {"m.obj", obj}},
                 "render scene.yaml --out out", 2, {"objects.0.file", "m.obj", why}});
  // Each vertex within bounds, the transform within bounds, the placed mesh beyond the world.
  v.push_back({"mesh_scaled_beyond_the_world", "file",
               {{"scene.yaml", sceneWith("{m: {type: lambert}}", "[{shape: mesh, file: m.obj, material: m, transform: {scale: [1e5, 1e5, 1e5]}}]")},
                {"m.obj", "v 0 0 0\nv 100 0 0\nv 0 1 0\nf 1 2 3\n"}},
               "render scene.yaml --out out", 2, {"objects.0.file", "m.obj", "vertex 2 (100, 0, 0) lies at (1e+07, 0, 0) m"}});
  // Second documents.
  v.push_back({"config_holds_two_documents", "file", {{"scene.yaml", std::string(kScene) + "---\nrender: {spp: 4}\n"}},
               "render scene.yaml --out out", 2, {"scene.yaml:7:1: a second YAML document"}});
  v.push_back({"config_holds_an_empty_second_document", "file", {{"scene.yaml", std::string(kScene) + "---\n---\n"}},
               "render scene.yaml --out out", 2, {"scene.yaml:", "a second YAML document"}});
  v.push_back({"preset_holds_two_documents", "file",
               {{"scene.yaml", "sensor: {preset: p.yaml}\n"}, {"p.yaml", "sensor: {adc_bits: 10}\n---\nsensor: {adc_bits: 12}\n"}},
               "render scene.yaml --out out", 2, {"p.yaml:2:1: a second YAML document"}});
  // An OBJ's mtllib names a FIFO: camsim reads no MTL file, so it neither blocks nor fails on
  // it; a mesh with no faces is still refused, naming the mesh.
  v.push_back({"mesh_mtllib_is_a_fifo", "file",
               {{"scene.yaml", sceneWith("{m: {type: lambert}}", "[{shape: mesh, file: m.obj, material: m}]")},
                {"m.obj", "mtllib it\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"}},
               "render scene.yaml --out out", 2, {"objects.0.file", "m.obj", "no faces"}, "mkfifo it"});
  // Irradiance EXRs for expose whose band edges or layers are wrong (camsim_exr_forge writes them
  // from a real 8×8, 16-band render). A band edge of +inf used to crash the preview's D65 lookup.
  const std::string render8 = "{camsim} render --out r --set sensor.resolution_px=[8,8] --set render.spp=1 >/dev/null 2>&1 && ";
  const std::string expose8 = "expose x.exr --out out --set sensor.resolution_px=[8,8]";
  const std::pair<const char*, std::vector<std::string>> forged[] = {
      {"--floats camsim.band_lower_nm=380 --floats camsim.band_upper_nm=inf", {"band 0 spans 380–inf nm", "finite, increasing"}},
      {"--floats camsim.band_lower_nm=nan --floats camsim.band_upper_nm=730", {"band 0 spans nan–730 nm"}},
      {"--floats camsim.band_lower_nm=730 --floats camsim.band_upper_nm=380", {"band 0 spans 730–380 nm"}},
      {"--floats camsim.band_lower_nm=100 --floats camsim.band_upper_nm=150", {"band 0 spans 100–150 nm", "200–2500 nm"}},
      {"--floats camsim.band_lower_nm=380,500 --floats camsim.band_upper_nm=450,730", {"band 1 starts at 500 nm but band 0 ends at 450 nm"}},
      {"--floats camsim.band_lower_nm=380,400 --floats camsim.band_upper_nm=400,500,730", {"not a camsim irradiance EXR"}},
      {"--drop E.b05", {"channel E.b05 is missing"}},
      {"--add foo", {"unexpected channel 'foo'"}},
      {"--add E.b16", {"unexpected channel 'E.b16'"}},
      {"--nan E.b03", {"channel E.b03 holds a negative or non-finite irradiance at pixel (0, 0)"}},
      {"--drop E.b00", {"channel E.b00 is missing"}},
  };
  const char* forgedNames[] = {"expose_band_edge_infinite", "expose_band_edge_nan", "expose_band_edges_decreasing",
                               "expose_band_edges_outside_the_tables", "expose_band_edges_with_a_gap",
                               "expose_band_edge_counts_differ", "expose_band_layer_missing", "expose_extra_layer",
                               "expose_extra_band_layer", "expose_nan_irradiance", "expose_first_band_missing"};
  for (size_t i = 0; i < std::size(forged); ++i) {
    std::vector<std::string> expect = {"x.exr: "};
    expect.insert(expect.end(), forged[i].second.begin(), forged[i].second.end());
    v.push_back({forgedNames[i], "file", {}, expose8, 2, expect,
                 render8 + "{forge} r/irradiance.exr x.exr " + forged[i].first + " && rm -r r"});
  }
  v.push_back({"expose_an_electrons_exr", "file", {}, expose8, 2, {"x.exr: not a camsim irradiance EXR"},
               "{camsim} render --out r --set sensor.resolution_px=[8,8] --set render.spp=1 --set output.electrons_exr=true "
               ">/dev/null 2>&1 && mv r/electrons.exr x.exr && rm -r r"});
  // A header attribute claiming more bytes than the file holds (fuzz_exr: OpenEXR filled a 2 GB
  // float vector for a 5 KB file): refused before the library reads the header.
  v.push_back({"expose_exr_attribute_claims_2_GB", "file",
               {{"x.exr", std::string("\x76\x2f\x31\x01\x02\x00\x00\x00", 8) + std::string("camsim.band_lower_nm\0floatvector\0", 33) +
                              std::string("\xff\xff\xff\x7f", 4) + std::string(64, '\0')}},
               "expose x.exr --out out", 2,
               {"x.exr: cannot read the irradiance EXR: header attribute 'camsim.band_lower_nm' (floatvector) claims "
                "2147483647 bytes, but the file holds 64 more"}});
  // An EXR whose header claims 30000 × 30000 px: refused from the header, before allocating.
  v.push_back({"expose_exr_header_claims_a_huge_image", "file", {}, "expose big.exr --out out", 2,
               {"big.exr: cannot read the irradiance EXR", "30000x30000 px", "render.memory_limit_MiB"},
               "{camsim} render --out r --set sensor.resolution_px=[8,8] --set render.spp=1 >/dev/null 2>&1 && "
               "/usr/bin/python3 -c \"import sys; d=open('r/irradiance.exr','rb').read(); "
               "i=d.index(b'dataWindow'); j=i+len(b'dataWindow\\0box2i\\0')+4; "
               "import struct; d=d[:j]+struct.pack('<4i',0,0,29999,29999)+d[j+16:]; open('big.exr','wb').write(d)\" && rm -r r"});
}

}  // namespace camsim::hostile
