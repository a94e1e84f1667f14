// The frame interface: libcamera's application API (CameraManager → Camera →
// CameraConfiguration → FrameBufferAllocator → Request with controls → requestCompleted with
// FrameBuffer and metadata) over camsim's cameras, in our own namespace. libcamera gives an
// application no supported way to create its own Camera, Request or FrameBufferAllocator, so
// these mirror its types and semantics (the newer signatures: roles as a span, optional values
// from get, merge with a policy) and convert to libcamera's through sim/cam/libcamera_interop.h.
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "sim/cam/controls.h"
#include "sim/cam/formats.h"

namespace camsim::cam {

/// \brief A minimal libcamera Signal: connect slots (callables, free functions, or an object
/// and its member function, as libcamera's connect(obj, &Class::method)), emit to them in order.
template <typename... Args>
class Signal {
 public:
  using Slot = std::function<void(Args...)>;
  int connect(Slot s) { return add(std::move(s), nullptr); }
  template <typename T, typename R>
  int connect(T* object, R (T::*method)(Args...)) {
    return add([object, method](Args... a) { (object->*method)(a...); }, object);
  }
  /// Every slot (0), or the slot that connect() returned.
  void disconnect(int handle = 0) {
    std::lock_guard<std::mutex> lock(mu_);
    std::erase_if(slots_, [&](const auto& p) { return handle == 0 || p.first == handle; });
  }
  /// The slots connected with this object, as libcamera's disconnect(object).
  template <typename T>
  void disconnect(T* object) {
    std::lock_guard<std::mutex> lock(mu_);
    std::erase_if(objects_, [&](const auto& p) {
      if (p.second != static_cast<const void*>(object)) return false;
      std::erase_if(slots_, [&](const auto& s) { return s.first == p.first; });
      return true;
    });
  }
  void emit(Args... args) {
    std::vector<Slot> copy;
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (const auto& p : slots_) copy.push_back(p.second);
    }
    for (auto& s : copy) s(args...);
  }

 private:
  int add(Slot s, const void* object) {
    std::lock_guard<std::mutex> lock(mu_);
    slots_.emplace_back(++next_, std::move(s));
    if (object) objects_.emplace_back(next_, object);
    return next_;
  }
  std::mutex mu_;
  std::vector<std::pair<int, Slot>> slots_;
  std::vector<std::pair<int, const void*>> objects_;  ///< slots that belong to an object
  int next_ = 0;
};

enum class StreamRole { Raw, StillCapture, VideoRecording, Viewfinder };

class Stream;

/// \brief One stream's configuration, as libcamera::StreamConfiguration.
struct StreamConfiguration {
  PixelFormat pixelFormat;
  Size size;
  unsigned stride = 0, frameSize = 0, bufferCount = 0;
  Stream* stream() const { return stream_; }
  std::string toString() const;

 private:
  friend class Camera;
  Stream* stream_ = nullptr;
};

class Stream {
 public:
  const StreamConfiguration& configuration() const { return configuration_; }

 private:
  friend class Camera;
  StreamConfiguration configuration_;
};

/// \brief A set of stream configurations to validate and apply, as libcamera::CameraConfiguration.
class CameraConfiguration {
 public:
  enum Status { Valid, Adjusted, Invalid };
  virtual ~CameraConfiguration() = default;
  void addConfiguration(const StreamConfiguration& c) { config_.push_back(c); }
  StreamConfiguration& at(size_t i) { return config_.at(i); }
  const StreamConfiguration& at(size_t i) const { return config_.at(i); }
  size_t size() const { return config_.size(); }
  bool empty() const { return config_.empty(); }
  auto begin() { return config_.begin(); }
  auto end() { return config_.end(); }
  /// Makes the configuration valid, adjusting it where it can: Valid, Adjusted or Invalid.
  virtual Status validate() = 0;
  /// What the last validate() changed or refused, one line each (our addition).
  const std::vector<std::string>& adjustments() const { return adjustments_; }

 protected:
  std::vector<StreamConfiguration> config_;
  std::vector<std::string> adjustments_;
};

