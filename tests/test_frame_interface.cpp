// The frame interface: libcamera's API over sim cameras. Configuration and validation
// (Valid / Adjusted / Invalid), buffers and requests (completion order, sequence, timestamps,
// reuse), control clamping, metadata against the sensor stage, libcamera's CSI-2 packing and
// strides, exposure linearity, and enumeration through the real libcamera library.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <sys/wait.h>

#include <cerrno>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <thread>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <span>

#include <fmt/format.h>

#include "core/photometry.h"
#include "sensor/sensor.h"
#include "sim/cam/camera.h"
#include "sim/cam/sim_camera.h"
#include "sim/frame.h"
#include "sim/pipeline.h"
#include "test_util.h"
#ifdef CAMSIM_HAVE_LIBCAMERA
#include <libcamera/control_ids.h>
#include <libcamera/formats.h>
#include <libcamera/version.h>

#include "sim/cam/libcamera_interop.h"
#endif

namespace camsim::cam {
namespace {

namespace fs = std::filesystem;

// A small, dim scene: 64×48 RGGB, far from saturation at 1–10 ms (the one docs/frame-interface.md uses).
const std::string kScene = test::slurp(CAMSIM_SOURCE_DIR "/configs/examples/frame_interface.yaml");

std::shared_ptr<Camera> camera(const std::string& yaml = kScene) {
  return makeSimCamera("camsim:test", test::configFrom(yaml), 2);
}

// Collects completed requests on the application side, like a libcamera app's event loop.
struct Completions {
  std::mutex mu;
  std::condition_variable cv;
  std::deque<Request*> done;
  std::vector<std::thread::id> threads;
  void attach(Camera& c) {
    c.requestCompleted.connect([this](Request* r) {
      std::lock_guard<std::mutex> lock(mu);
      done.push_back(r);
      threads.push_back(std::this_thread::get_id());
      cv.notify_all();
    });
  }
  Request* next() {
    std::unique_lock<std::mutex> lock(mu);
    if (!cv.wait_for(lock, std::chrono::seconds(60), [&] { return !done.empty(); })) return nullptr;
    Request* r = done.front();
    done.pop_front();
    return r;
  }
};

struct Running {
  std::shared_ptr<Camera> cam;
  std::unique_ptr<CameraConfiguration> cfg;
  std::unique_ptr<FrameBufferAllocator> alloc;
  Stream* stream = nullptr;
  std::vector<std::unique_ptr<Request>> requests;
  Completions completions;
};

void startCamera(Running& r, PixelFormat format = {}, const std::string& yaml = kScene) {
  r.cam = camera(yaml);
  ASSERT_EQ(r.cam->acquire(), 0);
  r.cfg = r.cam->generateConfiguration({StreamRole::Raw});
  ASSERT_TRUE(r.cfg);
  if (format) r.cfg->at(0).pixelFormat = format;
  ASSERT_NE(r.cfg->validate(), CameraConfiguration::Invalid);
  ASSERT_EQ(r.cam->configure(r.cfg.get()), 0);
  r.stream = r.cfg->at(0).stream();
  r.alloc = std::make_unique<FrameBufferAllocator>(r.cam);
  ASSERT_EQ(r.alloc->allocate(r.stream), 4);
  for (const auto& b : r.alloc->buffers(r.stream)) {
    r.requests.push_back(r.cam->createRequest(r.requests.size()));
    ASSERT_EQ(r.requests.back()->addBuffer(r.stream, b.get()), 0);
  }
  r.completions.attach(*r.cam);
  ASSERT_EQ(r.cam->start(), 0);
}

std::vector<uint16_t> frameOf(const Running& r, const Request* req) {
  const FrameBuffer* fb = req->findBuffer(r.stream);
  const StreamConfiguration& sc = r.stream->configuration();
  const FrameBuffer::Plane& p = fb->planes()[0];
  void* m = mmap(nullptr, p.length, PROT_READ, MAP_SHARED, p.fd, p.offset);
  EXPECT_NE(m, MAP_FAILED);
  auto dn = unpackFrame(static_cast<const uint8_t*>(m), sc.size.width, sc.size.height, sc.pixelFormat, sc.stride);
  munmap(m, p.length);
  return dn;
}

double meanAboveBlack(const std::vector<uint16_t>& dn, double black) {
  double s = 0;
  for (uint16_t v : dn) s += v;
  return s / dn.size() - black;
}

// Streams n raw frames from a started-from-scratch camera (one request per frame, the first
// with `limits` as its FrameDurationLimits when given): each frame's DN, SensorTimestamp (ns)
// and FrameDuration (µs).
struct Streamed {
  std::vector<uint16_t> dn;
  int64_t timestamp = 0, duration = 0;
};
std::vector<Streamed> streamFrames(const std::shared_ptr<Camera>& cam, int n, std::optional<int64_t> limit_us = {}) {
  Running r;
  r.cam = cam;
  std::vector<Streamed> out;
  EXPECT_EQ(r.cam->acquire(), 0);
  r.cfg = r.cam->generateConfiguration({StreamRole::Raw});
  EXPECT_EQ(r.cam->configure(r.cfg.get()), 0);
  r.stream = r.cfg->at(0).stream();
  r.alloc = std::make_unique<FrameBufferAllocator>(r.cam);
  EXPECT_GE(r.alloc->allocate(r.stream), n);
  for (int i = 0; i < n; ++i) {
    r.requests.push_back(r.cam->createRequest(i));
    EXPECT_EQ(r.requests.back()->addBuffer(r.stream, r.alloc->buffers(r.stream)[i].get()), 0);
  }
  if (limit_us) r.requests[0]->controls().set(controls::FrameDurationLimits, std::vector<int64_t>{*limit_us, *limit_us});
  r.completions.attach(*r.cam);
  EXPECT_EQ(r.cam->start(), 0);
  for (auto& q : r.requests) EXPECT_EQ(r.cam->queueRequest(q.get()), 0);
  for (int k = 0; k < n; ++k) {
    Request* q = r.completions.next();
    if (!q) {
      ADD_FAILURE() << "frame " << k << " did not complete";
      break;
    }
    out.push_back({frameOf(r, q), q->metadata().get(controls::SensorTimestamp).value(),
                   q->metadata().get(controls::FrameDuration).value()});
  }
  EXPECT_EQ(r.cam->stop(), 0);
  EXPECT_EQ(r.cam->release(), 0);
  return out;
}

}  // namespace

TEST(FrameInterface, ASequenceStreamsItsFramesAtTheirSimulatedTimes) {
  // The docs' scene as a 3-frame sequence at 20 fps with a moving camera: request k gets frame k,
  // the same raw DN as `camsim render` writes to frames/00000k/raw.png, its SensorTimestamp the
  // simulated start of its exposure (k/20 s, in ns) and FrameDuration the period. With
  // FrameDurationLimits of 80 ms the frames are 80 ms apart, and frame 1 is the scene at 80 ms.
  const std::string seq = kScene + R"(
sequence: {frames: 3, fps: 20}
)";
  const std::vector<Override> moving = {{"camera.motion", "[{t_s: 0}, {t_s: 1, position_m: [0.3, -1.5, 0.5]}]", ""},
                                        {"materials.m.albedo", "{checker: {a: 0.9, b: 0.1, square_size_m: 0.1}}", ""}};
  const fs::path d = test::tempDir("frame_interface", "sequence");
  auto cliFrames = [&](const std::string& yaml, const fs::path& out) {
    RunOptions o;
    o.outDir = out.string();
    o.threads = 2;
    runRender(test::configFrom(yaml, moving), o);
  };
  cliFrames(seq, d / "cli");
  cliFrames(kScene + "\nsequence: {frame_times_s: [0, 0.08, 0.16]}\n", d / "cli80");
  for (const bool slow : {false, true}) {
    SCOPED_TRACE(slow ? "80 ms limits" : "the sequence's rate");
    const std::shared_ptr<Camera> cam = makeSimCamera("camsim:seq", test::configFrom(seq, moving), 2);
    const int64_t period_us = slow ? 80000 : 50000;
    const std::vector<Streamed> got = streamFrames(cam, 3, slow ? std::optional<int64_t>(80000) : std::nullopt);
    ASSERT_EQ(got.size(), 3u);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(got[k].timestamp, k * period_us * 1000);
      EXPECT_EQ(got[k].duration, period_us);
      const cv::Mat png = cv::imread((d / (slow ? "cli80" : "cli") / fmt::format("frames/{:06d}/raw.png", k)).string(), cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(png.empty());
      const std::vector<uint16_t>& dn = got[k].dn;
      ASSERT_EQ(dn.size(), png.total());
      EXPECT_TRUE(std::equal(dn.begin(), dn.end(), png.ptr<uint16_t>())) << "frame " << k;
      if (slow && k > 0) {
        // Not the frame of the other timing: the camera has moved on.
        const cv::Mat other = cv::imread((d / "cli" / fmt::format("frames/{:06d}/raw.png", k)).string(), cv::IMREAD_UNCHANGED);
        EXPECT_FALSE(std::equal(dn.begin(), dn.end(), other.ptr<uint16_t>())) << "frame " << k;
      }
    }
    EXPECT_EQ(simRenderCount(*cam), 3) << "a render per frame";
  }
}

