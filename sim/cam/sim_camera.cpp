#include "core/cpus.h"
#include "sim/cam/sim_camera.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <optional>
#include <thread>

#include "core/cie_tables.h"
#include "core/photometry.h"
#include "sensor/sensor.h"
#include "sim/frame.h"
#include "sim/raw_preview.h"
#include "sim/sequence.h"

namespace camsim::cam {

namespace {

constexpr unsigned kDefaultBuffers = 4, kMaxBuffers = 16;
constexpr int64_t kReadoutOverhead_us = 100;  ///< the frame takes at least exposure + this

uint64_t boottimeNs() {
  timespec ts{};
  ::clock_gettime(CLOCK_BOOTTIME, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<uint64_t>(ts.tv_nsec);
}

class SimCamera;

class SimConfiguration : public CameraConfiguration {
 public:
  explicit SimConfiguration(const SimCamera& cam) : cam_(cam) {}
  Status validate() override;

 private:
  const SimCamera& cam_;
};

class SimCamera : public Camera {
 public:
  SimCamera(std::string id, Config cfg, int threads) : id_(std::move(id)), cfg_(std::move(cfg)) {
    threads_ = usableThreads(threads);
    const SensorDesc& s = cfg_.sensor;
    width_ = cfg_.pixels.imageWidth();
    height_ = cfg_.pixels.imageHeight();
    // The frames' pattern, seen from their first pixel (a region of interest may start on an odd one).
    cfaOrder_ = properties::colorFilterArrangementOf(cfaSeenFrom(s.cfa, cfg_.pixels.roiX0, cfg_.pixels.roiY0));
    const int bits = s.adcBits;
    native_ = rawFormat(cfaOrder_, bits, false);
    if (!native_) native_ = rawFormat(cfaOrder_, cfaOrder_ == properties::MONO ? 12 : 16, false);
    using namespace controls;
    const int32_t exp_us = static_cast<int32_t>(std::clamp(std::lround(s.exposureTime_s * 1e6), 1L, 10000000L));
    info_[&ExposureTime] = {int32_t{1}, int32_t{10000000}, exp_us};
    info_[&ExposureTimeMode] = {int32_t{ExposureTimeModeManual}, int32_t{ExposureTimeModeManual}, int32_t{ExposureTimeModeManual}};
    const float maxGain = static_cast<float>(std::max(64.0, s.analogueGain));
    info_[&AnalogueGain] = {1.0f, maxGain, static_cast<float>(s.analogueGain)};
    info_[&AnalogueGainMode] = {int32_t{AnalogueGainModeManual}, int32_t{AnalogueGainModeManual}, int32_t{AnalogueGainModeManual}};
    info_[&DigitalGain] = {1.0f, 16.0f, 1.0f};
    info_[&ColourGains] = {0.0f, 32.0f, std::vector<float>{1.0f, 1.0f}};
    info_[&FrameDurationLimits] = {int64_t{1000}, int64_t{20000000}, std::vector<int64_t>{33333, 10000100}};
    if (cfg_.sequence.enabled) {
      // A sequence streams at its own frame rate until the application sets other limits.
      const int64_t period = std::clamp<int64_t>(std::llround(cfg_.sequence.framePeriod_s() * 1e6), 1000, 20000000);
      info_[&FrameDurationLimits] = {int64_t{1000}, int64_t{20000000}, std::vector<int64_t>{period, period}};
      fdLimits_ = {period, period};
      const int rows = cfg_.pixels.hasRoi() ? cfg_.pixels.roiHeight : cfg_.pixels.height;
      readout_us_ = std::max<int64_t>(kReadoutOverhead_us, std::llround(rows * s.readout.lineTime_s * 1e6));
    }
    info_[&AeEnable] = {false, true, false};
    info_[&AwbEnable] = {false, true, false};
    properties_.set(properties::Model, std::string("camsim ") + id_);
    properties_.set(properties::PixelArraySize, Size{static_cast<unsigned>(cfg_.pixels.width),
                                                     static_cast<unsigned>(cfg_.pixels.height)});
    properties_.set(properties::UnitCellSize, Size{static_cast<unsigned>(std::lround(cfg_.pixels.pitchX_m * 1e9)),
                                                   static_cast<unsigned>(std::lround(cfg_.pixels.pitchY_m * 1e9))});
    properties_.set(properties::ColorFilterArrangement, cfaOrder_);
    exposure_us_ = exp_us;
    gain_ = static_cast<float>(s.analogueGain);
  }
  ~SimCamera() override { doStop(); }

  const std::string& id() const override { return id_; }
  const ControlInfoMap& controls() const override { return info_; }
  const ControlList& properties() const override { return properties_; }

  // A raw stream and a processed one (the preview ISP's): at most one of each. Viewfinder and
  // StillCapture default to RGB888 (B, G, R bytes), VideoRecording to NV12.
  std::unique_ptr<CameraConfiguration> generateConfiguration(std::span<const StreamRole> roles) override {
    auto c = std::make_unique<SimConfiguration>(*this);
    int raw = 0, processed = 0;
    for (StreamRole r : roles) {
      StreamConfiguration sc;
      if (r == StreamRole::Raw) {
        ++raw;
        sc.pixelFormat = native_;
      } else {
        ++processed;
        sc.pixelFormat = r == StreamRole::VideoRecording && evenSize() ? formats::NV12 : formats::RGB888;
      }
      sc.size = {static_cast<unsigned>(width_), static_cast<unsigned>(height_)};
      sc.bufferCount = kDefaultBuffers;
      layout(sc);
      c->addConfiguration(sc);
    }
    if (raw > 1 || processed > 1) return nullptr;  // one raw and one processed stream at most
    return c;
  }

  bool evenSize() const { return width_ % 2 == 0 && height_ % 2 == 0; }
  /// libcamera's stride (plane 0) and frame size (every plane) of the configuration's format.
  static void layout(StreamConfiguration& sc) {
    if (isProcessedFormat(sc.pixelFormat)) {
      const std::vector<PlaneLayout> planes = processedPlanes(sc.pixelFormat, sc.size.width, sc.size.height);
      sc.stride = planes[0].stride;
      sc.frameSize = 0;
      for (const PlaneLayout& p : planes) sc.frameSize += p.length;
    } else {
      sc.stride = formatInfo(sc.pixelFormat).stride(sc.size.width);
      sc.frameSize = sc.stride * sc.size.height;
    }
  }

  int width_ = 0, height_ = 0;
  int32_t cfaOrder_ = 0;
  PixelFormat native_;

 protected:
  int doConfigure(const CameraConfiguration&) override { return 0; }  // frames follow each stream's configuration

  int doStart(const ControlList* controls) override {
    sequence_ = 0;
    nextTimestamp_ = boottimeNs();
    sceneTime_s_ = cfg_.sequence.start_s;
    if (controls) apply(*controls);
    stopping_ = false;
    producer_ = std::thread([this] { run(); });
    return 0;
  }

  void doStop() override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (!producer_.joinable()) return;
      stopping_ = true;
    }
    cv_.notify_all();
    producer_.join();
    // Requests still queued are cancelled, in order, as libcamera does on stop().
    std::deque<Request*> left;
    {
      std::lock_guard<std::mutex> lock(mu_);
      left.swap(queue_);
    }
    for (Request* r : left) {
      for (const auto& [stream, fb] : r->buffers()) {
        FrameBuffer::Metadata md;
        md.status = FrameBuffer::Metadata::FrameCancelled;
        md.planes_.assign(std::max<size_t>(1, fb->planes().size()), {0});
        completeBuffer(r, fb, md);
      }
      completeRequest(r, Request::RequestCancelled);
    }
    for (auto& [fd, m] : maps_) ::munmap(m.first, m.second);
    maps_.clear();
  }

