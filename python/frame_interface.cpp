// The frame interface from Python: camsim.CameraManager lists the sim cameras (the built-in
// scene, CAMSIM_CAMERAS, or the configs given), a Camera configures raw and processed streams,
// takes controls by libcamera's names, queues requests and hands back frames as numpy arrays.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <sys/mman.h>

#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "sim/cam/camera.h"

namespace py = pybind11;
using namespace camsim::cam;

namespace {

StreamRole roleOf(const std::string& r) {
  if (r == "raw") return StreamRole::Raw;
  if (r == "viewfinder") return StreamRole::Viewfinder;
  if (r == "still") return StreamRole::StillCapture;
  if (r == "video") return StreamRole::VideoRecording;
  throw py::value_error("stream role '" + r + "' is not one of: raw, viewfinder, still, video");
}

// A Python value as the control's type (libcamera's names: ExposureTime µs, AnalogueGain, ...).
ControlValue toControlValue(const ControlId& id, const py::handle& v) {
  switch (id.type) {
    case ControlType::Bool: return v.cast<bool>();
    case ControlType::Int32: return v.cast<int32_t>();
    case ControlType::Int64: return v.cast<int64_t>();
    case ControlType::Float: return v.cast<float>();
    case ControlType::String: return v.cast<std::string>();
    case ControlType::Int32Array: return v.cast<std::vector<int32_t>>();
    case ControlType::Int64Array: return v.cast<std::vector<int64_t>>();
    case ControlType::FloatArray: return v.cast<std::vector<float>>();
    default: break;
  }
  throw py::value_error(std::string("control ") + id.name + " cannot be set from Python");
}

py::object toPython(const ControlValue& v) {
  return std::visit([](const auto& x) -> py::object {
    using T = std::decay_t<decltype(x)>;
    if constexpr (std::is_same_v<T, std::monostate>) return py::none();
    else if constexpr (std::is_same_v<T, Size>) return py::make_tuple(x.width, x.height);
    else return py::cast(x);
  }, v);
}

py::dict toDict(const ControlList& list) {
  py::dict d;
  for (const auto& [id, value] : list) d[py::str(id->name)] = toPython(value);
  return d;
}

class PyCamera {
 public:
  explicit PyCamera(std::shared_ptr<Camera> c) : cam_(std::move(c)) {
    if (cam_->acquire() != 0) throw py::value_error("camera " + cam_->id() + " is in use");
    cam_->requestCompleted.connect(this, &PyCamera::completed);
  }
  ~PyCamera() { close(); }

  void close() {
    if (!cam_) return;
    if (running_) cam_->stop();
    running_ = false;
    cam_->requestCompleted.disconnect(this);
    requests_.clear();
    alloc_.reset();
    cam_->release();
    cam_.reset();
  }

  std::string id() const { return live().id(); }

  py::dict controls() const {
    py::dict d;
    for (const auto& [id, info] : live().controls())
      d[py::str(id->name)] = py::make_tuple(toPython(info.min), toPython(info.max), toPython(info.def));
    return d;
  }

  // Validates and applies the streams (roles with an optional pixel format name); returns each
  // stream's configuration and what validation adjusted.
  py::dict configure(const std::vector<std::pair<std::string, std::optional<std::string>>>& streams, unsigned buffers) {
    if (running_) throw py::value_error("stop() the camera before configuring it");
    std::vector<StreamRole> roles;
    for (const auto& s : streams) roles.push_back(roleOf(s.first));
    config_ = live().generateConfiguration(std::span<const StreamRole>(roles));
    if (!config_) throw py::value_error("this camera gives one raw and one processed stream at most");
    for (size_t i = 0; i < streams.size(); ++i) {
      if (streams[i].second) {
        const PixelFormat f = PixelFormat::fromString(*streams[i].second);
        if (!f) throw py::value_error("unknown pixel format '" + *streams[i].second + "'");
        config_->at(i).pixelFormat = f;
      }
      if (buffers) config_->at(i).bufferCount = buffers;
    }
    const auto status = config_->validate();
    if (status == CameraConfiguration::Invalid || live().configure(config_.get()) != 0)
      throw py::value_error("the configuration is invalid: " + join(config_->adjustments()));
    alloc_ = std::make_unique<FrameBufferAllocator>(cam_);
    requests_.clear();
    free_.clear();
    // One request per buffer slot, each with a buffer of every stream.
    unsigned slots = ~0u;
    for (size_t i = 0; i < config_->size(); ++i) {
      const int n = alloc_->allocate(config_->at(i).stream());
      if (n <= 0) throw py::value_error("cannot allocate buffers");
      slots = std::min(slots, static_cast<unsigned>(n));
    }
    for (unsigned k = 0; k < slots; ++k) {
      auto r = live().createRequest(k);
      for (size_t i = 0; i < config_->size(); ++i)
        r->addBuffer(config_->at(i).stream(), alloc_->buffers(config_->at(i).stream())[k].get());
      free_.push_back(r.get());
      requests_.push_back(std::move(r));
    }
    py::list out;
    for (size_t i = 0; i < config_->size(); ++i) {
      const StreamConfiguration& sc = config_->at(i);
      py::dict d;
      d["role"] = streams[i].first;
      d["pixel_format"] = sc.pixelFormat.toString();
      d["size"] = py::make_tuple(sc.size.width, sc.size.height);
      d["stride"] = sc.stride;
      d["frame_size"] = sc.frameSize;
      d["buffers"] = sc.bufferCount;
      out.append(d);
    }
    py::dict result;
    result["streams"] = out;
    result["status"] = status == CameraConfiguration::Valid ? "valid" : "adjusted";
    result["adjustments"] = config_->adjustments();
    return result;
  }