TEST(FrameInterface, ARigSequenceStreamsEachCameraOnTheMovingRig) {
  // The docs' scene, its wall checkered, as a 2-frame sequence on a moving stereo rig (0.12 m
  // baseline, the right camera toed in by 2°): the manager lists each rig camera, and each
  // streams the frames `camsim render` writes to DIR/<name>/frames/NNNNNN/ (the same DN), at the
  // same simulated times.
  const fs::path d = test::tempDir("frame_interface", "rig_sequence");
  std::string scene = kScene;
  scene.replace(scene.find("camera: {"), 9, "camera: {motion: [{t_s: 0}, {t_s: 1, position_m: [0.3, -1.5, 0.5]}], ");
  scene.replace(scene.find("albedo: 0.5"), 11, "albedo: {checker: {a: 0.9, b: 0.1, square_size_m: 0.1}}");
  std::ofstream(d / "rig.yaml") << scene << R"(
sequence: {frames: 2, fps: 20}
rig:
  - {name: left, offset_m: [-0.06, 0, 0]}
  - {name: right, offset_m: [0.06, 0, 0], rotate_deg: [0, 2, 0]}
)";
  RunOptions o;
  o.outDir = (d / "cli").string();
  o.threads = 2;
  runRender(loadConfigFile((d / "rig.yaml").string(), {}), o);
  CameraManager cm({{"camsim:rig", (d / "rig.yaml").string()}});
  ASSERT_EQ(cm.start(), 0) << cm.lastError();
  ASSERT_EQ(cm.cameras().size(), 2u);
  std::vector<std::vector<uint16_t>> firstFrames;
  for (const char* name : {"left", "right"}) {
    SCOPED_TRACE(name);
    const std::shared_ptr<Camera> cam = cm.get(std::string("camsim:rig:") + name);
    ASSERT_TRUE(cam);
    const std::vector<Streamed> got = streamFrames(cam, 2);
    ASSERT_EQ(got.size(), 2u);
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(got[k].timestamp, k * 50000000);
      const cv::Mat png = cv::imread((d / "cli" / name / fmt::format("frames/{:06d}/raw.png", k)).string(), cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(png.empty());
      ASSERT_EQ(got[k].dn.size(), png.total());
      EXPECT_TRUE(std::equal(got[k].dn.begin(), got[k].dn.end(), png.ptr<uint16_t>())) << "frame " << k;
    }
    firstFrames.push_back(got[0].dn);
  }
  EXPECT_NE(firstFrames[0], firstFrames[1]) << "the two cameras see the scene from their own places";
  cm.stop();
}

