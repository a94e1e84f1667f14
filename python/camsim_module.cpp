// The Python module `camsim`: configs from a file, a YAML string or a dict (with --set-style
// overrides), render() and expose() returning numpy arrays without copies where the layout
// allows, the GIL released while rendering and Ctrl-C stopping a render at its next tile.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <future>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/cpus.h"
#include "core/photometry.h"
#include "generated/version.h"
#include "render/sampling.h"
#include "sim/config.h"
#include "sim/default_config.h"
#include "sim/errors.h"
#include "sim/frame.h"
#include "sim/pipeline.h"

namespace py = pybind11;
using namespace camsim;

namespace {

std::vector<Override> overridesOf(const std::vector<std::string>& set) {
  std::vector<Override> o;
  for (const std::string& s : set) o.push_back(parseOverride(s));
  return o;
}

Config fromYaml(const std::string& text, const std::vector<std::string>& set, const std::string& name,
                const std::string& baseDir) {
  return parseConfig(text, name, baseDir, overridesOf(set));
}

// A dict becomes YAML as JSON with one key per line (JSON is YAML), so errors name its line.
Config fromDict(const py::dict& d, const std::vector<std::string>& set, const std::string& baseDir) {
  const py::object json = py::module_::import("json");
  const std::string text = py::str(json.attr("dumps")(d, py::arg("indent") = 2));
  return parseConfig(text, "<dict>", baseDir, overridesOf(set));
}

// The config with render.seed replaced (the frame seed follows it unless sensor.frame_seed is set).
Config withSeed(const Config& cfg, std::optional<uint64_t> seed) {
  if (!seed) return cfg;
  Config c = cfg;
  c.render.seed = *seed;
  auto resolved = std::make_shared<nlohmann::json>(*cfg.resolved);
  (*resolved)["render"]["seed"] = *seed;
  c.resolved = resolved;
  return c;
}

int threadsOr(int threads) { return usableThreads(threads); }

// Runs `work` on a worker thread with the GIL released; every 20 ms the calling thread takes the
// GIL back to run Python's signal handlers, and a KeyboardInterrupt (or any exception they
// raise) sets the interrupt flag, waits for the render to unwind and is re-raised.
template <class F>
auto runInterruptibly(F work) -> decltype(work(static_cast<const std::atomic<bool>*>(nullptr))) {
  using R = decltype(work(static_cast<const std::atomic<bool>*>(nullptr)));
  std::atomic<bool> interrupt{false};
  bool raised = false;
  std::packaged_task<R()> task([&] { return work(&interrupt); });
  std::future<R> done = task.get_future();
  {
    py::gil_scoped_release nogil;
    std::thread t(std::move(task));
    while (done.wait_for(std::chrono::milliseconds(20)) != std::future_status::ready) {
      py::gil_scoped_acquire gil;
      if (!raised && PyErr_CheckSignals() != 0) {
        raised = true;
        interrupt = true;
      }
    }
    t.join();
  }
  if (raised) {
    try {
      done.get();
    } catch (...) {
    }
    throw py::error_already_set();
  }
  return done.get();
}

// A frame in memory, kept alive by every array that views it.
struct Result {
  std::shared_ptr<InMemoryFrame> frame;
  py::object metadataCache = py::none();
};

template <class T>
py::object view(const std::shared_ptr<InMemoryFrame>& f, const std::vector<T>& v, std::vector<py::ssize_t> shape) {
  if (v.empty()) return py::none();
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t s = sizeof(T);
  for (size_t i = shape.size(); i-- > 0;) {
    strides[i] = s;
    s *= shape[i];
  }
  // The capsule holds a reference to the frame: the array's memory lives as long as the array.
  auto* keep = new std::shared_ptr<InMemoryFrame>(f);
  py::capsule owner(keep, [](void* p) { delete static_cast<std::shared_ptr<InMemoryFrame>*>(p); });
  py::array a(py::dtype::of<T>(), shape, strides, v.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::object irradianceArray(const Result& r) {
  const IrradianceImage& im = r.frame->image;
  return view(r.frame, im.E, {im.height, im.width, im.bands});
}

py::object rgbPreview(const Result& r) {
  const InMemoryFrame& f = *r.frame;
  if (f.previewBgr.empty()) return py::none();
  const py::ssize_t h = f.image.height, w = f.image.width;
  // R G B as a view of the B G R bytes: the last axis runs backwards from the third byte.
  auto* keep = new std::shared_ptr<InMemoryFrame>(r.frame);
  py::capsule owner(keep, [](void* p) { delete static_cast<std::shared_ptr<InMemoryFrame>*>(p); });
  py::array a(py::dtype::of<uint8_t>(), {h, w, py::ssize_t{3}}, {w * 3, py::ssize_t{3}, py::ssize_t{-1}},
              f.previewBgr.data() + 2, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

Result render(const Config& cfg, int threads, std::optional<uint64_t> seed) {
  const Config c = withSeed(cfg, seed);
  const int n = threadsOr(threads);
  Result r;
  r.frame = std::make_shared<InMemoryFrame>(
      runInterruptibly([&](const std::atomic<bool>* stop) { return renderInMemory(c, n, stop); }));
  return r;
}

// A sequence, frame by frame: the scene built once (at construction), a frame per next().
struct Sequence {
  std::shared_ptr<SequenceInMemory> frames;
};

Sequence makeSequence(const Config& cfg, int threads, std::optional<uint64_t> seed) {
  const Config c = withSeed(cfg, seed);
  const int n = threadsOr(threads);
  py::gil_scoped_release nogil;
  return Sequence{std::make_shared<SequenceInMemory>(c, n)};
}

// The next frame: a Result, or for a rig a dict of the cameras' Results (in the config's order).
py::object nextFrame(Sequence& s) {
  if (s.frames->next() >= s.frames->frames()) throw py::stop_iteration();
  std::vector<InMemoryFrame> frames =
      runInterruptibly([&](const std::atomic<bool>* stop) { return s.frames->renderCameras(stop); });
  auto result = [](InMemoryFrame& f) {
    Result r;
    r.frame = std::make_shared<InMemoryFrame>(std::move(f));
    return r;
  };
  const std::vector<std::string>& names = s.frames->cameras();
  if (names.empty()) return py::cast(result(frames.front()));
  py::dict out;
  for (size_t i = 0; i < names.size(); ++i) out[py::str(names[i])] = result(frames[i]);
  return out;
}

// The grid of an irradiance array: its band edges (an even split), or the config's own grid.
WavelengthGrid gridOf(const Config& cfg, int bands, const std::optional<std::vector<double>>& edges) {
  if (!edges) {
    const WavelengthGrid g = wavelengthGridOf(cfg);
    if (g.bands() != bands)
      throw py::value_error("the irradiance has " + std::to_string(bands) + " bands but the config's grid has " +
                            std::to_string(g.bands()) + ": pass band_edges_nm (the render's result.band_edges_nm)");
    return g;
  }
  const std::vector<double>& e = *edges;
  if (static_cast<int>(e.size()) != bands + 1)
    throw py::value_error("band_edges_nm needs bands + 1 = " + std::to_string(bands + 1) + " values, got " +
                          std::to_string(e.size()));
  const WavelengthGrid g(e.front(), e.back(), bands);
  for (int b = 0; b <= bands; ++b) {
    const double expected = b < bands ? g.lower_nm(b) : g.max_nm();
    if (!std::isfinite(e[b]) || std::abs(e[b] - expected) > 1e-3)
      throw py::value_error("band_edges_nm must be an even split of its range (finite, increasing); edge " +
                            std::to_string(b) + " is " + std::to_string(e[b]));
  }
  if (!(g.min_nm() >= 200.0 && g.max_nm() <= 2500.0 && g.min_nm() < g.max_nm()))
    throw py::value_error("band_edges_nm must lie within 200–2500 nm and increase");
  return g;
}

Result expose(py::array_t<float, py::array::c_style | py::array::forcecast> E, const Config& cfg,
              std::optional<std::vector<double>> edges, int threads, std::optional<uint64_t> seed) {
  if (E.ndim() != 3) throw py::value_error("irradiance must be H×W×B (float32, W/m² per band)");
  const Config c = withSeed(cfg, seed);
  IrradianceImage img;
  img.height = static_cast<int>(E.shape(0));
  img.width = static_cast<int>(E.shape(1));
  img.bands = static_cast<int>(E.shape(2));
  const int expectW = c.pixels.hasRoi() ? c.pixels.roiWidth : c.pixels.width;
  const int expectH = c.pixels.hasRoi() ? c.pixels.roiHeight : c.pixels.height;
  if (img.width != expectW || img.height != expectH)
    throw py::value_error("the irradiance is " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                          " px but the config's sensor frame is " + std::to_string(expectW) + "x" + std::to_string(expectH));
  const WavelengthGrid grid = gridOf(c, img.bands, edges);
  img.E.assign(E.data(), E.data() + E.size());
  for (size_t i = 0; i < img.E.size(); ++i)
    if (!(img.E[i] >= 0.0f) || !std::isfinite(img.E[i]))
      throw py::value_error("irradiance holds a negative or non-finite value at pixel (" +
                            std::to_string(i / img.bands % img.width) + ", " + std::to_string(i / img.bands / img.width) +
                            "), band " + std::to_string(i % img.bands));
  const int n = threadsOr(threads);
  Result r;
  {
    py::gil_scoped_release nogil;
    r.frame = std::make_shared<InMemoryFrame>(exposeInMemory(c, std::move(img), grid, n));
  }
  return r;
}

}  // namespace

void bindFrameInterface(py::module_& m);  // frame_interface.cpp

PYBIND11_MODULE(camsim, m) {
  m.doc() = "camsim: a physically based camera and sensor simulator (render, optics, sensor) as numpy arrays";
  m.attr("__version__") = CAMSIM_VERSION;
  py::register_exception<ConfigError>(m, "ConfigError", PyExc_ValueError);

  py::class_<Config>(m, "Config", "A parsed, validated camsim config (see docs/config.md).")
      .def_static("from_file", [](const std::string& path, const std::vector<std::string>& set) {
            return loadConfigFile(path, overridesOf(set));
          }, py::arg("path"), py::arg("set") = std::vector<std::string>{},
          "Reads a config file; `set` holds --set-style overrides ('camera.focal_length_mm=6').")
      .def_static("from_yaml", &fromYaml, py::arg("text"), py::arg("set") = std::vector<std::string>{},
                  py::arg("name") = "<string>", py::arg("base_dir") = ".",
                  "Parses config text; `name` labels errors, relative paths resolve against base_dir.")
      .def_static("from_dict", &fromDict, py::arg("config"), py::arg("set") = std::vector<std::string>{},
                  py::arg("base_dir") = ".", "A config from nested dicts and lists, as the YAML would hold them.")
      .def_static("default", [](const std::vector<std::string>& set) {
            return parseConfig(defaultConfigYaml(), "<built-in default>", ".", overridesOf(set));
          }, py::arg("set") = std::vector<std::string>{}, "The built-in default scene (configs/default.yaml).")
      .def_property_readonly("source", [](const Config& c) { return c.source; })
      .def_property_readonly("resolved", [](const Config& c) {
            return py::module_::import("json").attr("loads")(c.resolved->dump());
          }, "Every key with the value used, defaults included, as a dict.")
      .def_property_readonly("frame_size", [](const Config& c) {
            return py::make_tuple(c.pixels.hasRoi() ? c.pixels.roiWidth : c.pixels.width,
                                  c.pixels.hasRoi() ? c.pixels.roiHeight : c.pixels.height);
          }, "(width, height) of the frames it makes, in px.")
      .def("__repr__", [](const Config& c) { return "<camsim.Config " + c.source + ">"; });

  py::class_<Result>(m, "Result", "A rendered or exposed frame; arrays view its memory (read-only).")
      .def_property_readonly("irradiance", &irradianceArray, "H×W×B float32: focal-plane irradiance per band, W/m².")
      .def_property_readonly("band_edges_nm", [](const Result& r) {
            std::vector<double> e;
            for (int b = 0; b < r.frame->grid.bands(); ++b) e.push_back(r.frame->grid.lower_nm(b));
            e.push_back(r.frame->grid.max_nm());
            return py::array(py::cast(e));
          }, "B + 1 band edges, nm.")
      .def_property_readonly("Y", [](const Result& r) -> py::object {
            const IrradianceImage& im = r.frame->image;
            if (im.E.empty()) return py::none();
            const BandValues w = photopicWeights(r.frame->grid);
            py::array_t<float> y({im.height, im.width});
            float* out = y.mutable_data();
            for (size_t p = 0; p < im.pixels(); ++p) {
              double s = 0.0;
              for (int b = 0; b < im.bands; ++b) s += w[b] * im.E[p * im.bands + b];
              out[p] = static_cast<float>(s);
            }
            return y;
          }, "H×W float32: illuminance, lx (computed from the bands).")
      .def_property_readonly("variance", [](const Result& r) {
            return view(r.frame, r.frame->image.variance, {r.frame->image.height, r.frame->image.width});
          }, "H×W float32: variance of each pixel's mean total irradiance, (W/m²)².")
      .def_property_readonly("depth", [](const Result& r) {
            return view(r.frame, r.frame->image.depth_m, {r.frame->image.height, r.frame->image.width});
          }, "H×W float32: distance along the optical axis, m (inf where the ray escaped).")
      .def_property_readonly("normals", [](const Result& r) {
            return view(r.frame, r.frame->image.normal, {r.frame->image.height, r.frame->image.width, 3});
          }, "H×W×3 float32: world normal (0 where the ray escaped).")
      .def_property_readonly("object_id", [](const Result& r) {
            return view(r.frame, r.frame->image.objectId, {r.frame->image.height, r.frame->image.width});
          }, "H×W uint32: object index + 1 (0: none); metadata['ids'] names them.")
      .def_property_readonly("material_id", [](const Result& r) {
            return view(r.frame, r.frame->image.materialId, {r.frame->image.height, r.frame->image.width});
          }, "H×W uint32: material index + 1 (0: none).")
      .def_property_readonly("spp", [](const Result& r) {
            return view(r.frame, r.frame->image.spp, {r.frame->image.height, r.frame->image.width});
          }, "H×W uint32 samples per pixel (adaptive sampling only, else None).")
      .def_property_readonly("raw", [](const Result& r) {
            return view(r.frame, r.frame->raw.dn, {r.frame->raw.height, r.frame->raw.width});
          }, "H×W uint16: the raw frame, DN (None when sensor.enabled is false).")
      .def_property_readonly("electrons", [](const Result& r) {
            return view(r.frame, r.frame->electrons, {r.frame->raw.height, r.frame->raw.width});
          }, "H×W float32: expected electrons per pixel before noise (photo + dark).")
      .def_property_readonly("preview", &rgbPreview, "H×W×3 uint8, R G B: preview.png's pixels.")
      .def_property_readonly("preview_bgr", [](const Result& r) {
            return view(r.frame, r.frame->previewBgr, {r.frame->image.height, r.frame->image.width, 3});
          }, "H×W×3 uint8, B G R (OpenCV's order).")
      .def_property_readonly("metadata", [](Result& r) {
            if (r.metadataCache.is_none())
              r.metadataCache = py::module_::import("json").attr("loads")(r.frame->metadataJson);
            return r.metadataCache;
          }, "metadata.json's content, as a dict.")
      .def_property_readonly("flow", [](const Result& r) -> py::object {
            const InMemoryFrame& f = *r.frame;
            if (f.flowU.empty()) return py::none();
            py::array_t<float> a({f.image.height, f.image.width, 2});
            float* out = a.mutable_data();
            for (size_t p = 0; p < f.flowU.size(); ++p) out[2 * p] = f.flowU[p], out[2 * p + 1] = f.flowV[p];
            return a;
          }, "H×W×2 float32: a sequence frame's optical flow to the next frame (u, v px; sequence.flow_exr), else None.")
      .def_property_readonly("flow_valid", [](const Result& r) {
            return view(r.frame, r.frame->flowValid, {r.frame->image.height, r.frame->image.width});
          }, "H×W float32: 1 where the flow is defined (the pixel sees a surface in front of the next camera).")
      .def_property_readonly("sceneflow_depth", [](const Result& r) {
            return view(r.frame, r.frame->flowDepthNext, {r.frame->image.height, r.frame->image.width});
          }, "H×W float32: each pixel's surface point's depth in the next frame, m.")
      .def_property_readonly("seconds", [](const Result& r) { return r.frame->summary.seconds; })
      .def("__repr__", [](const Result& r) {
        return "<camsim.Result " + std::to_string(r.frame->image.width) + "x" + std::to_string(r.frame->image.height) +
               " px, " + std::to_string(r.frame->image.bands) + " bands" + (r.frame->sensorRan ? ", raw" : "") + ">";
      });

  py::class_<Sequence>(m, "Sequence",
                       "A config's image sequence, frame by frame: iterate it for a Result per frame (the frames "
                       "`camsim render` writes to frames/NNNNNN/), metadata['frame'] holding its timing and pose; for a "
                       "rig, a dict {camera name: Result} per frame (DIR/<name>/frames/NNNNNN/). The scene is built "
                       "once, when the Sequence is made.")
      .def(py::init(&makeSequence), py::arg("config"), py::kw_only(), py::arg("threads") = 0, py::arg("seed") = py::none())
      .def("__len__", [](const Sequence& s) { return s.frames->frames(); })
      .def_property_readonly("cameras", [](const Sequence& s) { return s.frames->cameras(); },
                             "A rig's camera names (the keys of each frame's dict); empty for one camera.")
      .def("__iter__", [](Sequence& s) -> Sequence& { return s; }, py::return_value_policy::reference_internal)
      .def("__next__", &nextFrame);

  bindFrameInterface(m);
  m.def("render", &render, py::arg("config"), py::kw_only(), py::arg("threads") = 0, py::arg("seed") = py::none(),
        "Renders a config (scene → optics → sensor) in memory; the GIL is released while it runs and Ctrl-C "
        "stops it (KeyboardInterrupt). threads=0: every core. seed replaces render.seed.");
  m.def("expose", &expose, py::arg("irradiance"), py::arg("config"), py::kw_only(), py::arg("band_edges_nm") = py::none(),
        py::arg("threads") = 0, py::arg("seed") = py::none(),
        "Exposes an H×W×B irradiance array (W/m² per band) with the config's sensor: a sweep is a Python loop. "
        "band_edges_nm (B + 1, an even split) defaults to the config's own grid.");
}