/// \brief A buffer of one or more planes backed by file descriptors (memfd), as libcamera's.
class FrameBuffer {
 public:
  /// A file descriptor as libcamera's SharedFD shows it (get()); also an int.
  struct Fd {
    int value = -1;
    Fd() = default;
    Fd(int v) : value(v) {}  // NOLINT: an int is a descriptor
    int get() const { return value; }
    operator int() const { return value; }  // NOLINT
  };
  struct Plane {
    Fd fd;
    unsigned offset = 0, length = 0;
  };
  struct Metadata {
    enum Status { FrameSuccess, FrameError, FrameCancelled };
    struct Plane {
      unsigned bytesused = 0;
    };
    Status status = FrameSuccess;
    unsigned sequence = 0;
    uint64_t timestamp = 0;  ///< ns
    std::vector<Plane> planes_;
    /// Bytes written per plane, as libcamera's FrameMetadata::planes().
    const std::vector<Plane>& planes() const { return planes_; }
  };
  explicit FrameBuffer(std::vector<Plane> planes, uint64_t cookie = 0) : planes_(std::move(planes)), cookie_(cookie) {}
  ~FrameBuffer();
  FrameBuffer(const FrameBuffer&) = delete;
  FrameBuffer& operator=(const FrameBuffer&) = delete;
  const std::vector<Plane>& planes() const { return planes_; }
  const Metadata& metadata() const { return metadata_; }
  uint64_t cookie() const { return cookie_; }
  void setCookie(uint64_t c) { cookie_ = c; }

 private:
  friend class Camera;
  std::vector<Plane> planes_;
  Metadata metadata_;
  uint64_t cookie_ = 0;
  bool owned_ = false;  ///< close the fds on destruction (buffers from FrameBufferAllocator)
  friend class FrameBufferAllocator;
};

class Camera;

/// \brief A capture request: controls in, buffers and metadata out, as libcamera::Request.
class Request {
 public:
  enum Status { RequestPending, RequestComplete, RequestCancelled };
  enum ReuseFlag { Default = 0, ReuseBuffers = 1 };
  using BufferMap = std::map<const Stream*, FrameBuffer*>;

  uint64_t cookie() const { return cookie_; }
  Status status() const { return status_; }
  uint32_t sequence() const { return sequence_; }
  ControlList& controls() { return controls_; }
  const ControlList& metadata() const { return metadata_; }
  const BufferMap& buffers() const { return buffers_; }
  /// 0, or -EINVAL (no stream or buffer), -EEXIST (the stream has a buffer already).
  int addBuffer(const Stream* stream, FrameBuffer* buffer);
  FrameBuffer* findBuffer(const Stream* stream) const;
  bool hasPendingBuffers() const { return pending_ > 0; }
  /// Back to pending for another queueRequest(): controls and metadata cleared, buffers kept
  /// with ReuseBuffers, else dropped.
  void reuse(ReuseFlag flags = Default);
  std::string toString() const;

 private:
  friend class Camera;
  Request(Camera* camera, uint64_t cookie, const ControlInfoMap& info)
      : camera_(camera), cookie_(cookie), controls_(info) {}
  Camera* camera_;
  uint64_t cookie_;
  Status status_ = RequestPending;
  uint32_t sequence_ = 0;
  ControlList controls_, metadata_;
  BufferMap buffers_;
  size_t pending_ = 0;
  bool queued_ = false;
};

/// \brief A camera, as libcamera::Camera: Available → Acquired → Configured → Running.
class Camera : public std::enable_shared_from_this<Camera> {
 public:
  virtual ~Camera();
  virtual const std::string& id() const = 0;
  /// 0, or -EBUSY if another user has it.
  int acquire();
  int release();
  virtual const ControlInfoMap& controls() const = 0;
  virtual const ControlList& properties() const = 0;
  /// One stream configuration per role, defaults filled in; null if a role is unsupported.
  virtual std::unique_ptr<CameraConfiguration> generateConfiguration(std::span<const StreamRole> roles) = 0;
  std::unique_ptr<CameraConfiguration> generateConfiguration(std::initializer_list<StreamRole> roles) {
    return generateConfiguration(std::span<const StreamRole>(roles.begin(), roles.size()));
  }
  /// 0; -EACCES unless acquired and stopped; -EINVAL if the configuration is not valid as given.
  int configure(CameraConfiguration* config);
  std::unique_ptr<Request> createRequest(uint64_t cookie = 0);
  /// 0; -EACCES unless running; -EINVAL for a request of another camera, without buffers, or
  /// with a buffer of a stream not configured; -EBUSY if already queued.
  int queueRequest(Request* request);
  /// 0; -EACCES unless configured. Controls, if given, apply from the first frame.
  int start(const ControlList* controls = nullptr);
  /// Completes every queued request (cancelled if not yet captured) before it returns.
  int stop();