TEST(FrameInterface, ConfigurationValidatesAndSaysWhatItAdjusted) {
  auto cam = camera();
  EXPECT_EQ(cam->acquire(), 0);
  EXPECT_EQ(cam->acquire(), -EBUSY);
  EXPECT_EQ(cam->generateConfiguration({StreamRole::Raw, StreamRole::Raw}), nullptr) << "one raw stream";
  EXPECT_EQ(cam->generateConfiguration({StreamRole::Viewfinder, StreamRole::StillCapture}), nullptr) << "one processed";
  auto cfg = cam->generateConfiguration({StreamRole::Raw});
  ASSERT_TRUE(cfg);
  EXPECT_EQ(cfg->validate(), CameraConfiguration::Valid);
  StreamConfiguration& sc = cfg->at(0);
  EXPECT_EQ(sc.pixelFormat, formats::SRGGB12);  // the 12-bit ADC, unpacked
  EXPECT_EQ(sc.size, (Size{64, 48}));
  EXPECT_EQ(sc.stride, 128u);  // libcamera: ceil(64 / 2) · 4 bytes
  EXPECT_EQ(sc.frameSize, 128u * 48);
  // An adjusted stride.
  sc.stride = 100;
  EXPECT_EQ(cfg->validate(), CameraConfiguration::Adjusted);
  EXPECT_EQ(sc.stride, 128u);
  ASSERT_EQ(cfg->adjustments().size(), 1u);
  EXPECT_NE(cfg->adjustments()[0].find("stride 100 adjusted to 128"), std::string::npos) << cfg->adjustments()[0];
  EXPECT_EQ(cfg->validate(), CameraConfiguration::Valid) << "once adjusted, it validates";
  // An unsupported format keeps its depth and packing in the sensor's CFA order; one with no
  // counterpart (not a raw format) becomes the native one.
  sc.pixelFormat = formats::SBGGR10_CSI2P;
  EXPECT_EQ(cfg->validate(), CameraConfiguration::Adjusted);
  EXPECT_EQ(sc.pixelFormat, formats::SRGGB10_CSI2P);
  EXPECT_EQ(sc.stride, 80u);  // ceil(64 / 4) · 5
  sc.pixelFormat = formats::R8;
  EXPECT_EQ(cfg->validate(), CameraConfiguration::Adjusted);
  EXPECT_EQ(sc.pixelFormat, formats::SRGGB8);
  sc.pixelFormat = PixelFormat(formats::fourcc('Y', 'U', 'Y', 'V'));
  EXPECT_EQ(cfg->validate(), CameraConfiguration::Adjusted);
  EXPECT_EQ(sc.pixelFormat, formats::SRGGB12);
  EXPECT_NE(cfg->adjustments()[0].find("pixelFormat YUYV is not supported by this sensor; adjusted to SRGGB12"),
            std::string::npos) << cfg->adjustments()[0];
  // An oversized buffer count, and a size the sensor cannot give.
  sc.bufferCount = 100;
  sc.size = {640, 480};
  EXPECT_EQ(cfg->validate(), CameraConfiguration::Adjusted);
  EXPECT_EQ(sc.bufferCount, 16u);
  EXPECT_EQ(sc.size, (Size{64, 48}));
  EXPECT_EQ(cfg->adjustments().size(), 2u);
  // configure() takes only a valid configuration (as libcamera's does).
  sc.bufferCount = 0;
  EXPECT_EQ(cam->configure(cfg.get()), -EINVAL);
  EXPECT_EQ(cam->configure(cfg.get()), 0) << "configure validated it, so now it is valid";
  // No stream at all is invalid.
  auto empty = cam->generateConfiguration(std::span<const StreamRole>{});
  EXPECT_EQ(empty->validate(), CameraConfiguration::Invalid);
  // Properties under libcamera's names.
  EXPECT_EQ(cam->properties().get(properties::ColorFilterArrangement), properties::RGGB);
  EXPECT_EQ(cam->properties().get(properties::UnitCellSize), (Size{34500, 34500}));
  EXPECT_EQ(cam->release(), 0);
}

TEST(FrameInterface, RequestsCompleteInOrderWithIncreasingSequenceAndTimestamps) {
  Running r;
  ASSERT_NO_FATAL_FAILURE(startCamera(r));
  // Lifecycle errors, as libcamera returns them.
  auto stray = r.cam->createRequest(99);
  EXPECT_EQ(r.cam->queueRequest(stray.get()), -EINVAL) << "no buffer";
  // bufferCompleted comes before requestCompleted, once per buffer.
  std::atomic<int> buffersDone{0}, outOfOrder{0};
  r.cam->bufferCompleted.connect([&](Request* q, FrameBuffer* fb) {
    ++buffersDone;
    if (q->status() != Request::RequestPending || q->findBuffer(r.stream) != fb) ++outOfOrder;
  });
  for (auto& q : r.requests) ASSERT_EQ(r.cam->queueRequest(q.get()), 0);
  EXPECT_EQ(r.cam->queueRequest(r.requests[0].get()), -EBUSY);
  std::vector<uint64_t> cookies, ts;
  std::vector<uint32_t> seq;
  std::vector<int64_t> duration;
  for (int n = 0; n < 12; ++n) {
    Request* q = r.completions.next();
    ASSERT_TRUE(q);
    EXPECT_EQ(q->status(), Request::RequestComplete);
    const FrameBuffer* fb = q->findBuffer(r.stream);
    EXPECT_EQ(fb->metadata().status, FrameBuffer::Metadata::FrameSuccess);
    EXPECT_EQ(fb->metadata().planes().at(0).bytesused, r.stream->configuration().frameSize);
    EXPECT_EQ(static_cast<int64_t>(fb->metadata().timestamp), q->metadata().get(controls::SensorTimestamp).value());
    cookies.push_back(q->cookie());
    seq.push_back(fb->metadata().sequence);
    ts.push_back(fb->metadata().timestamp);
    duration.push_back(q->metadata().get(controls::FrameDuration).value());
    q->reuse(Request::ReuseBuffers);
    EXPECT_EQ(q->buffers().size(), 1u) << "ReuseBuffers keeps the buffer";
    EXPECT_TRUE(q->metadata().empty());
    if (n < 8) {
      ASSERT_EQ(r.cam->queueRequest(q), 0);
    }
  }
  for (size_t i = 0; i < cookies.size(); ++i) {
    EXPECT_EQ(cookies[i], i % 4) << "completion follows the queue order";
    EXPECT_EQ(seq[i], i);
    if (i) {
      EXPECT_EQ(ts[i] - ts[i - 1], static_cast<uint64_t>(duration[i - 1]) * 1000u) << "timestamps follow FrameDuration";
    }
  }
  // Completions come from the camera's producer thread, not the application's.
  for (const auto& t : r.completions.threads) EXPECT_NE(t, std::this_thread::get_id());
  EXPECT_EQ(simRenderCount(*r.cam), 1) << "one render serves every frame";
  EXPECT_EQ(buffersDone.load(), 12);
  EXPECT_EQ(outOfOrder.load(), 0);
  // reuse() without ReuseBuffers drops them.
  r.requests[0]->reuse();
  EXPECT_TRUE(r.requests[0]->buffers().empty());
  EXPECT_EQ(r.cam->stop(), 0);
  EXPECT_EQ(r.cam->queueRequest(r.requests[1].get()), -EACCES) << "stopped";
}

