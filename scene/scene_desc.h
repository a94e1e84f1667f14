// The scene as the config describes it: shapes, materials, textures and lights, in SI units.
// Defaults live here, in the member initialisers; the parsers in sim/config/ fill these from YAML.
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/spectrum.h"
#include "scene/motion.h"

namespace camsim {

/// How far from the origin the scene may reach, in metres: single precision (the ray tracer's)
/// still resolves 6 cm at 10⁶ m. Config positions and every mesh vertex in the world stay within.
inline constexpr double kWorldExtent_m = 1e6;

/// \brief Object-to-world placement: scale, then rotate about x, y, z (in that order), then translate.
struct TransformDesc {
  glm::dvec3 translate_m{0.0};
  glm::dvec3 rotate_deg{0.0};
  glm::dvec3 scale{1.0};
};

/// \brief Triangles of one object, in world space (or, for an instanced mesh, its own frame),
/// with per-vertex attributes.
struct MeshData {
  std::vector<float> positions;      ///< xyz per vertex, plus one padding float for Embree
  std::vector<unsigned> indices;     ///< 3 per triangle
  std::vector<glm::vec3> normals;    ///< per vertex, empty for flat shading
  std::vector<glm::vec2> uv01, uv_m; ///< per vertex
};

/// \brief An image file's bytes held in memory (an asset's embedded or referenced texture),
/// decoded when the scene is built; `name` says where it came from, for messages.
struct EncodedImage {
  std::string bytes, name;
};

/// \brief A reflectance that may vary over a surface.
struct TextureDesc {
  enum class Kind { Uniform, Checker, Image, SlantedEdge, SiemensStar, ColourChart };
  Kind kind = Kind::Uniform;
  Spectrum value = Spectrum::constant(0.5);  ///< Uniform
  Spectrum a = Spectrum::constant(0.9);      ///< Checker: the square at the origin
  Spectrum b = Spectrum::constant(0.05);     ///< Checker: the other squares
  double squareSize_m = 0.05;                ///< Checker: edge of one square on the surface
  std::string imagePath;                     ///< Image: resolved path
  /// Image: the file's bytes instead of a path; with neither, a constant texel of 1.
  std::shared_ptr<const EncodedImage> imageData;
  glm::dvec3 imageFactor{1.0};               ///< Image: multiplies each texel's RGB (glTF's baseColorFactor)
  bool imageSrgb = true;                     ///< Image: decode sRGB transfer to linear
  double edgeAngle_rad = 5.0 * 3.14159265358979323846 / 180.0;  ///< SlantedEdge: tilt from the v axis
  int spokes = 36;                           ///< SiemensStar: dark/light sector pairs
};

/// \brief A dielectric's index of refraction: constant, or Sellmeier's formula
/// n²(λ) = 1 + Σ Bᵢλ²/(λ² − Cᵢ) with λ in µm (a glass maker's catalogue coefficients).
struct IorDesc {
  double constant = 1.5;
  bool sellmeier = false;
  double B[3] = {0, 0, 0}, C_um2[3] = {0, 0, 0};
  double at(double nm) const;
};

/// \brief An image map of a material parameter (read linear, not sRGB): the file, the channel a
/// scalar is read from (0 R, 1 G, 2 B), and a scale.
struct MapDesc {
  std::string path;  ///< resolved; empty: no map
  std::shared_ptr<const EncodedImage> data;  ///< the file's bytes instead of a path
  int channel = 0;
  double scale = 1.0;
  bool present() const { return !path.empty() || data; }
};

struct MaterialDesc {
  /// Interface: no surface at all, only the boundary of a medium (light crosses it unchanged).
  enum class Type { Lambert, Phong, Emissive, Conductor, Dielectric, Plastic, MetallicRoughness, Interface };
  std::string name;
  Type type = Type::Lambert;
  TextureDesc albedo;                          ///< Lambert ρ, Phong diffuse kd, Plastic's base
  Spectrum specular = Spectrum::constant(0.04); ///< Phong ks (a dielectric's few per cent)
  double exponent = 20.0;                      ///< Phong exponent n
  Spectrum emission = Spectrum::constant(1.0); ///< Emissive: relative spectral shape
  double radiance_W_per_sr_m2 = 1.0;           ///< Emissive: radiance over the grid range
  /// Conductor, Dielectric, Plastic: GGX roughness along the surface's u and v directions
  /// (α = roughness²); 0 is a mirror or a clear interface.
  glm::dvec2 roughness{0.3, 0.3};
  Spectrum n = Spectrum::constant(1.0), k = Spectrum::constant(0.0);  ///< Conductor: n + ik
  std::string metal;                          ///< Conductor: the tabulated metal, or "" for given n, k
  IorDesc ior;                                ///< Dielectric, Plastic (the coating): relative to the outside
  double metallic = 1.0;                      ///< MetallicRoughness (glTF 2.0's): 0 dielectric, 1 metal
  /// Tangent-space normals (OpenGL's convention: +x along ∂p/∂u, +y along ∂p/∂v), each
  /// n = normalize((2c − 1)·(scale, scale, 1)) as glTF's normalTexture; any reflecting material.
  MapDesc normalMap;
  /// Multiplies `roughness` (glTF's metallicRoughnessTexture holds it in G); GGX materials.
  MapDesc roughnessMap;
  /// Multiplies `metallic` (glTF's in B); MetallicRoughness only.
  MapDesc metallicMap;
};

struct ShapeDesc {
  enum class Type { Sphere, Rectangle, Box, Mesh };
  std::string name;
  Type type = Type::Sphere;
  double radius_m = 0.5;                 ///< Sphere
  glm::dvec2 size_m{1.0, 1.0};           ///< Rectangle, in its local xy plane, normal +z
  glm::dvec3 boxSize_m{1.0, 1.0, 1.0};   ///< Box, centred on the local origin
  std::string meshPath;                  ///< Mesh: resolved OBJ path
  /// Mesh: triangles given in their own frame (an imported asset's), placed by `placement`; a
  /// mesh shared by several shapes is one Embree instance per shape. Null: read meshPath.
  std::shared_ptr<const MeshData> meshData;
  /// With meshData: the affine map from the mesh's frame to the world, column-major 3 × 4
  /// (three columns of the linear part, then the translation).
  double placement[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  TransformDesc transform;
  int material = 0;                      ///< index into SceneDesc::materials
  /// The medium filling the closed shape's inside (index into SceneDesc::media), or -1. Its
  /// outside is the scene's medium: media do not nest.
  int interior = -1;
  /// The object's placement over time (translation and rotation; the transform's scale stays),
  /// or empty for a still object. Only a trajectory that moves is kept here.
  Trajectory motion;
};

/// \brief An equirectangular environment map: linear RGB per texel, rows from the zenith (+z,
/// θ = 0) down to the nadir, columns by azimuth φ = 2π·(x + ½)/width + rotation from +x toward +y.
struct EnvironmentMapDesc {
  int width = 0, height = 0;
  std::vector<float> rgb;  ///< 3 per texel, row-major, ≥ 0
  double rotate_rad = 0.0;
  /// Light samples drawn in proportion to each texel's radiance × sinθ (true), or uniformly over
  /// the sphere (false: only to measure what the importance sampling gains).
  bool importance = true;
};

/// \brief An analytic clear sky (scene/sky.h: Preetham et al. 1999) in absolute units: its
/// luminance and colour follow from the turbidity and the sun's place.
struct SkyDesc {
  double turbidity = 3.0;
  glm::dvec3 toSun{0.0, 0.0, 1.0};  ///< unit, z up, at or above the horizon
  /// Below the horizon: a Lambertian ground of this albedo lit by the sky (and the sun when
  /// groundSeesSun), radiance albedo·E/π; 0 leaves it black.
  double groundAlbedo = 0.0;
  bool groundSeesSun = true;
  bool importance = true;  ///< light samples by radiance (else uniform over the sphere)
};

/// \brief A light. Its strength is the radiometric quantity of its type over the grid's
/// wavelength range, after any unit or photometric conversion (scene/light_units.h).
struct LightDesc {
  enum class Type { Point, Spot, Directional, SphereArea, RectArea, Environment };
  std::string name;
  Type type = Type::Point;
  Spectrum spectrum = Spectrum::constant(1.0);  ///< relative spectral shape
  double intensity_W_per_sr = 1.0;     ///< point, spot (on axis)
  double irradiance_W_per_m2 = 1.0;    ///< directional, on a surface facing it
  double radiance_W_per_sr_m2 = 1.0;   ///< sphere and rectangle area lights, environment
  glm::dvec3 position_m{0.0, 0.0, 1.0};
  glm::dvec3 direction{0.0, 0.0, -1.0};  ///< spot axis; directional: the way the light travels
  double innerAngle_rad = 20.0 * 3.14159265358979323846 / 180.0;  ///< spot: full intensity inside
  double outerAngle_rad = 30.0 * 3.14159265358979323846 / 180.0;  ///< spot: zero outside
  double radius_m = 0.1;                 ///< sphere area light
  /// Directional: the angular diameter of its disc (the sun: 0.533°), 0 for a delta direction.
  /// Its irradiance at normal incidence is then that of the whole disc, of radiance E/(π·sin²α).
  double angularDiameter_rad = 0.0;
  glm::dvec2 size_m{0.5, 0.5};           ///< rectangle area light (emits along local +z)
  /// Rectangle: light samples uniform in the solid angle it subtends (Ureña et al. 2013), or
  /// uniform in its area (false: to measure what the solid angle gains).
  bool solidAngleSampling = true;
  /// Uniform environment: light samples cosine-weighted about the receiving surface's normal
  /// (over both sides for one that transmits), or uniform over the sphere (false: to measure
  /// what the cosine gains). Points in a medium take the sphere either way.
  bool cosineSampling = true;
  TransformDesc transform;               ///< rectangle area light placement
  /// Environment: a map whose mean radiance over the sphere is radiance_W_per_sr_m2, or null
  /// for a uniform sky.
  std::shared_ptr<const EnvironmentMapDesc> map;
  /// Environment: an analytic sky (then map is null, and the spectrum and radiance given are the
  /// sky's mean over the upper hemisphere, for metadata and the automatic wavelength grid).
  std::shared_ptr<const SkyDesc> sky;
  /// Flicker: the power scaled by 1 + depth·cos(2π·f·t + φ) at time t (s) of a sequence; its
  /// mean over a period is the power given. frequency 0: steady.
  double flickerFrequency_Hz = 0.0, flickerDepth = 0.0, flickerPhase_rad = 0.0;
  /// The light's motion over a sequence. A point, spot or directional light at time t: its
  /// position is the pose's translation and its direction the pose's rotation of `direction`. A
  /// sphere: its centre is the pose's translation. A rectangle: the pose replaces its transform's
  /// translation and rotation (the scale stays). Empty: still.
  Trajectory motion;
};

/// The quantity a light of this type carries: intensity, irradiance or radiance.
inline double radiometricStrength(const LightDesc& d) {
  switch (d.type) {
    case LightDesc::Type::Point:
    case LightDesc::Type::Spot: return d.intensity_W_per_sr;
    case LightDesc::Type::Directional: return d.irradiance_W_per_m2;
    default: return d.radiance_W_per_sr_m2;
  }
}

/// \brief A density grid (from an OpenVDB file), stored dense: voxel (i, j, k) of the grid's
/// index space holds values[((k − lo.z)·ny + (j − lo.y))·nx + (i − lo.x)] at its centre, the
/// integer point (i, j, k); between centres the density is trilinear, and zero a voxel beyond.
struct DensityGridDesc {
  std::string source;               ///< file and grid name, for messages and metadata
  int lo[3] = {0, 0, 0};            ///< index of the first voxel
  int n[3] = {0, 0, 0};             ///< voxels along x, y, z
  std::vector<float> values;        ///< ≥ 0, finite
  float maxValue = 0.0f;
  /// World → index: index = A·world + b (row-major 3×3 A, then b), the grid's linear transform.
  double worldToIndex[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  double voxelSize_m = 1.0;         ///< the largest voxel edge in world space
};
/// The file holds no grid of the name asked for (the config's `grid` key is at fault, not `file`).
struct MissingGridError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// Reads float grid `grid` of an OpenVDB file, dense over its active voxels' bounding box, at
/// most `memoryLimit_MiB` of it; throws std::runtime_error naming the file and the grid.
std::shared_ptr<const DensityGridDesc> loadVdbDensity(const std::string& path, const std::string& grid,
                                                     double memoryLimit_MiB);

/// \brief A participating medium (haze, fog, smoke, murky water): absorption and
/// scattering coefficients per metre and a Henyey–Greenstein phase function of asymmetry g.
struct MediumDesc {
  std::string name;
  Spectrum sigmaA_per_m = Spectrum::constant(0.0);
  Spectrum sigmaS_per_m = Spectrum::constant(0.0);
  double g = 0.0;  ///< mean cosine of the scattering angle: 0 isotropic, > 0 forward
  /// A heterogeneous medium: the coefficients scale by this density (null: homogeneous).
  std::shared_ptr<const DensityGridDesc> density;
};

struct SceneDesc {
  std::vector<MaterialDesc> materials;
  std::vector<MediumDesc> media;
  int sceneMedium = -1;  ///< the medium filling space outside every shape's interior, or -1 (vacuum)
  std::vector<ShapeDesc> shapes;
  std::vector<LightDesc> lights;
};

}  // namespace camsim
