#include "scene/embree.h"

#include <pmmintrin.h>
#include <spdlog/spdlog.h>
#include <xmmintrin.h>

#include <stdexcept>

namespace camsim {

namespace {
void onEmbreeError(void*, RTCError code, const char* str) {
  spdlog::error("embree error {}: {}", static_cast<int>(code), str ? str : "");
}
}  // namespace

EmbreeScene::EmbreeScene() {
  device_ = rtcNewDevice("verbose=0");
  if (!device_) throw std::runtime_error("embree: could not create a device");
  rtcSetDeviceErrorFunction(device_, onEmbreeError, nullptr);
  scene_ = rtcNewScene(device_);
  // Robust traversal: no cracks along shared edges, so closed meshes stay closed at any scale.
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
  check("creating the scene");
}

EmbreeScene::EmbreeScene(RTCDevice device) : device_(device) {
  rtcRetainDevice(device_);
  scene_ = rtcNewScene(device_);
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
  check("creating a child scene");
}

std::unique_ptr<EmbreeScene> EmbreeScene::makeChild() const {
  return std::unique_ptr<EmbreeScene>(new EmbreeScene(device_));
}

unsigned EmbreeScene::addInstance(const EmbreeScene& child) {
  const float identity[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  return addInstance(child, identity);
}

unsigned EmbreeScene::addInstance(const EmbreeScene& child, const float xfm[12]) {
  RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_INSTANCE);
  rtcSetGeometryInstancedScene(g, child.scene_);
  rtcSetGeometryTimeStepCount(g, 1);
  rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
  rtcCommitGeometry(g);
  const unsigned id = rtcAttachGeometry(scene_, g);
  rtcReleaseGeometry(g);
  check("adding an instance");
  return id;
}

void EmbreeScene::setInstanceMotion(unsigned id, const double* tq, int count) {
  RTCGeometry g = rtcGetGeometry(scene_, id);
  rtcSetGeometryTimeStepCount(g, static_cast<unsigned>(count));
  for (int i = 0; i < count; ++i) {
    const double* v = tq + 7 * i;
    RTCQuaternionDecomposition qd;
    rtcInitQuaternionDecomposition(&qd);
    qd.translation_x = static_cast<float>(v[0]);
    qd.translation_y = static_cast<float>(v[1]);
    qd.translation_z = static_cast<float>(v[2]);
    qd.quaternion_r = static_cast<float>(v[3]);
    qd.quaternion_i = static_cast<float>(v[4]);
    qd.quaternion_j = static_cast<float>(v[5]);
    qd.quaternion_k = static_cast<float>(v[6]);
    rtcSetGeometryTransformQuaternion(g, static_cast<unsigned>(i), &qd);
  }
  rtcCommitGeometry(g);
  check("moving an instance");
}

EmbreeScene::~EmbreeScene() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

void EmbreeScene::check(const char* what) const {
  const RTCError e = rtcGetDeviceError(device_);
  if (e != RTC_ERROR_NONE)
    throw std::runtime_error(std::string("embree failed while ") + what + " (code " +
                             std::to_string(static_cast<int>(e)) + ")");
}

unsigned EmbreeScene::addTriangles(const float* positions, size_t vertexCount,
                                   const unsigned* indices, size_t triangleCount) {
  RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, positions, 0,
                             3 * sizeof(float), vertexCount);
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, indices, 0,
                             3 * sizeof(unsigned), triangleCount);
  rtcCommitGeometry(g);
  const unsigned id = rtcAttachGeometry(scene_, g);
  rtcReleaseGeometry(g);
  check("adding a triangle mesh");
  return id;
}

unsigned EmbreeScene::addSphere(const float* xyzr) {
  RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_SPHERE_POINT);
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, xyzr, 0,
                             4 * sizeof(float), 1);
  rtcCommitGeometry(g);
  const unsigned id = rtcAttachGeometry(scene_, g);
  rtcReleaseGeometry(g);
  check("adding a sphere");
  return id;
}

void EmbreeScene::commit() {
  rtcCommitScene(scene_);
  check("building the BVH");
}

void EmbreeScene::setFlushDenormals() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

}  // namespace camsim