TEST(FrameInterface, ControlsOutOfRangeAreClampedAndReported) {
  auto cam = camera();
  ControlList c(cam->controls());
  c.set(controls::ExposureTime, int32_t{0});
  c.set(controls::AnalogueGain, 0.5f);
  c.set(controls::FrameDurationLimits, std::vector<int64_t>{10, 1000000000});
  c.set(controls::SensorTimestamp, int64_t{5});  // metadata only: not a control of the camera
  EXPECT_EQ(c.get(controls::ExposureTime), 1);
  EXPECT_EQ(c.get(controls::AnalogueGain), 1.0f);
  EXPECT_EQ(c.get(controls::FrameDurationLimits), (std::vector<int64_t>{1000, 20000000}));
  EXPECT_FALSE(c.contains(controls::SensorTimestamp));
  ASSERT_EQ(c.adjustments().size(), 4u);
  EXPECT_NE(c.adjustments()[0].reason.find("ExposureTime: 0 is outside [1..10000000]"), std::string::npos)
      << c.adjustments()[0].reason;
  EXPECT_NE(c.adjustments()[3].reason.find("not a control of this camera"), std::string::npos);
  // merge with a policy.
  ControlList a, b;
  a.set(controls::ExposureTime, int32_t{100});
  b.set(controls::ExposureTime, int32_t{200});
  b.set(controls::DigitalGain, 2.0f);
  a.merge(b);
  EXPECT_EQ(a.get(controls::ExposureTime), 100);
  EXPECT_EQ(a.get(controls::DigitalGain), 2.0f);
  a.merge(b, ControlList::MergePolicy::OverwriteExisting);
  EXPECT_EQ(a.get(controls::ExposureTime), 200);
  // Request controls are bound to the camera: a clamped exposure is what the frame gets.
  Running r;
  ASSERT_NO_FATAL_FAILURE(startCamera(r));
  r.requests[0]->controls().set(controls::AnalogueGain, 1000.0f);
  EXPECT_EQ(r.requests[0]->controls().adjustments().size(), 1u);
  ASSERT_EQ(r.cam->queueRequest(r.requests[0].get()), 0);
  Request* q = r.completions.next();
  ASSERT_TRUE(q);
  EXPECT_EQ(q->metadata().get(controls::AnalogueGain), 64.0f);
}

TEST(FrameInterface, MetadataAndPixelsAreTheSensorStagesForTheAppliedSettings) {
  Running r;
  ASSERT_NO_FATAL_FAILURE(startCamera(r));
  Request* req = r.requests[0].get();
  req->controls().set(controls::ExposureTime, int32_t{5000});
  req->controls().set(controls::AnalogueGain, 2.0f);
  ASSERT_EQ(r.cam->queueRequest(req), 0);
  ASSERT_EQ(r.completions.next(), req);
  const ControlList& md = req->metadata();
  EXPECT_EQ(md.get(controls::ExposureTime), 5000);
  EXPECT_EQ(md.get(controls::AnalogueGain), 2.0f);
  EXPECT_EQ(md.get(controls::DigitalGain), 1.0f);
  EXPECT_EQ(md.get(controls::SensorBlackLevels), (std::vector<int32_t>(4, 64 << 4)));
  EXPECT_EQ(md.get(controls::SensorTemperature), 25.0f);
  // CIE illuminant E (equal energy) is 5455 K; this flat spectrum stops at 380–730 nm (measured 5469 K).
  EXPECT_NEAR(md.get(controls::ColourTemperature).value_or(0), 5455, 50);
  EXPECT_TRUE(md.contains(controls::ColourGains));
  // The same frame from the sensor stage directly: same config, exposure, gain and frame seed.
  const Config cfg = test::configFrom(kScene, {{"sensor.exposure_time_ms", "5", "test"},
                                               {"sensor.analogue_gain", "2", "test"}});
  const FrameJob job = makeFrameJob(cfg);
  const IrradianceImage img = renderFrame(job, 2).image;
  const Sensor s(cfg.sensor, cfg.pixels, job.grid());
  const RawFrame raw = exposeFrame(s, img, cfg.render.seed + 0, 2).raw;
  EXPECT_TRUE(frameOf(r, req) == raw.dn) << "the buffer holds the sensor stage's DN";
  // Lux: the 18 % grey-world illuminance that gives the mean focal-plane illuminance through the
  // camera equation, 4N²·Ē_v/(0.18·T), with N = 2.8 and T = 1 here.
  const BandValues w = photopicWeights(job.grid());
  double Ev = 0;
  for (size_t p = 0; p < img.pixels(); ++p)
    for (int b = 0; b < job.grid().bands(); ++b) Ev += w[b] * img.E[p * job.grid().bands() + b];
  Ev /= img.pixels();
  EXPECT_NEAR(md.get(controls::Lux).value_or(0), 4 * 2.8 * 2.8 * Ev / 0.18, 1e-4 * 4 * 2.8 * 2.8 * Ev / 0.18);
}

