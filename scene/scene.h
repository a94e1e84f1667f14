// The scene interface: geometry in Embree, materials, lights and the wavelength grid.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>
#include <memory>
#include <string>
#include <vector>

#include "scene/embree.h"
#include "scene/light.h"
#include "scene/material.h"
#include "scene/motion.h"
#include "scene/medium.h"
#include "scene/scene_desc.h"
#include "core/spectrum.h"
#include "scene/texture.h"

namespace camsim {

/// \brief Everything the integrator needs at a ray's closest hit, in double precision.
struct SurfaceHit {
  glm::dvec3 p{0.0};        ///< world position (m)
  glm::dvec3 ng{0.0};       ///< unit geometric normal, as the shape defines its outside
  glm::dvec3 ns{0.0};       ///< unit shading normal, on the same side as ng
  /// ∂p/∂u and ∂p/∂v of the texture coordinates uv01 (m per unit), zero where undefined.
  glm::dvec3 dpdu{0.0}, dpdv{0.0};
  /// ∂uv_m/∂u and ∂uv_m/∂v: how the metric texture coordinates follow uv01.
  glm::dvec2 duvmDu{0.0}, duvmDv{0.0};
  TexCoord tc;
  double t = 0.0;           ///< ray distance (m)
  double errorScale = 0.0;  ///< magnitude scale of the computation, for offsets (m)
  int object = -1;          ///< index into the scene's objects
  int material = -1;        ///< -1 for area-light geometry
  int light = -1;           ///< the area light this surface belongs to, or -1
};

/// Loads an OBJ (tinyobjloader), applying the object's transform; throws on failure.
MeshData loadObjMesh(const std::string& path, const TransformDesc& transform);
/// The same from the OBJ text itself (`name` for messages); no file is opened, `mtllib` included.
MeshData parseObjMesh(const std::string& text, const std::string& name, const TransformDesc& transform);

/// Where a ray going along d continues after crossing `hit`'s surface: the hit point moved off
/// the surface (rayOffset) to the side d goes.
glm::dvec3 pastSurface(const SurfaceHit& hit, const glm::dvec3& d);

/// \brief hit.tc with its footprints: a ray cone of width `width` (m, across the ray) arriving
/// along d covers an ellipse on the surface, width/|cosθ| long in the plane of incidence and
/// `width` across it; its two axes carried into uv01 and uv_m by the inverse of the surface's
/// texture Jacobian (least squares over the tangent plane). Left empty where the Jacobian is
/// degenerate.
TexCoord withFootprint(const SurfaceHit& hit, const glm::dvec3& d, double width);

class Scene {
 public:
  Scene(const SceneDesc& desc, const WavelengthGrid& grid);

  const WavelengthGrid& grid() const { return grid_; }
  int bands() const { return grid_.bands(); }
  const EmbreeScene& embree() const { return *embree_; }
  const std::vector<Light>& lights() const { return lights_; }
  /// How many lights render.light_selection may pick among (Light::selectable).
  int selectableLights() const;
  const std::vector<Material>& materials() const { return materials_; }
  /// Index of the environment light, or -1.
  int environment() const { return environment_; }
  /// The directional lights with a disc (suns), which rays escaping toward them see.
  const std::vector<int>& discs() const { return discs_; }
  /// True when some light is reached by BSDF rays too (area lights, environment), so direct
  /// lighting combines light and BSDF sampling with MIS.
  bool hasSampledEmitters() const { return hasSampledEmitters_; }
  /// True when some material's look depends on a sample's footprint (filtered textures): only
  /// then are footprints computed.
  bool needsFootprints() const { return needsFootprints_; }
  /// True when some surface material emits (seen by camera and BSDF rays).
  bool hasEmissiveSurfaces() const { return hasEmissiveSurfaces_; }
  size_t objectCount() const { return objects_.size(); }
  const std::string& objectName(int i) const { return objects_[i].name; }
  /// The light whose geometry object i is (an area light), or -1 for a shape of the config.
  int objectLight(int i) const { return objects_[i].light; }
  /// Object i's material index, or -1 (an area light's geometry).
  int objectMaterial(int i) const { return objects_[i].material; }
  /// The participating media; the scene's own (filling space outside every interior) or -1.
  const std::vector<Medium>& media() const { return media_; }
  int sceneMedium() const { return sceneMedium_; }
  /// True when the scene holds any medium: only then does the integrator trace medium code.
  bool hasMedia() const { return !media_.empty(); }
  /// True when some shape encloses a medium (its boundary switches media as rays cross it).
  bool hasBoundedMedia() const { return hasBoundedMedia_; }
  /// The medium object i encloses, or -1.
  int objectInterior(int i) const { return objects_[i].interior; }
  /// The medium a ray crossing object `object`'s surface along `d` enters: its interior when it
  /// goes in (against the outward normal `ng`), the scene's medium when it comes out.
  int mediumBeyond(int object, const glm::dvec3& ng, const glm::dvec3& d) const;
  /// The medium at point p at ray time `time`: inside the first medium boundary a ray from p
  /// finds from within, else the scene's.
  int mediumAt(const glm::dvec3& p, float time) const;
  /// Moves `hit` (found along direction d) past medium boundaries with no surface (material
  /// none) to the first real surface beyond; false when the ray escapes.
  bool firstSolid(const glm::dvec3& d, float time, SurfaceHit& hit) const;
  /// A number no other scene, and no other placement of this one's moving objects, has: to key
  /// what callers remember about the geometry (a new one at construction and every setShutter).
  uint64_t generation() const { return generation_; }
  /// A conservative world-space extent of the scene's geometry (m).
  double extent() const { return extent_; }