  void doQueue(Request* r) override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      queue_.push_back(r);
    }
    cv_.notify_one();
  }

 private:
  // Controls persist from the request that sets them on, as in libcamera.
  void apply(const ControlList& c) {
    if (auto v = c.get(controls::ExposureTime)) exposure_us_ = *v;
    if (auto v = c.get(controls::AnalogueGain)) gain_ = *v;
    if (auto v = c.get(controls::DigitalGain)) digitalGain_ = *v;
    if (auto v = c.get(controls::ColourGains)) colourGains_ = *v;
    if (auto v = c.get(controls::FrameDurationLimits)) fdLimits_ = {std::min((*v)[0], (*v)[1]), std::max((*v)[0], (*v)[1])};
    if (auto v = c.get(controls::AeEnable)) aeEnable_ = *v;
    if (auto v = c.get(controls::AwbEnable)) awbEnable_ = *v;
  }

  // The white balance the ISP applies: grey world on this frame (AWB), the application's
  // ColourGains, or the D65 balance of the QE curves; red and blue over green.
  std::vector<float> whiteBalanceFor(const RawFrame& raw, const Sensor& sensor, const ColourRendering& cr) const {
    if (awbEnable_ && sensor.desc().cfa != Cfa::Mono) {
      double sum[3] = {0, 0, 0};
      size_t n[3] = {0, 0, 0};
      const double black = sensor.desc().blackLevel_DN;
      for (int y = 0; y < raw.height; ++y)
        for (int x = 0; x < raw.width; ++x) {
          const int c = sensor.channelAt(x, y);
          sum[c] += std::max(0.0, raw.dn[static_cast<size_t>(y) * raw.width + x] - black);
          ++n[c];
        }
      const double m[3] = {sum[0] / std::max<size_t>(1, n[0]), sum[1] / std::max<size_t>(1, n[1]), sum[2] / std::max<size_t>(1, n[2])};
      if (m[0] > 0 && m[2] > 0) return {static_cast<float>(m[1] / m[0]), static_cast<float>(m[1] / m[2])};
    }
    if (!colourGains_.empty()) return colourGains_;
    return {static_cast<float>(cr.whiteBalance[0] / cr.whiteBalance[1]), static_cast<float>(cr.whiteBalance[2] / cr.whiteBalance[1])};
  }

  // Auto-exposure, frame to frame: the mean signal above black toward kAeTarget of the range
  // (an 18 % grey card at full scale), by at most a factor of 8 a frame, within the frame limits.
  void autoExpose(const RawFrame& raw, const SensorDesc& d) {
    constexpr double kAeTarget = 0.18;
    const double black = d.blackLevel_DN, range = std::ldexp(1.0, d.adcBits) - 1.0 - black;
    double sum = 0.0;
    for (uint16_t v : raw.dn) sum += std::max(0.0, v - black);
    const double mean = range > 0 && !raw.dn.empty() ? sum / static_cast<double>(raw.dn.size()) / range : 0.0;
    const double ratio = mean > 0 ? std::clamp(kAeTarget / mean, 0.125, 8.0) : 8.0;
    const double next = std::clamp(exposure_us_ * ratio, 1.0, static_cast<double>(fdLimits_[1] - kReadoutOverhead_us));
    exposure_us_ = static_cast<int32_t>(std::lround(next));
  }

  void ensureRendered() {
    if (rendered_) return;
    // The config's frame job, noise budget included.
    job_ = makeFrameJob(cfg_);
    img_ = renderFrame(job_, threads_).image;
    renders_++;
    measureScene();
    rendered_ = true;
  }

  // A sequence's next frame: the scene at this frame's simulated time, this exposure.
  void renderSequenceFrame(uint32_t index, double exposure_s) {
    if (!frames_)
      frames_ = onRig_ ? std::make_unique<SequenceRenderer>(cfg_, SequenceRenderer::buildScene(cfg_), *onRig_)
                       : std::make_unique<SequenceRenderer>(cfg_);
    SequenceFrame f = frames_->prepare(static_cast<int>(index), sceneTime_s_, exposure_s);
    job_ = f.job;
    img_ = renderFrame(job_, threads_).image;
    renders_++;
    measureScene();
  }

  void measureScene() {
    // Scene statistics for the metadata: the mean focal-plane spectrum's illuminance and its
    // correlated colour temperature (McCamy's formula on the CIE 1931 chromaticity).
    const WavelengthGrid& g = job_.grid();
    const BandValues w = photopicWeights(g);
    std::vector<double> mean(g.bands(), 0.0);
    for (size_t p = 0; p < img_.pixels(); ++p)
      for (int b = 0; b < g.bands(); ++b) mean[b] += img_.E[p * g.bands() + b];
    double Ev = 0, X = 0, Y = 0, Z = 0;
    for (int b = 0; b < g.bands(); ++b) {
      mean[b] /= static_cast<double>(img_.pixels());
      Ev += w[b] * mean[b];
      const int steps = 16;
      for (int k = 0; k < steps; ++k) {
        const double nm = g.lower_nm(b) + (k + 0.5) * (g.upper_nm(b) - g.lower_nm(b)) / steps;
        const double t = (nm - cie::kTableStart_nm) / cie::kTableStep_nm;
        const int i = std::clamp(static_cast<int>(t), 0, cie::kTableSize - 2);
        const double f = std::clamp(t - i, 0.0, 1.0);
        auto lerp = [&](const double* tab) { return tab[i] * (1 - f) + tab[i + 1] * f; };
        const double e = mean[b] / steps;
        X += lerp(cie::kX) * e, Y += lerp(cie::kY) * e, Z += lerp(cie::kZ) * e;
      }
    }
    const double s = X + Y + Z;
    colourTemperature_ = 0;
    if (s > 0) {
      const double x = X / s, y = Y / s, n = (x - 0.3320) / (0.1858 - y);
      colourTemperature_ = static_cast<int32_t>(std::lround(449 * n * n * n + 3525 * n * n + 6823.3 * n + 5520.33));
    }
    // Lux: the illuminance on an 18 % grey Lambertian scene that gives this mean focal-plane
    // illuminance through the camera equation E = π·L·T/(4N²), L = 0.18·E_scene/π.
    const double N = job_.camera->workingFNumber(), T = cfg_.camera.transmittance.eval(555.0);
    lux_ = static_cast<float>(T > 0 ? 4.0 * N * N * Ev / (0.18 * T) : 0.0);
  }

  // The buffer's first plane, mapped with every plane after it (a YUV frame's U and V).
  uint8_t* mapped(const FrameBuffer& fb) {
    const FrameBuffer::Plane& p = fb.planes()[0];
    size_t extent = 0;
    for (const auto& q : fb.planes()) extent = std::max<size_t>(extent, q.offset + q.length);
    auto it = maps_.find(p.fd);
    if (it != maps_.end() && it->second.second >= extent) return static_cast<uint8_t*>(it->second.first) + p.offset;
    if (it != maps_.end()) {
      ::munmap(it->second.first, it->second.second);
      maps_.erase(it);
    }
    void* m = ::mmap(nullptr, extent, PROT_READ | PROT_WRITE, MAP_SHARED, p.fd, 0);
    if (m == MAP_FAILED) return nullptr;
    maps_[p.fd] = {m, extent};
    return static_cast<uint8_t*>(m) + p.offset;
  }

  void run() {
    for (;;) {
      Request* r = nullptr;
      {
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
        if (stopping_) return;
        r = queue_.front();
        queue_.pop_front();
      }
      capture(r);
    }
  }

  void capture(Request* r) {
    if (!cfg_.sequence.enabled) ensureRendered();
    const int32_t aeExposure = exposure_us_;
    apply(r->controls());
    if (aeEnable_) exposure_us_ = aeExposure;  // AE owns the exposure; a request's ExposureTime waits for AE off
    // Frame timing: the frame lasts exposure + readout, within the limits; an exposure longer
    // than the longest frame allows is shortened, and the metadata says so.
    int64_t exposure = exposure_us_;
    exposure = std::min<int64_t>(exposure, fdLimits_[1] - readout_us_);
    exposure = std::max<int64_t>(exposure, 1);
    const int64_t frameDuration = std::clamp<int64_t>(exposure + readout_us_, fdLimits_[0], fdLimits_[1]);
    // A sequence renders each frame at its simulated time, which FrameDuration advances.
    if (cfg_.sequence.enabled) renderSequenceFrame(sequence_, static_cast<double>(exposure) * 1e-6);
    SensorDesc d = cfg_.sensor;
    d.exposureTime_s = static_cast<double>(exposure) * 1e-6;
    d.analogueGain = gain_;
    const Sensor sensor(d, cfg_.pixels, job_.grid());
    const uint64_t seed = frameSeedOf(cfg_) + sequence_;
    RawFrame raw = exposeFrame(sensor, img_, seed, threads_).raw;
    if (digitalGain_ != 1.0f) {
      const double maxDn = std::ldexp(1.0, d.adcBits) - 1.0, black = d.blackLevel_DN;
      for (uint16_t& v : raw.dn) v = static_cast<uint16_t>(std::clamp(std::nearbyint((v - black) * digitalGain_ + black), 0.0, maxDn));
    }
    const uint32_t seq = sequence_++;
    // A sequence's timestamps are its simulated clock: the start of this frame's exposure.
    const uint64_t ts = cfg_.sequence.enabled ? static_cast<uint64_t>(std::llround(sceneTime_s_ * 1e9)) : nextTimestamp_;
    nextTimestamp_ += static_cast<uint64_t>(frameDuration) * 1000u;
    sceneTime_s_ += static_cast<double>(frameDuration) * 1e-6;
    ControlList& md = mutableMetadata(r);
    md.set(controls::ExposureTime, static_cast<int32_t>(exposure));
    md.set(controls::ExposureTimeMode, int32_t{controls::ExposureTimeModeManual});
    md.set(controls::AeEnable, aeEnable_);
    md.set(controls::AwbEnable, awbEnable_);
    md.set(controls::AnalogueGain, gain_);
    md.set(controls::AnalogueGainMode, int32_t{controls::AnalogueGainModeManual});
    md.set(controls::DigitalGain, digitalGain_);
    md.set(controls::FrameDuration, frameDuration);
    md.set(controls::FrameDurationLimits, std::vector<int64_t>{fdLimits_[0], fdLimits_[1]});
    md.set(controls::SensorTimestamp, static_cast<int64_t>(ts));
    const int32_t black16 = static_cast<int32_t>(std::lround(d.blackLevel_DN * std::ldexp(1.0, 16 - d.adcBits)));
    md.set(controls::SensorBlackLevels, std::vector<int32_t>(4, black16));
    // The colour rendering (white balance and matrix from the QE curves) is the same for every
    // exposure and gain: computed once.
    if (!colourRendering_) colourRendering_ = colourRendering(sensor, job_.grid());
    ColourRendering cr = *colourRendering_;
    const std::vector<float> gains = whiteBalanceFor(raw, sensor, cr);
    if (d.cfa != Cfa::Mono) {
      md.set(controls::ColourGains, gains);  // applied to processed streams; raw frames do not change
      cr.whiteBalance = {gains[0], 1.0, gains[1]};
    }
    md.set(controls::Lux, lux_);
    if (colourTemperature_ > 0) md.set(controls::ColourTemperature, colourTemperature_);
    md.set(controls::SensorTemperature, static_cast<float>(d.temperature_C));
    sequenceOf(r) = seq;
    std::vector<uint8_t> bgr;  // the ISP's output, made once for any processed stream
    for (const auto& [stream, fb] : r->buffers()) {
      FrameBuffer::Metadata bm;
      bm.sequence = seq;
      bm.timestamp = ts;
      const StreamConfiguration& sc = stream->configuration();
      const bool processed = isProcessedFormat(sc.pixelFormat);
      // The buffer's first plane starts at its offset; the planes lie one after another.
      uint8_t* dst = fb->planes().empty() ? nullptr : mapped(*fb);
      unsigned have = 0;
      for (const auto& p : fb->planes()) have += p.length;
      if (!dst || have < sc.frameSize) {
        bm.status = FrameBuffer::Metadata::FrameError;
        bm.planes_.assign(std::max<size_t>(1, fb->planes().size()), {0});
      } else if (processed) {
        if (bgr.empty()) bgr = rawPreviewBgr(raw, sensor, cr);
        std::vector<PlaneLayout> planes = processedPlanes(sc.pixelFormat, sc.size.width, sc.size.height);
        const unsigned base = planes[0].offset;
        for (PlaneLayout& p : planes) p.offset -= base;
        packProcessed(bgr.data(), sc.size.width, sc.size.height, sc.pixelFormat, planes, dst);
        for (const PlaneLayout& p : planes) bm.planes_.push_back({p.length});
      } else {
        packFrame(raw.dn.data(), d.adcBits, sc.size.width, sc.size.height, sc.pixelFormat, sc.stride, dst);
        bm.planes_ = {{sc.frameSize}};
      }
      completeBuffer(r, fb, bm);
    }
    if (aeEnable_) autoExpose(raw, d);
    completeRequest(r, Request::RequestComplete);
  }

  std::string id_;
  Config cfg_;
  int threads_ = 1;
  ControlInfoMap info_;
  ControlList properties_;
  // Producer.
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Request*> queue_;
  std::thread producer_;
  bool stopping_ = false;
  std::map<int, std::pair<void*, size_t>> maps_;
  // Sensor state that controls change (persistent across frames).
  int32_t exposure_us_ = 1000;
  float gain_ = 1.0f, digitalGain_ = 1.0f;
  std::vector<float> colourGains_;  ///< empty: the D65 white balance from the QE curves
  std::optional<ColourRendering> colourRendering_;  ///< from the QE curves, once known
  bool aeEnable_ = false, awbEnable_ = false;
  std::array<int64_t, 2> fdLimits_{33333, 10000100};
  uint32_t sequence_ = 0;
  uint64_t nextTimestamp_ = 0;
  // The render, reused by every frame.
  bool rendered_ = false;
  std::unique_ptr<SequenceRenderer> frames_;  // a sequence: the scene built once, a render per frame
  double sceneTime_s_ = 0.0;                  // the next frame's simulated exposure start
  int64_t readout_us_ = kReadoutOverhead_us;  // the frame takes at least exposure + this
  FrameJob job_;
  IrradianceImage img_;
  float lux_ = 0;
  int32_t colourTemperature_ = 0;

 public:
  int renders_ = 0;
  std::optional<Pose> onRig_;  // a rig camera of a sequence: its place on the moving rig (set once, when made)
};