TEST(FrameInterface, RenderNoiseBudgetReachesTheSimCamera) {
  // render.noise_budget works through the frame interface: the sim camera renders the config's
  // frame job, budget included, so its first frame is the sensor stage's frame of the budgeted
  // render bit for bit, and not that of the fixed-spp render the budget replaces (which the
  // frame interface used to give, ignoring the key).
  // kScene with a budget and a small area light, whose sampling noise needs more than 2 spp.
  const std::string yaml = R"(
render: {spp: 2, noise_budget: 0.05, max_spp: 256}
camera: {position_m: [0, -1.55, 0.55], look_at_m: [0, 0.1, 0.16], up: [0, 0, 1], focal_length_mm: 3.5, f_number: 2.8}
sensor: {resolution_px: [64, 48], pixel_pitch_um: 34.5, cfa: RGGB, black_level_DN: 64, exposure_time_ms: 2}
lights:
  - {type: environment, radiance_W_per_sr_m2: 0.01}
  - {type: rectangle, size_m: [0.3, 0.3], radiance_W_per_sr_m2: 0.5, transform: {rotate_deg: [90, 0, 0], translate_m: [0.8, -1, 0.6]}}
objects: [{shape: rectangle, size_m: [3, 3], material: m, transform: {rotate_deg: [90, 0, 0], translate_m: [0, 1, 0]}}]
materials: {m: {type: lambert, albedo: 0.5}}
)";
  Running r;
  ASSERT_NO_FATAL_FAILURE(startCamera(r, {}, yaml));
  Request* req = r.requests[0].get();
  req->controls().set(controls::ExposureTime, int32_t{5000});
  ASSERT_EQ(r.cam->queueRequest(req), 0);
  ASSERT_EQ(r.completions.next(), req);
  // The render's budget is set against the config's sensor (2 ms); the request exposes 5 ms.
  const Config cfg = test::configFrom(yaml);
  const FrameJob job = makeFrameJob(cfg);
  ASSERT_TRUE(job.noiseBudget.enabled());
  const RenderedFrame budgeted = renderFrame(job, 2);
  FrameJob fixedJob = job;
  fixedJob.noiseBudget = NoiseBudget{};
  const RenderedFrame fixed = renderFrame(fixedJob, 2);
  EXPECT_GT(test::meanSpp(budgeted.image), 4.0) << "the budget asks for more samples than spp 2 gives";
  SensorDesc d = cfg.sensor;
  d.exposureTime_s = 5000 * 1e-6;
  const Sensor s(d, cfg.pixels, job.grid());
  const std::vector<uint16_t> got = frameOf(r, req);
  EXPECT_TRUE(got == exposeFrame(s, budgeted.image, cfg.render.seed, 2).raw.dn) << "the budgeted render's frame";
  EXPECT_FALSE(got == exposeFrame(s, fixed.image, cfg.render.seed, 2).raw.dn) << "not the fixed-spp render's";
}

TEST(FrameInterface, MeanDnScalesLinearlyWithExposureTime) {
  Running r;
  ASSERT_NO_FATAL_FAILURE(startCamera(r));
  std::vector<double> means;
  for (int i = 0; i < 4; ++i) {
    Request* q = r.requests[i].get();
    q->controls().set(controls::ExposureTime, int32_t{1000 * (i + 1)});
    ASSERT_EQ(r.cam->queueRequest(q), 0);
  }
  for (int i = 0; i < 4; ++i) {
    Request* q = r.completions.next();
    ASSERT_TRUE(q);
    means.push_back(meanAboveBlack(frameOf(r, q), 64));
  }
  // Shot noise on 3072 pixels of ~300 e⁻ each: the mean's relative error is ~0.1 %; 0.5 % (5σ).
  for (int i = 1; i < 4; ++i) EXPECT_NEAR(means[i] / means[0], i + 1.0, 0.005 * (i + 1)) << i;
}

TEST(FrameInterface, Csi2PackingMatchesLibcamerasLayout) {
  // MIPI CSI-2 RAW10: P0..P3 MSBs, then byte 4 = P3[1:0] P2[1:0] P1[1:0] P0[1:0].
  const uint16_t p10[4] = {0x3FF, 0x000, 0x155, 0x2AA};
  uint8_t b10[5];
  packFrame(p10, 10, 4, 1, formats::SRGGB10_CSI2P, 5, b10);
  EXPECT_EQ(std::vector<uint8_t>(b10, b10 + 5), (std::vector<uint8_t>{0xFF, 0x00, 0x55, 0xAA, 0x93}));
  // RAW12: P0, P1 MSBs, then byte 2 = P1[3:0] P0[3:0].
  const uint16_t p12[2] = {0xABC, 0x123};
  uint8_t b12[3];
  packFrame(p12, 12, 2, 1, formats::SRGGB12_CSI2P, 3, b12);
  EXPECT_EQ(std::vector<uint8_t>(b12, b12 + 3), (std::vector<uint8_t>{0xAB, 0x12, 0x3C}));
  // Round trips at a width that leaves a partial group, every format.
  const unsigned w = 67, h = 3;
  std::vector<uint16_t> dn(w * h);
  for (size_t i = 0; i < dn.size(); ++i) dn[i] = static_cast<uint16_t>((i * 2654435761u) & 0x3FF);
  for (PixelFormat f : {formats::SRGGB10_CSI2P, formats::SBGGR10_CSI2P, formats::R10_CSI2P, formats::SRGGB10, formats::R10}) {
    const unsigned stride = formatInfo(f).stride(w);
    std::vector<uint8_t> buf(stride * h);
    packFrame(dn.data(), 10, w, h, f, stride, buf.data());
    EXPECT_TRUE(unpackFrame(buf.data(), w, h, f, stride) == dn) << f.toString();
  }
  std::vector<uint16_t> dn12(w * h);
  for (size_t i = 0; i < dn12.size(); ++i) dn12[i] = static_cast<uint16_t>((i * 40503u) & 0xFFF);
  for (PixelFormat f : {formats::SRGGB12_CSI2P, formats::SGRBG12_CSI2P, formats::SRGGB12, formats::R12}) {
    const unsigned stride = formatInfo(f).stride(w);
    std::vector<uint8_t> buf(stride * h);
    packFrame(dn12.data(), 12, w, h, f, stride, buf.data());
    EXPECT_TRUE(unpackFrame(buf.data(), w, h, f, stride) == dn12) << f.toString();
  }
  // libcamera's strides: ceil(width / pixelsPerGroup) · bytesPerGroup.
  EXPECT_EQ(formatInfo(formats::SRGGB10_CSI2P).stride(67), 85u);
  EXPECT_EQ(formatInfo(formats::SRGGB12_CSI2P).stride(67), 102u);
  EXPECT_EQ(formatInfo(formats::SRGGB8).stride(67), 68u);
  EXPECT_EQ(formatInfo(formats::SRGGB16).stride(67), 136u);
  EXPECT_EQ(formatInfo(formats::R8).stride(67), 67u);
  EXPECT_EQ(formatInfo(formats::R12).stride(67), 134u);
  EXPECT_EQ(formatInfo(formats::SRGGB10).stride(64, 64), 128u);
  // Depth conversion: a 12-bit DN into a 16-bit format is shifted up, into 8 bits down.
  const uint16_t one = 0xABC;
  uint8_t b16[2], b8[1];
  packFrame(&one, 12, 1, 1, formats::SRGGB16, 2, b16);
  EXPECT_EQ(b16[0] | b16[1] << 8, 0xABC0);
  packFrame(&one, 12, 1, 1, formats::R8, 1, b8);
  EXPECT_EQ(b8[0], 0xAB);
  EXPECT_EQ(formats::SRGGB12_CSI2P.toString(), "SRGGB12_CSI2P");
  EXPECT_EQ(PixelFormat::fromString("SBGGR16"), formats::SBGGR16);
}