  /// Turns Embree's closest hit (instID, geomID, primID, u, v, tfar) on ray o + t·d at ray time
  /// `time` into a SurfaceHit.
  void resolveHit(const glm::dvec3& o, const glm::dvec3& d, unsigned instId, unsigned geomId, unsigned primId,
                  float u, float v, float tfar, float time, SurfaceHit& hit) const;
  /// Closest hit along o + t·d for t in (0, tMax) at ray time `time`; false when the ray escapes.
  bool intersect(const glm::dvec3& o, const glm::dvec3& d, double tMax, SurfaceHit& hit, float time = 0.0f) const;
  /// True when nothing blocks o + t·d for t in (0, tMax) at ray time `time`.
  bool unoccluded(const glm::dvec3& o, const glm::dvec3& d, double tMax, float time = 0.0f) const;

  /// Objects placed as Embree instances of a shared mesh, and the distinct meshes they share.
  size_t instancedObjects() const { return instanced_; }
  size_t sharedMeshes() const { return sharedMeshes_.size(); }
  /// True when some object moves: its geometry is then an Embree instance with motion blur.
  bool hasMovingObjects() const { return !moving_.empty(); }
  /// \brief Places the moving objects for a frame whose rays span [t0_s, t1_s] (ray time 0 at
  /// t0, 1 at t1): Embree instance time steps sampled from each trajectory, two when its motion
  /// is one linear/slerp segment over the span, more when a keyframe bends it inside. Only the
  /// instances' top-level BVH is rebuilt. Not to be called while rendering.
  void setShutter(double t0_s, double t1_s);
  /// True when some light flickers: its power depends on the ray's time.
  bool hasFlicker() const { return hasFlicker_; }
  /// True when some light moves: lights are sampled at the path's time (a moving area light is
  /// also a moving object).
  bool hasMovingLights() const { return hasMovingLights_; }
  /// The absolute time (s) of ray time τ in the current frame (setShutter's span).
  double timeOf(float tau) const { return shutterStart_s_ + static_cast<double>(tau) * shutterSpan_s_; }
  /// The world placement of moving object i's frame at ray time `time` (identity for a still one).
  Pose objectPose(int object, float time) const;
  /// Where moving area light `light`'s frame is at ray time `time`: its geometry's instance
  /// placement, which its light samples follow (identity for a still or delta light).
  Pose lightPose(int light, float time) const;
  /// True when object i moves; objectTrajectory gives its placement at any time (its motion).
  bool objectMoves(int object) const { return objects_[object].moving >= 0; }
  const Trajectory& objectTrajectory(int object) const { return moving_[objects_[object].moving].motion; }

 private:
  struct Object {
    std::string name;
    ShapeDesc::Type type;
    int material = -1;
    int light = -1;
    MeshData mesh;                 // triangles
    alignas(16) float sphere[4] = {0, 0, 0, 0};  // xyzr for Embree (16-byte aligned loads)
    glm::dvec3 centre{0.0};
    double radius = 0.0;
    Affine objectFromWorldRotation{};  // for sphere texture coordinates
    int moving = -1;                   // index into moving_, or -1
    int interior = -1;                 // the medium inside, or -1
    // An instance of a mesh shared with other objects (an asset's repeated mesh): its triangles
    // in their own frame (owned by the scene), placed by toWorld; `mesh` stays empty.
    const MeshData* shared = nullptr;
    size_t sharedIndex = 0;  // its index in sharedMeshes_ (and sharedChildren_)
    Affine toWorld{}, fromWorld{};
  };
  /// A moving object: its geometry in its own frame (a child scene), instanced with motion.
  struct Moving {
    int object = -1;
    Trajectory motion;
    std::unique_ptr<EmbreeScene> child;
    unsigned instance = 0;
    std::vector<Pose> steps{Pose{}};  // the instance's time steps for the current frame
  };
  void resolveLocal(const Object& obj, const glm::dvec3& o, const glm::dvec3& d, unsigned primId, float u, float v,
                    float tfar, SurfaceHit& hit) const;

  WavelengthGrid grid_;
  std::unique_ptr<EmbreeScene> embree_;
  std::vector<Object> objects_;  // shapes then area lights; without moving objects, Embree's geomIDs
  std::vector<Moving> moving_;
  std::unique_ptr<EmbreeScene> staticChild_;  // with moving objects: the still geometry, instanced
  std::vector<int> staticObject_;    // the still child's geomID → object
  std::vector<int> lightObject_;     // a light's geometry object, or -1 (delta lights, the environment)
  std::vector<int> instanceObject_;  // a top-level instance's geomID → moving or instanced object, or -1 (the still child)
  std::vector<std::unique_ptr<MeshData>> sharedMeshes_;       // instanced meshes, padded for Embree
  std::vector<std::unique_ptr<EmbreeScene>> sharedChildren_;  // one child scene per shared mesh
  std::vector<Material> materials_;
  std::vector<Light> lights_;
  std::vector<Medium> media_;
  int sceneMedium_ = -1;
  bool hasBoundedMedia_ = false;
  int environment_ = -1;
  std::vector<int> discs_;
  bool hasSampledEmitters_ = false;
  bool hasEmissiveSurfaces_ = false;
  bool needsFootprints_ = false;
  bool hasFlicker_ = false, hasMovingLights_ = false;
  double shutterStart_s_ = 0.0, shutterSpan_s_ = 0.0;
  double extent_ = 0.0;
  uint64_t generation_ = 0;
  size_t instanced_ = 0;
};

/// Smallest grid that renders the scene exactly: one band when every spectrum is flat over
/// [min, max] nm.
bool sceneIsGrey(const SceneDesc& desc, double min_nm = 380.0, double max_nm = 730.0);

}  // namespace camsim