  void start(const py::dict& controls) {
    if (!config_) throw py::value_error("configure() the camera first");
    ControlList list(live().controls());
    fill(list, controls);
    if (live().start(&list) != 0) throw py::value_error("the camera cannot start");
    running_ = true;
  }

  void stop() {
    if (!running_) return;
    {
      py::gil_scoped_release nogil;
      live().stop();
    }
    running_ = false;
    std::lock_guard<std::mutex> lock(mu_);
    for (Request* r : done_) {
      r->reuse(Request::ReuseBuffers);
      free_.push_back(r);
    }
    done_.clear();
  }

  // Queues a request with these controls; returns its cookie. Raises when every buffer is in flight.
  uint64_t queue(const py::dict& controls) {
    if (!running_) throw py::value_error("start() the camera first");
    Request* r = nullptr;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (free_.empty()) throw py::value_error("every buffer is in flight: wait() for a frame first");
      r = free_.front();
      free_.pop_front();
    }
    fill(r->controls(), controls);
    if (live().queueRequest(r) != 0) throw py::value_error("the request could not be queued");
    return r->cookie();
  }

  // The next completed request: its metadata and each stream's frame as numpy arrays.
  py::dict wait(double timeout_s) {
    Request* r = nullptr;
    {
      py::gil_scoped_release nogil;
      std::unique_lock<std::mutex> lock(mu_);
      if (!cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return !done_.empty(); })) r = nullptr;
      else {
        r = done_.front();
        done_.pop_front();
      }
    }
    if (!r) throw py::value_error("no frame within the timeout");
    py::dict frame;
    frame["cookie"] = r->cookie();
    frame["sequence"] = r->sequence();
    frame["status"] = r->status() == Request::RequestComplete ? "complete" : "cancelled";
    frame["metadata"] = toDict(r->metadata());
    py::list arrays;
    for (size_t i = 0; i < config_->size(); ++i) arrays.append(read(r->findBuffer(config_->at(i).stream()), config_->at(i)));
    frame["streams"] = arrays;
    r->reuse(Request::ReuseBuffers);
    std::lock_guard<std::mutex> lock(mu_);
    free_.push_back(r);
    return frame;
  }

 private:
  Camera& live() const {
    if (!cam_) throw py::value_error("the camera is closed");
    return *cam_;
  }
  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : "; ") + x;
    return s;
  }
  static void fill(ControlList& list, const py::dict& controls) {
    for (const auto& [k, v] : controls) {
      const std::string name = py::str(k);
      const ControlId* id = controlIdByName(name);
      if (!id) throw py::value_error("unknown control '" + name + "'");
      list.setValue(*id, toControlValue(*id, v));
    }
  }
  void completed(Request* r) {
    std::lock_guard<std::mutex> lock(mu_);
    done_.push_back(r);
    cv_.notify_all();
  }
  // A buffer's frame: raw as H×W uint16 DN (unpacked from the format), RGB888/BGR888 as H×W×3
  // in the buffer's byte order, NV12/YUV420 as a dict of planes.
  static py::object read(const FrameBuffer* fb, const StreamConfiguration& sc) {
    const auto& planes = fb->planes();
    size_t extent = 0;
    for (const auto& p : planes) extent = std::max<size_t>(extent, p.offset + p.length);
    void* m = ::mmap(nullptr, extent, PROT_READ, MAP_SHARED, planes[0].fd.get(), 0);
    if (m == MAP_FAILED) throw py::value_error("cannot map the frame buffer");
    const auto* base = static_cast<const uint8_t*>(m);
    const py::ssize_t w = sc.size.width, h = sc.size.height;
    py::object out;
    if (!isProcessedFormat(sc.pixelFormat)) {
      const std::vector<uint16_t> dn = unpackFrame(base + planes[0].offset, sc.size.width, sc.size.height, sc.pixelFormat, sc.stride);
      py::array_t<uint16_t> a({h, w});
      std::memcpy(a.mutable_data(), dn.data(), dn.size() * 2);
      out = a;
    } else if (sc.pixelFormat == formats::RGB888 || sc.pixelFormat == formats::BGR888) {
      py::array_t<uint8_t> a({h, w, py::ssize_t{3}});
      std::memcpy(a.mutable_data(), base + planes[0].offset, static_cast<size_t>(w * h * 3));
      out = a;
    } else {
      py::dict d;
      const char* names[3] = {"Y", sc.pixelFormat == formats::NV12 ? "UV" : "U", "V"};
      for (size_t i = 0; i < planes.size(); ++i) {
        const py::ssize_t rows = i == 0 ? h : h / 2, cols = planes[i].length / rows;
        py::array_t<uint8_t> a({rows, cols});
        std::memcpy(a.mutable_data(), base + planes[i].offset, planes[i].length);
        d[names[i]] = a;
      }
      out = d;
    }
    ::munmap(m, extent);
    return out;
  }

  std::shared_ptr<Camera> cam_;
  std::unique_ptr<CameraConfiguration> config_;
  std::unique_ptr<FrameBufferAllocator> alloc_;
  std::vector<std::unique_ptr<Request>> requests_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Request*> free_, done_;
  bool running_ = false;
};

}  // namespace