TEST(FrameInterface, RealCamerasEnumerateThroughLibcameraWithAClearError) {
  std::vector<std::string> ids;
  std::string message;
  const int r = CameraManager::realCameraIds(ids, message);
#ifdef CAMSIM_HAVE_LIBCAMERA
  if (ids.empty()) {
    EXPECT_EQ(r, -ENODEV);
    EXPECT_NE(message.find("libcamera v" + std::to_string(LIBCAMERA_VERSION_MAJOR) + "."), std::string::npos) << message;
    EXPECT_NE(message.find("no cameras"), std::string::npos) << message;
    EXPECT_EQ(CameraManager::openRealCamera("/base/soc/i2c0mux/imx219@10", message), -ENODEV);
  } else {
    EXPECT_EQ(r, 0);
    EXPECT_EQ(CameraManager::openRealCamera(ids[0], message), -ENOTSUP);
  }
  // A second call reuses the one process-wide libcamera::CameraManager.
  EXPECT_EQ(CameraManager::realCameraIds(ids, message), r);
#else
  EXPECT_EQ(r, -ENOTSUP);
  EXPECT_NE(message.find("without libcamera"), std::string::npos);
#endif
}

#ifdef CAMSIM_HAVE_LIBCAMERA
TEST(FrameInterface, InteropConvertsFormatsAndControlsByName) {
  EXPECT_EQ(toLibcamera(formats::SRGGB10_CSI2P), libcamera::formats::SRGGB10_CSI2P);
  EXPECT_EQ(fromLibcamera(libcamera::formats::SBGGR12), formats::SBGGR12);
  EXPECT_EQ(fromLibcamera(toLibcamera(Size{640, 480})), (Size{640, 480}));
  ControlList ours;
  ours.set(controls::ExposureTime, int32_t{1234});
  ours.set(controls::AnalogueGain, 2.5f);
  ours.set(controls::FrameDurationLimits, std::vector<int64_t>{33333, 66666});
  ours.set(controls::ExposureTimeMode, int32_t{controls::ExposureTimeModeManual});
  libcamera::ControlList theirs(libcamera::controls::controls);
  const auto missing = toLibcamera(ours, theirs);
  EXPECT_EQ(theirs.get(libcamera::controls::ExposureTime), 1234);
  EXPECT_EQ(theirs.get(libcamera::controls::AnalogueGain), 2.5f);
  const auto limits = theirs.get(libcamera::controls::FrameDurationLimits);
  ASSERT_TRUE(limits);
  EXPECT_EQ((*limits)[0], 33333);
  EXPECT_EQ((*limits)[1], 66666);
  // libcamera 0.0.3 predates ExposureTimeMode: reported, not dropped silently.
  EXPECT_EQ(missing, std::vector<std::string>{"ExposureTimeMode"});
  ControlList back;
  EXPECT_TRUE(fromLibcamera(theirs, back).empty());
  EXPECT_EQ(back.get(controls::ExposureTime), 1234);
  EXPECT_EQ(back.get(controls::FrameDurationLimits), (std::vector<int64_t>{33333, 66666}));
}
#endif

TEST(FrameInterface, TheCaptureExampleRunsAndAutoExposureSettles) {
  const auto d = test::tempDir("fi", "capture");
  { std::ofstream(d / "scene.yaml") << kScene; }
  const std::string cmd = std::string(CAMSIM_CAPTURE_EXE) + " --config " + (d / "scene.yaml").string() + " --out " +
                          (d / "frames").string() + " --target-dn 600 --max-ae-frames 6 > " + (d / "log").string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  const std::string log = test::slurp(d / "log");
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << log;
  EXPECT_NE(log.find("auto-exposure settled"), std::string::npos) << log;
  EXPECT_EQ(log.find("WARN"), std::string::npos) << "libcamera's warnings are silenced:\n" << log;
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(std::filesystem::exists(d / "frames" / fmt::format("frame_{:03d}.png", i))) << i;
}

