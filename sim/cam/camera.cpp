#include "sim/cam/camera.h"

#include <fmt/format.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <sstream>

#include "generated/version.h"
#include "sim/cam/sim_camera.h"
#include "sim/config.h"
#include "sim/default_config.h"
#include "sim/sequence.h"

namespace camsim::cam {

std::string StreamConfiguration::toString() const {
  return fmt::format("{}-{} stride {} frameSize {} buffers {}", size.toString(), pixelFormat.toString(), stride, frameSize,
                     bufferCount);
}

FrameBuffer::~FrameBuffer() {
  if (!owned_) return;
  // Planes of one buffer share its descriptor: close each once.
  std::vector<int> closed;
  for (const Plane& p : planes_)
    if (p.fd >= 0 && std::find(closed.begin(), closed.end(), p.fd.get()) == closed.end()) {
      ::close(p.fd);
      closed.push_back(p.fd);
    }
}

int Request::addBuffer(const Stream* stream, FrameBuffer* buffer) {
  if (!stream || !buffer) return -EINVAL;
  if (buffers_.count(stream)) return -EEXIST;
  buffers_[stream] = buffer;
  return 0;
}

FrameBuffer* Request::findBuffer(const Stream* stream) const {
  auto it = buffers_.find(stream);
  return it == buffers_.end() ? nullptr : it->second;
}

void Request::reuse(ReuseFlag flags) {
  status_ = RequestPending;
  sequence_ = 0;
  pending_ = 0;
  queued_ = false;
  controls_.clear();
  metadata_.clear();
  if (!(flags & ReuseBuffers)) buffers_.clear();
}

std::string Request::toString() const {
  static const char* kStatus[] = {"pending", "complete", "cancelled"};
  return fmt::format("Request(seq {} cookie {} {} buffers {})", sequence_, cookie_, kStatus[status_], buffers_.size());
}

Camera::~Camera() = default;

int Camera::acquire() {
  std::lock_guard<std::mutex> lock(stateMu_);
  if (state_ != State::Available) return -EBUSY;
  if (const int r = doAcquire(); r < 0) return r;
  state_ = State::Acquired;
  return 0;
}

int Camera::release() {
  std::lock_guard<std::mutex> lock(stateMu_);
  if (state_ == State::Running) return -EBUSY;
  if (state_ == State::Available) return 0;
  state_ = State::Available;
  streams_.clear();
  return 0;
}

int Camera::configure(CameraConfiguration* config) {
  std::lock_guard<std::mutex> lock(stateMu_);
  if (state_ != State::Acquired && state_ != State::Configured) return -EACCES;
  if (!config || config->validate() != CameraConfiguration::Valid) return -EINVAL;
  if (const int r = doConfigure(*config); r < 0) return r;
  streams_.clear();
  for (StreamConfiguration& sc : *config) {
    auto s = std::make_unique<Stream>();
    s->configuration_ = sc;
    sc.stream_ = s.get();
    s->configuration_.stream_ = s.get();
    streams_.push_back(std::move(s));
  }
  state_ = State::Configured;
  return 0;
}

std::unique_ptr<Request> Camera::createRequest(uint64_t cookie) {
  std::lock_guard<std::mutex> lock(stateMu_);
  if (state_ != State::Configured && state_ != State::Running) return nullptr;
  return std::unique_ptr<Request>(new Request(this, cookie, controls()));
}

int Camera::queueRequest(Request* request) {
  {
    std::lock_guard<std::mutex> lock(stateMu_);
    if (state_ != State::Running) return -EACCES;
    if (!request || request->camera_ != this || request->buffers_.empty()) return -EINVAL;
    if (request->queued_) return -EBUSY;
    for (const auto& [stream, buffer] : request->buffers_) {
      bool ours = false;
      for (const auto& s : streams_) ours = ours || s.get() == stream;
      if (!ours || !buffer) return -EINVAL;
    }
    request->queued_ = true;
    request->status_ = Request::RequestPending;
    request->pending_ = request->buffers_.size();
  }
  doQueue(request);
  return 0;
}

int Camera::start(const ControlList* controls) {
  std::lock_guard<std::mutex> lock(stateMu_);
  if (state_ != State::Configured) return -EACCES;
  if (const int r = doStart(controls); r < 0) return r;
  state_ = State::Running;
  return 0;
}

int Camera::stop() {
  {
    std::lock_guard<std::mutex> lock(stateMu_);
    if (state_ != State::Running) return 0;
  }
  doStop();
  std::lock_guard<std::mutex> lock(stateMu_);
  state_ = State::Configured;
  return 0;
}

void Camera::completeBuffer(Request* request, FrameBuffer* buffer, FrameBuffer::Metadata md) {
  buffer->metadata_ = std::move(md);
  if (request->pending_ > 0) --request->pending_;
  bufferCompleted.emit(request, buffer);
}

void Camera::completeRequest(Request* request, Request::Status status) {
  request->status_ = status;
  request->queued_ = false;
  requestCompleted.emit(request);
}

int FrameBufferAllocator::allocate(Stream* stream) {
  if (!stream) return -EINVAL;
  bool ours = false;
  for (const auto& s : camera_->streams()) ours = ours || s.get() == stream;
  if (!ours) return -EINVAL;
  if (buffers_.count(stream)) return -EBUSY;
  const StreamConfiguration& sc = stream->configuration();
  std::vector<std::unique_ptr<FrameBuffer>> list;
  for (unsigned i = 0; i < sc.bufferCount; ++i) {
    const int fd = ::memfd_create("camsim-frame", MFD_CLOEXEC);
    if (fd < 0) return -errno;
    if (::ftruncate(fd, sc.frameSize) != 0) {
      const int e = errno;
      ::close(fd);
      return -e;
    }
    // A processed format's planes (Y, U, V) lie one after another in the one buffer.
    std::vector<FrameBuffer::Plane> planes;
    for (const PlaneLayout& pl : processedPlanes(sc.pixelFormat, sc.size.width, sc.size.height))
      planes.push_back({fd, pl.offset, pl.length});
    if (planes.empty()) planes.push_back({fd, 0, sc.frameSize});
    auto fb = std::make_unique<FrameBuffer>(std::move(planes), i);
    fb->owned_ = true;
    list.push_back(std::move(fb));
  }
  buffers_[stream] = std::move(list);
  return static_cast<int>(sc.bufferCount);
}

int FrameBufferAllocator::free(Stream* stream) {
  auto it = buffers_.find(stream);
  if (it == buffers_.end()) return -EINVAL;
  buffers_.erase(it);
  return 0;
}

const std::vector<std::unique_ptr<FrameBuffer>>& FrameBufferAllocator::buffers(Stream* stream) const {
  static const std::vector<std::unique_ptr<FrameBuffer>> none;
  auto it = buffers_.find(stream);
  return it == buffers_.end() ? none : it->second;
}

CameraManager::CameraManager(std::vector<SimCameraSpec> sims) : specs_(std::move(sims)) {
  if (specs_.empty()) {
    specs_.push_back({"camsim:default", ""});
    if (const char* env = std::getenv("CAMSIM_CAMERAS")) {
      std::stringstream ss(env);
      for (std::string path; std::getline(ss, path, ':');)
        if (!path.empty()) specs_.push_back({"camsim:" + path, path});
    }
  }
}

CameraManager::~CameraManager() { stop(); }

int CameraManager::start() {
  if (started_) return -EBUSY;
  for (const SimCameraSpec& s : specs_) {
    try {
      Config cfg = s.configPath.empty() ? parseConfig(defaultConfigYaml(), "<built-in default.yaml>", ".", {})
                                        : loadConfigFile(s.configPath, {});
      // A rig's cameras are cameras of their own: "<id>:<name>"; in a sequence each rides the
      // rig's motion at its place on the rig.
      if (cfg.rig.empty())
        cameras_.push_back(makeSimCamera(s.id, std::move(cfg)));
      else
        for (const RigCamera& rc : cfg.rig)
          cameras_.push_back(cfg.sequence.enabled ? makeSimRigCamera(s.id + ":" + rc.name, *rc.config, rigOffsetOf(cfg, rc))
                                                  : makeSimCamera(s.id + ":" + rc.name, *rc.config));
    } catch (const ConfigError& e) {
      lastError_ = fmt::format("camera {}: {}", s.id, e.what());
      cameras_.clear();
      return -EINVAL;
    }
  }
  started_ = true;
  return 0;
}

void CameraManager::stop() {
  for (auto& c : cameras_) c->stop();
  cameras_.clear();
  started_ = false;
}

std::vector<std::shared_ptr<Camera>> CameraManager::cameras() const { return cameras_; }

std::shared_ptr<Camera> CameraManager::get(const std::string& id) const {
  for (const auto& c : cameras_)
    if (c->id() == id) return c;
  return nullptr;
}

std::string CameraManager::version() { return std::string("camsim ") + CAMSIM_VERSION; }

}  // namespace camsim::cam