  Signal<Request*, FrameBuffer*> bufferCompleted;
  Signal<Request*> requestCompleted;
  Signal<> disconnected;

  /// The configured streams (after configure()).
  const std::vector<std::unique_ptr<Stream>>& streams() const { return streams_; }

 protected:
  Camera() = default;
  // Backend hooks; the base class keeps the state machine.
  virtual int doConfigure(const CameraConfiguration& config) = 0;
  virtual int doStart(const ControlList* controls) = 0;
  virtual void doStop() = 0;  ///< must complete or cancel every queued request before returning
  virtual void doQueue(Request* request) = 0;
  virtual int doAcquire() { return 0; }
  /// Called by the backend when a request's buffers are done: sets metadata, emits the signals.
  void completeBuffer(Request* request, FrameBuffer* buffer, FrameBuffer::Metadata md);
  void completeRequest(Request* request, Request::Status status);
  static ControlList& mutableMetadata(Request* r) { return r->metadata_; }
  static uint32_t& sequenceOf(Request* r) { return r->sequence_; }

 private:
  enum class State { Available, Acquired, Configured, Running };
  std::mutex stateMu_;
  State state_ = State::Available;
  std::vector<std::unique_ptr<Stream>> streams_;
};

/// \brief Buffers for a configured stream: memfd planes of the stream's frameSize.
class FrameBufferAllocator {
 public:
  explicit FrameBufferAllocator(std::shared_ptr<Camera> camera) : camera_(std::move(camera)) {}
  /// The number of buffers allocated (the stream's bufferCount), or -EINVAL / -EBUSY / -ENOMEM.
  int allocate(Stream* stream);
  int free(Stream* stream);
  bool allocated() const { return !buffers_.empty(); }
  const std::vector<std::unique_ptr<FrameBuffer>>& buffers(Stream* stream) const;

 private:
  std::shared_ptr<Camera> camera_;
  std::map<Stream*, std::vector<std::unique_ptr<FrameBuffer>>> buffers_;
};

/// \brief The cameras: sim cameras from camsim configs, and real ones through libcamera.
class CameraManager {
 public:
  struct SimCameraSpec {
    std::string id;          ///< e.g. "camsim:default"
    std::string configPath;  ///< empty: the built-in default scene
  };
  /// Sim cameras from `sims`; none given: the built-in default scene, plus the configs named in
  /// the CAMSIM_CAMERAS environment variable (colon-separated paths).
  explicit CameraManager(std::vector<SimCameraSpec> sims = {});
  ~CameraManager();
  /// 0, or a negative errno (a config that fails to load is reported in lastError()).
  int start();
  void stop();
  std::vector<std::shared_ptr<Camera>> cameras() const;
  std::shared_ptr<Camera> get(const std::string& id) const;
  static std::string version();
  const std::string& lastError() const { return lastError_; }

  /// Real cameras through libcamera (one process-wide libcamera::CameraManager): their ids;
  /// returns 0, -ENODEV with a message naming the libcamera version when there are none, or
  /// -ENOTSUP when camsim was built without libcamera.
  static int realCameraIds(std::vector<std::string>& ids, std::string& message);
  /// Opening a real camera is not done yet: -ENOTSUP with a message (-ENODEV if no such camera).
  static int openRealCamera(const std::string& id, std::string& message);

 private:
  std::vector<SimCameraSpec> specs_;
  std::vector<std::shared_ptr<Camera>> cameras_;
  std::string lastError_;
  bool started_ = false;
};

}  // namespace camsim::cam