// One request with a buffer on each stream of these roles and formats, through frame 0; the
// bytes each stream's buffer holds (its planes one after another) and the request's metadata.
struct Captured {
  std::vector<std::vector<uint8_t>> bytes;
  std::vector<StreamConfiguration> streams;
  ControlList metadata;
};
Captured captureFrames(const std::vector<std::pair<StreamRole, PixelFormat>>& want, int frames = 1,
                       const std::function<void(ControlList&)>& controls = {}, std::vector<ControlList>* everyFrame = nullptr) {
  Captured out;
  auto cam = camera();
  EXPECT_EQ(cam->acquire(), 0);
  std::vector<StreamRole> roles;
  for (const auto& w : want) roles.push_back(w.first);
  auto cfg = cam->generateConfiguration(std::span<const StreamRole>(roles));
  EXPECT_TRUE(cfg);
  if (!cfg) return out;
  for (size_t i = 0; i < want.size(); ++i)
    if (want[i].second) cfg->at(i).pixelFormat = want[i].second;
  EXPECT_EQ(cfg->validate(), CameraConfiguration::Valid);
  EXPECT_EQ(cam->configure(cfg.get()), 0);
  FrameBufferAllocator alloc(cam);
  auto req = cam->createRequest();
  for (size_t i = 0; i < cfg->size(); ++i) {
    EXPECT_GT(alloc.allocate(cfg->at(i).stream()), 0);
    EXPECT_EQ(req->addBuffer(cfg->at(i).stream(), alloc.buffers(cfg->at(i).stream())[0].get()), 0);
  }
  Completions done;
  done.attach(*cam);
  EXPECT_EQ(cam->start(), 0);
  for (int f = 0; f < frames; ++f) {
    if (f) req->reuse(Request::ReuseBuffers);
    if (controls) controls(req->controls());
    EXPECT_EQ(cam->queueRequest(req.get()), 0);
    Request* r = done.next();
    EXPECT_EQ(r, req.get());
    if (everyFrame) everyFrame->push_back(r->metadata());
  }
  for (size_t i = 0; i < cfg->size(); ++i) {
    const FrameBuffer* fb = req->findBuffer(cfg->at(i).stream());
    const auto& planes = fb->planes();
    const unsigned total = planes.back().offset + planes.back().length - planes[0].offset;
    void* m = mmap(nullptr, planes[0].offset + total, PROT_READ, MAP_SHARED, planes[0].fd.get(), 0);
    EXPECT_NE(m, MAP_FAILED);
    const uint8_t* p = static_cast<const uint8_t*>(m) + planes[0].offset;
    out.bytes.emplace_back(p, p + total);
    munmap(m, planes[0].offset + total);
    unsigned used = 0;
    for (const auto& mp : fb->metadata().planes()) used += mp.bytesused;
    EXPECT_EQ(used, cfg->at(i).frameSize);
    out.streams.push_back(cfg->at(i));
  }
  out.metadata = req->metadata();
  cam->stop();
  alloc.free(cfg->at(0).stream());
  cam->release();
  return out;
}