CameraConfiguration::Status SimConfiguration::validate() {
  adjustments_.clear();
  if (config_.empty()) {
    adjustments_.push_back("no stream configured");
    return Invalid;
  }
  Status status = Valid;
  if (config_.size() > 2) {
    adjustments_.push_back(fmt::format("{} streams asked for; this camera has one raw and one processed stream", config_.size()));
    config_.resize(2);
    status = Adjusted;
  }
  bool haveRaw = false, haveProcessed = false;
  for (size_t i = 0; i < config_.size(); ++i) {
    StreamConfiguration& sc = config_[i];
    const PixelFormatInfo& asked = formatInfo(sc.pixelFormat);
    bool processed = isProcessedFormat(sc.pixelFormat);
    if (processed) {
      if ((sc.pixelFormat == formats::NV12 || sc.pixelFormat == formats::YUV420) && !cam_.evenSize()) {
        adjustments_.push_back(fmt::format("pixelFormat {} needs an even frame size ({}x{}); adjusted to RGB888",
                                           sc.pixelFormat.toString(), cam_.width_, cam_.height_));
        sc.pixelFormat = formats::RGB888;
        status = Adjusted;
      }
    } else if (!asked.isValid() || asked.cfaOrder != cam_.cfaOrder_) {
      // The same depth and packing in the sensor's CFA order if there is one, else the native
      // format (or, when a raw stream is taken already, the processed RGB888).
      PixelFormat f = asked.isValid() ? rawFormat(cam_.cfaOrder_, asked.bitsPerPixel, asked.packed) : PixelFormat{};
      if (!f) f = haveRaw ? formats::RGB888 : cam_.native_;
      adjustments_.push_back(fmt::format("pixelFormat {} is not supported by this sensor; adjusted to {}",
                                         sc.pixelFormat.toString(), f.toString()));
      sc.pixelFormat = f;
      processed = isProcessedFormat(f);
      status = Adjusted;
    }
    if ((processed && haveProcessed) || (!processed && haveRaw)) {
      adjustments_.push_back(fmt::format("stream {} is a second {} stream; this camera has one of each", i,
                                         processed ? "processed" : "raw"));
      config_.resize(i);
      status = Adjusted;
      break;
    }
    (processed ? haveProcessed : haveRaw) = true;
    const Size full{static_cast<unsigned>(cam_.width_), static_cast<unsigned>(cam_.height_)};
    if (!(sc.size == full)) {
      adjustments_.push_back(fmt::format("size {} adjusted to the sensor's {} (no scaler)", sc.size.toString(), full.toString()));
      sc.size = full;
      status = Adjusted;
    }
    if (sc.bufferCount == 0 || sc.bufferCount > kMaxBuffers) {
      const unsigned b = sc.bufferCount == 0 ? kDefaultBuffers : kMaxBuffers;
      adjustments_.push_back(fmt::format("bufferCount {} adjusted to {} (1 to {})", sc.bufferCount, b, kMaxBuffers));
      sc.bufferCount = b;
      status = Adjusted;
    }
    const unsigned stride = sc.stride;
    SimCamera::layout(sc);
    if (stride != 0 && stride != sc.stride) {
      adjustments_.push_back(fmt::format("stride {} adjusted to {} (libcamera's stride for {} at width {})", stride,
                                         sc.stride, sc.pixelFormat.toString(), sc.size.width));
      status = Adjusted;
    }
  }
  return status;
}

}  // namespace

std::shared_ptr<Camera> makeSimCamera(const std::string& id, Config cfg, int threads) {
  return std::make_shared<SimCamera>(id, std::move(cfg), threads);
}

std::shared_ptr<Camera> makeSimRigCamera(const std::string& id, Config cfg, const Pose& onRig, int threads) {
  auto c = std::make_shared<SimCamera>(id, std::move(cfg), threads);
  c->onRig_ = onRig;
  return c;
}

int simRenderCount(const Camera& c) {
  const auto* s = dynamic_cast<const SimCamera*>(&c);
  return s ? s->renders_ : -1;
}

}  // namespace camsim::cam