void bindFrameInterface(py::module_& m) {
  py::class_<CameraManager, std::shared_ptr<CameraManager>>(m, "CameraManager",
      "The frame interface's cameras (libcamera's API): sim cameras from camsim configs.")
      .def(py::init([](const std::optional<std::vector<std::string>>& configs) {
             std::vector<CameraManager::SimCameraSpec> specs;
             if (configs)
               for (const std::string& c : *configs) specs.push_back({"camsim:" + c, c});
             auto cm = std::make_shared<CameraManager>(specs);
             if (cm->start() != 0) throw py::value_error(cm->lastError());
             return cm;
           }), py::arg("configs") = py::none(),
           "Sim cameras of these config files; none: the built-in scene and CAMSIM_CAMERAS.")
      .def_property_readonly("cameras", [](const CameraManager& cm) {
        std::vector<std::string> ids;
        for (const auto& c : cm.cameras()) ids.push_back(c->id());
        return ids;
      })
      .def("get", [](const CameraManager& cm, const std::string& id) {
        auto c = cm.get(id);
        if (!c) throw py::value_error("no camera '" + id + "'");
        return std::make_unique<PyCamera>(c);
      }, py::arg("id"), "Opens (acquires) a camera.");

  py::class_<PyCamera>(m, "Camera", "An acquired camera: configure, start, queue requests, wait for frames.")
      .def_property_readonly("id", &PyCamera::id)
      .def_property_readonly("controls", &PyCamera::controls, "Each control's (min, max, default).")
      .def("configure", &PyCamera::configure, py::arg("streams"), py::arg("buffers") = 0,
           "streams: [(role, pixel format or None)], roles raw, viewfinder, still, video. Returns the "
           "validated configuration and what was adjusted.")
      .def("start", &PyCamera::start, py::arg("controls") = py::dict())
      .def("stop", &PyCamera::stop)
      .def("queue", &PyCamera::queue, py::arg("controls") = py::dict(),
           "Queues a request with these controls (libcamera's names and units); returns its cookie.")
      .def("wait", &PyCamera::wait, py::arg("timeout_s") = 60.0,
           "The next completed request: {'sequence', 'metadata', 'streams': one array per stream}.")
      .def("capture", [](PyCamera& c, const py::dict& controls, double timeout) {
             c.queue(controls);
             return c.wait(timeout);
           }, py::arg("controls") = py::dict(), py::arg("timeout_s") = 60.0, "queue() then wait().")
      .def("close", &PyCamera::close, "Stops and releases the camera.")
      .def("__enter__", [](PyCamera& c) -> PyCamera& { return c; }, py::return_value_policy::reference)
      .def("__exit__", [](PyCamera& c, py::args) { c.close(); });
}