TEST(FrameInterface, ProcessedStreamsAreThePreviewInLibcamerasFormats) {
  // Frame 0 at the config's exposure and gain is the render's own frame (same seeds), so a
  // processed stream must be preview.png's pixels byte for byte (the preview ISP: demosaic,
  // white balance, QE-derived colour matrix, sRGB), and the raw stream raw.png's DN. The YUV
  // formats are OpenCV's BT.601 I420 of the same picture; libcamera's strides and plane sizes.
  const auto d = test::tempDir("fi", "isp");
  RunOptions opts;
  opts.outDir = (d / "out").string();
  opts.threads = 2;
  runRender(test::configFrom(kScene), opts);
  const cv::Mat preview = cv::imread((d / "out" / "preview.png").string());
  const cv::Mat rawPng = cv::imread((d / "out" / "raw.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(preview.cols, 64);
  const std::vector<uint8_t> bgr(preview.datastart, preview.dataend);

  const Captured both = captureFrames({{StreamRole::Raw, {}}, {StreamRole::Viewfinder, {}}});
  ASSERT_EQ(both.bytes.size(), 2u);
  EXPECT_EQ(both.streams[1].pixelFormat, formats::RGB888);
  EXPECT_EQ(both.streams[1].stride, 64u * 3);
  EXPECT_EQ(both.bytes[1], bgr) << "RGB888 is B, G, R in memory: preview.png's bytes";
  std::vector<uint16_t> dn(64 * 48);
  std::memcpy(dn.data(), both.bytes[0].data(), dn.size() * 2);  // SRGGB12: little-endian words
  EXPECT_EQ(0, std::memcmp(dn.data(), rawPng.data, dn.size() * 2));

  const Captured rgb = captureFrames({{StreamRole::StillCapture, formats::BGR888}});
  for (size_t p = 0; p < 64 * 48; ++p)
    ASSERT_TRUE(rgb.bytes[0][3 * p] == bgr[3 * p + 2] && rgb.bytes[0][3 * p + 2] == bgr[3 * p]) << "BGR888 is R, G, B";

  cv::Mat i420;
  cv::cvtColor(preview, i420, cv::COLOR_BGR2YUV_I420);
  const std::vector<uint8_t> yuv(i420.datastart, i420.dataend);
  const Captured planar = captureFrames({{StreamRole::VideoRecording, formats::YUV420}});
  EXPECT_EQ(planar.streams[0].frameSize, 64u * 48 * 3 / 2);
  EXPECT_EQ(planar.bytes[0], yuv);
  const Captured nv12 = captureFrames({{StreamRole::VideoRecording, {}}});
  EXPECT_EQ(nv12.streams[0].pixelFormat, formats::NV12);
  ASSERT_EQ(nv12.bytes[0].size(), yuv.size());
  const size_t n = 64 * 48;
  EXPECT_TRUE(std::equal(yuv.begin(), yuv.begin() + n, nv12.bytes[0].begin()));
  for (size_t k = 0; k < n / 4; ++k)
    ASSERT_TRUE(nv12.bytes[0][n + 2 * k] == yuv[n + k] && nv12.bytes[0][n + 2 * k + 1] == yuv[n + n / 4 + k]) << k;
}

TEST(FrameInterface, WithAeOffTheManualExposureHoldsAndWithAeOnTheSignalReachesItsTarget) {
  // AE off (the default, as a libcamera app sets it for manual control): every frame reports
  // the ExposureTime the application set. AE on: the mean signal above black settles on 18 %
  // of the range (the scene is linear in exposure: 31.7 DN/ms, so within 1 %).
  std::vector<ControlList> md;
  captureFrames({{StreamRole::Raw, {}}}, 4, [](ControlList& c) {
    c.set(controls::AeEnable, false);
    c.set(controls::ExposureTime, 3000);
  }, &md);
  for (const ControlList& m : md) {
    EXPECT_EQ(m.get(controls::ExposureTime), 3000);
    EXPECT_EQ(m.get(controls::AeEnable), false);
  }
  md.clear();
  const Captured ae = captureFrames({{StreamRole::Raw, {}}}, 6, [](ControlList& c) { c.set(controls::AeEnable, true); }, &md);
  std::vector<uint16_t> dn(64 * 48);
  std::memcpy(dn.data(), ae.bytes[0].data(), dn.size() * 2);
  const double fraction = meanAboveBlack(dn, 64.0) / (4095.0 - 64.0);
  EXPECT_NEAR(fraction, 0.18, 0.18 * 0.01) << "exposure " << *md.back().get(controls::ExposureTime) << " us";
  EXPECT_GT(*md.back().get(controls::ExposureTime), 10000);  // from 2 ms
  EXPECT_EQ(md.back().get(controls::AeEnable), true);
}

TEST(FrameInterface, AwbGivesGreyWorldGainsAndManualColourGainsHold) {
  // AWB on: ColourGains are the grey world of the raw frame (G/R, G/B of the mean signal above
  // black per CFA colour, computed here from the raw stream), and the processed frame uses them.
  const Captured awb = captureFrames({{StreamRole::Raw, {}}, {StreamRole::Viewfinder, {}}}, 1,
                                     [](ControlList& c) { c.set(controls::AwbEnable, true); });
  std::vector<uint16_t> dn(64 * 48);
  std::memcpy(dn.data(), awb.bytes[0].data(), dn.size() * 2);
  double sum[3] = {0, 0, 0}, n[3] = {0, 0, 0};
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      const int c = (y % 2 == 0 && x % 2 == 0) ? 0 : (y % 2 == 1 && x % 2 == 1) ? 2 : 1;  // RGGB
      sum[c] += std::max(0.0, dn[y * 64 + x] - 64.0);
      ++n[c];
    }
  const auto gains = awb.metadata.get(controls::ColourGains);
  ASSERT_TRUE(gains);
  EXPECT_NEAR((*gains)[0], (sum[1] / n[1]) / (sum[0] / n[0]), 1e-5);
  EXPECT_NEAR((*gains)[1], (sum[1] / n[1]) / (sum[2] / n[2]), 1e-5);
  // Manual gains hold, and change the processed frame (not the raw one).
  const Captured manual = captureFrames({{StreamRole::Raw, {}}, {StreamRole::Viewfinder, {}}}, 1, [](ControlList& c) {
    c.set(controls::AwbEnable, false);
    c.set(controls::ColourGains, {2.0f, 1.0f});
  });
  EXPECT_EQ(manual.metadata.get(controls::ColourGains), (std::vector<float>{2.0f, 1.0f}));
  EXPECT_EQ(manual.bytes[0], awb.bytes[0]);
  EXPECT_NE(manual.bytes[1], awb.bytes[1]);
}

TEST(FrameInterface, SignalsConnectObjectsAndTheirMethodsAsLibcamerasDo) {
  struct Listener {
    int calls = 0, last = 0;
    void onValue(int v) { ++calls, last = v; }
  } a, b;
  Signal<int> s;
  s.connect(&a, &Listener::onValue);
  s.connect(&b, &Listener::onValue);
  int lambdaCalls = 0;
  s.connect([&](int) { ++lambdaCalls; });
  s.emit(7);
  EXPECT_EQ(a.calls, 1);
  EXPECT_EQ(a.last, 7);
  EXPECT_EQ(b.calls, 1);
  s.disconnect(&a);
  s.emit(8);
  EXPECT_EQ(a.calls, 1);
  EXPECT_EQ(b.last, 8);
  EXPECT_EQ(lambdaCalls, 2);
}

TEST(FrameInterface, ASimpleCamStyleAppRunsOnCamsimAndBuildsAgainstLibcamera) {
  // examples/simple_cam.cpp: a processed RGB888 viewfinder at 640×480, AeEnable off with
  // ExposureTime and AnalogueGain set, AWB on, requestCompleted connected to a member function,
  // requests reused for 8 frames, on the first camera (the built-in scene's). The same source
  // built against libcamera runs and finds no camera on this machine.
  const auto d = test::tempDir("fi", "simple_cam");
  const std::string cmd = "CAMSIM_CAMERAS= " + std::string(CAMSIM_SIMPLE_CAM_EXE) + " " + (d / "f.ppm").string() + " > " +
                          (d / "log").string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  const std::string log = test::slurp(d / "log");
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << log;
  EXPECT_NE(log.find("default viewfinder configuration is: 640x480-RGB888 stride 1920 frameSize 921600"), std::string::npos) << log;
  for (int seq = 0; seq < 8; ++seq)
    EXPECT_NE(log.find(fmt::format(" seq: {} ", seq)), std::string::npos) << log;
  size_t manual = 0;
  for (size_t at = 0; (at = log.find("ExposureTime: 4000 ", at)) != std::string::npos; ++at) ++manual;
  EXPECT_EQ(manual, 8u) << "AE off: the manual exposure holds\n" << log;
  const cv::Mat ppm = cv::imread((d / "f.ppm").string());
  EXPECT_EQ(ppm.cols, 640);
  EXPECT_EQ(ppm.rows, 480);
#ifdef CAMSIM_HAVE_LIBCAMERA
  const std::string lc = std::string(CAMSIM_SIMPLE_CAM_LIBCAMERA_EXE) + " " + (d / "g.ppm").string() + " > " +
                         (d / "lc.log").string() + " 2>&1";
  const int ls = std::system(lc.c_str());
  const std::string lclog = test::slurp(d / "lc.log");
  EXPECT_TRUE(WIFEXITED(ls)) << lclog;  // no crash: libcamera found no camera on this machine
  EXPECT_NE(lclog.find("No cameras were identified on the system."), std::string::npos) << lclog;
#endif
}

}  // namespace camsim::cam
