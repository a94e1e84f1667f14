// A libcamera application in the style of libcamera's simple-cam (a processed Viewfinder
// stream, manual exposure with AeEnable off, auto white balance, requestCompleted connected to
// a member function, requests reused until enough frames arrived), which builds against
// camsim's frame interface and, unchanged but for the include and the namespace below, against
// libcamera itself (CMake builds it both ways when libcamera is found; docs/frame-interface.md).
//
//   camsim_simple_cam [OUT.ppm]          (the sim camera: CAMSIM_CAMERAS=scene.yaml picks its config)
// Writes the first frame as a binary PPM; exit 0 when 8 frames completed.
#ifdef SIMPLE_CAM_LIBCAMERA
#include <libcamera/libcamera.h>
using namespace libcamera;
#else
#include "sim/cam/camera.h"
using namespace camsim::cam;
#endif

#include <sys/mman.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace {

constexpr unsigned kFrames = 8;

// simple-cam's EventLoop, reduced to what it does here: completed requests are handed from the
// camera's thread to the application's and processed there.
class App {
 public:
  App(std::shared_ptr<Camera> camera, Stream* stream, std::string out)
      : camera_(std::move(camera)), stream_(stream), out_(std::move(out)) {}

  // Connected with camera->requestCompleted.connect(this, &App::requestComplete).
  void requestComplete(Request* request) {
    if (request->status() == Request::RequestCancelled) return;
    std::lock_guard<std::mutex> lock(mu_);
    completed_.push_back(request);
    cv_.notify_one();
  }

  // Processes completed requests until kFrames have arrived; false if the camera went quiet.
  bool run() {
    while (frames_ < kFrames) {
      Request* request = nullptr;
      {
        std::unique_lock<std::mutex> lock(mu_);
        if (!cv_.wait_for(lock, std::chrono::seconds(60), [&] { return !completed_.empty(); })) return false;
        request = completed_.front();
        completed_.pop_front();
      }
      processRequest(request);
    }
    return true;
  }

 private:
  void processRequest(Request* request) {
    const auto exposure = request->metadata().get(controls::ExposureTime);
    const auto gains = request->metadata().get(controls::ColourGains);
    for (const auto& [stream, buffer] : request->buffers()) {
      const auto& metadata = buffer->metadata();
      std::cout << " seq: " << metadata.sequence << " timestamp: " << metadata.timestamp << " bytesused: ";
      for (const auto& plane : metadata.planes()) std::cout << plane.bytesused << " ";
      std::cout << " ExposureTime: " << (exposure ? *exposure : -1);
      if (gains) std::cout << " ColourGains: " << (*gains)[0] << " " << (*gains)[1];
      std::cout << std::endl;
      if (frames_ == 0 && stream == stream_) writePpm(buffer, stream->configuration());
    }
    ++frames_;
    request->reuse(Request::ReuseBuffers);
    camera_->queueRequest(request);
  }

  // RGB888 holds B, G, R bytes (DRM's order); a PPM wants R, G, B.
  void writePpm(const FrameBuffer* buffer, const StreamConfiguration& cfg) {
    const FrameBuffer::Plane& plane = buffer->planes()[0];
    void* m = mmap(nullptr, plane.offset + plane.length, PROT_READ, MAP_SHARED, plane.fd.get(), 0);
    if (m == MAP_FAILED) return;
    const auto* p = static_cast<const unsigned char*>(m) + plane.offset;
    std::ofstream f(out_, std::ios::binary);
    f << "P6\n" << cfg.size.width << " " << cfg.size.height << "\n255\n";
    for (unsigned y = 0; y < cfg.size.height; ++y)
      for (unsigned x = 0; x < cfg.size.width; ++x) {
        const unsigned char* px = p + y * cfg.stride + 3 * x;
        const char rgb[3] = {static_cast<char>(px[2]), static_cast<char>(px[1]), static_cast<char>(px[0])};
        f.write(rgb, 3);
      }
    munmap(m, plane.offset + plane.length);
    std::cout << "wrote " << out_ << std::endl;
  }

  std::shared_ptr<Camera> camera_;
  Stream* stream_;
  std::string out_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Request*> completed_;
  unsigned frames_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : "simple_cam.ppm";
  auto cm = std::make_unique<CameraManager>();
  cm->start();
  for (const auto& c : cm->cameras()) std::cout << "camera: " << c->id() << std::endl;
  if (cm->cameras().empty()) {
    std::cout << "No cameras were identified on the system." << std::endl;
    cm->stop();
    return EXIT_FAILURE;
  }
  std::shared_ptr<Camera> camera = cm->get(cm->cameras()[0]->id());
  camera->acquire();
  if (const auto model = camera->properties().get(properties::Model)) std::cout << "model: " << *model << std::endl;

  std::unique_ptr<CameraConfiguration> config = camera->generateConfiguration({StreamRole::Viewfinder});
  StreamConfiguration& streamConfig = config->at(0);
  std::cout << "default viewfinder configuration is: " << streamConfig.toString() << std::endl;
  streamConfig.pixelFormat = formats::RGB888;
  streamConfig.size.width = 640;
  streamConfig.size.height = 480;
  if (config->validate() == CameraConfiguration::Adjusted)
    std::cout << "validated viewfinder configuration is: " << streamConfig.toString() << std::endl;
  if (camera->configure(config.get()) < 0 || streamConfig.pixelFormat != formats::RGB888) {
    std::cout << "cannot configure an RGB888 viewfinder" << std::endl;
    return EXIT_FAILURE;
  }

  auto* allocator = new FrameBufferAllocator(camera);
  Stream* stream = streamConfig.stream();
  if (allocator->allocate(stream) < 0) {
    std::cerr << "Can't allocate buffers" << std::endl;
    return EXIT_FAILURE;
  }
  std::vector<std::unique_ptr<Request>> requests;
  for (const std::unique_ptr<FrameBuffer>& buffer : allocator->buffers(stream)) {
    std::unique_ptr<Request> request = camera->createRequest();
    if (!request || request->addBuffer(stream, buffer.get()) < 0) {
      std::cerr << "Can't set up a request" << std::endl;
      return EXIT_FAILURE;
    }
    // Manual exposure and gain (AE off: they hold), white balance by the camera.
    ControlList& controls = request->controls();
    controls.set(controls::AeEnable, false);
    controls.set(controls::ExposureTime, 4000);
    controls.set(controls::AnalogueGain, 2.0);
    controls.set(controls::AwbEnable, true);
    requests.push_back(std::move(request));
  }

  App app(camera, stream, out);
  camera->requestCompleted.connect(&app, &App::requestComplete);
  camera->start();
  for (std::unique_ptr<Request>& request : requests) camera->queueRequest(request.get());
  const bool ok = app.run();
  camera->stop();
  camera->requestCompleted.disconnect(&app);
  allocator->free(stream);
  delete allocator;
  camera->release();
  camera.reset();
  cm->stop();
  return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
