// The Python module `vsep` (pybind11): maps, the saliency model and simulated missions for
// researchers who script studies. Importable from the build tree (PYTHONPATH=build/python) and
// installed by `cmake --install`. Errors are Python exceptions carrying the C++ message; the
// GIL is released while C++ works (loading, the saliency model, a mission).
//
// Arrays: images in are numpy uint8 arrays, H x W x 3 in RGB order (numpy's convention; the
// model itself runs on OpenCV's BGR) or H x W grey; arrays out are numpy arrays that own a
// copy (a map's voxels are not stored contiguously, so a view is not possible).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "run_support.hpp"
#include "vsep/engine.hpp"
#include "vsep/io/map_file.hpp"
#include "vsep/io/mission_config.hpp"
#include "vsep/io/scene_file.hpp"
#include "vsep/kernels/saliency.hpp"
#include "vsep/sim/metrics.hpp"
#include "vsep/sim/world.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace vsep::python {
namespace {

/// A map shared with Python (VoxelGrid is large; the wrapper only holds it).
struct Map {
  std::shared_ptr<VoxelGrid> grid;
};

Map load_map(const fs::path& path) {
  py::gil_scoped_release release;
  return Map{std::make_shared<VoxelGrid>(io::load_map(path))};
}

py::dict counts(const Map& m) {
  const VoxelGrid& g = *m.grid;
  const std::array<uint64_t, 5> in = g.state_counts_in_bounds();
  auto of = [&](VoxelState s) { return in[static_cast<std::size_t>(s)]; };
  py::dict d;  // inside V^E, as `vsep map` prints them
  d["unknown"] = of(VoxelState::kUnknown);
  d["free"] = of(VoxelState::kFree);
  d["occupied_normal"] = of(VoxelState::kOccupiedNormal);
  d["occupied_salient"] = of(VoxelState::kOccupiedSalient);
  d["occupied_inhibited"] = of(VoxelState::kOccupiedInhibited);
  return d;
}

/// Centres (N x 3, metres, world frame) and states (N, VoxelState codes) of every stored
/// occupied voxel, in the map's storage order.
std::pair<py::array_t<double>, py::array_t<uint8_t>> occupied_voxels(const Map& m) {
  const VoxelGrid& g = *m.grid;
  std::vector<double> xyz;
  std::vector<uint8_t> states;
  g.for_each_known_voxel([&](const VoxelKey& k, VoxelState s) {
    if (!is_occupied(s)) return;
    const Vec3d c = g.center_of(k);
    xyz.insert(xyz.end(), {c.x(), c.y(), c.z()});
    states.push_back(static_cast<uint8_t>(s));
  });
  const auto n = static_cast<py::ssize_t>(states.size());
  py::array_t<double> a({n, py::ssize_t{3}});
  std::copy(xyz.begin(), xyz.end(), a.mutable_data());
  py::array_t<uint8_t> b(n);
  std::copy(states.begin(), states.end(), b.mutable_data());
  return {a, b};
}

/// An RGB (H x W x 3) or grey (H x W) uint8 image as a BGR cv::Mat (a copy).
cv::Mat bgr_of(const py::array& image) {
  const auto img = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(image);
  if (!img) throw py::value_error("image: expected a numpy array of uint8");
  if (img.ndim() == 2) {
    cv::Mat grey(static_cast<int>(img.shape(0)), static_cast<int>(img.shape(1)), CV_8UC1,
                 const_cast<uint8_t*>(img.data()));
    cv::Mat bgr;
    cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
    return bgr;
  }
  if (img.ndim() != 3 || img.shape(2) != 3)
    throw py::value_error("image: expected H x W x 3 (RGB) or H x W (grey), got " +
                          std::to_string(img.ndim()) + " dimensions");
  cv::Mat rgb(static_cast<int>(img.shape(0)), static_cast<int>(img.shape(1)), CV_8UC3,
              const_cast<uint8_t*>(img.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

py::array_t<uint8_t> saliency(const py::array& image, double scale) {
  const cv::Mat bgr = bgr_of(image);
  SaliencyConfig c;  // as `vsep saliency`
  c.processing_scale = scale;
  cv::Mat s;
  SaliencyStatus status;
  {
    py::gil_scoped_release release;
    SaliencyModel model(c);  // throws std::invalid_argument for a bad scale
    status = model.compute(bgr, s);
  }
  if (status != SaliencyStatus::kOk)
    throw py::value_error(std::string("saliency: ") + to_string(status));
  py::array_t<uint8_t> out({static_cast<py::ssize_t>(s.rows), static_cast<py::ssize_t>(s.cols)});
  for (int y = 0; y < s.rows; ++y)
    std::copy(s.ptr<uint8_t>(y), s.ptr<uint8_t>(y) + s.cols, out.mutable_data(y, 0));
  return out;
}

/// `key.path=value` overrides from a nested dict, in the keys of a config file.
void flatten(const py::handle& node, const std::string& prefix, std::vector<std::string>& out) {
  if (py::isinstance<py::dict>(node)) {
    for (const auto& [k, v] : node.cast<py::dict>()) {
      const std::string key = py::str(k);
      flatten(v, prefix.empty() ? key : prefix + "." + key, out);
    }
    return;
  }
  if (prefix.empty()) throw py::value_error("config: expected a dict of config keys");
  std::string value;
  if (py::isinstance<py::bool_>(node))
    value = node.cast<bool>() ? "true" : "false";
  else if (py::isinstance<py::list>(node) || py::isinstance<py::tuple>(node)) {
    std::ostringstream os;
    os << '[';
    bool first = true;
    for (const auto& x : node) {
      os << (first ? "" : ", ") << std::string(py::str(x));
      first = false;
    }
    os << ']';
    value = os.str();
  } else {
    value = py::str(node);
  }
  out.push_back(prefix + "=" + value);
}

/// A mission config from None, a YAML file path, a list of paths (later ones override), or a
/// dict in the keys of a config file.
MissionConfig mission_config(const py::object& config) {
  std::vector<std::string> files, sets;
  if (config.is_none()) {
  } else if (py::isinstance<py::str>(config) ||
             py::isinstance(config, py::module_::import("pathlib").attr("Path"))) {
    files.push_back(py::str(config));
  } else if (py::isinstance<py::list>(config)) {
    for (const auto& f : config)
      files.push_back(py::str(f));
  } else if (py::isinstance<py::dict>(config)) {
    flatten(config, "", sets);
  } else {
    throw py::type_error("config: expected None, a file path, a list of paths or a dict");
  }
  return io::load_mission_configs(files, sets);
}

py::object run_mission(const std::string& scene, const std::string& planner, uint64_t seed,
                       const py::object& config, const py::object& out,
                       const py::object& duration) {
  if (planner != "vsep" && planner != "nbvp")
    throw py::value_error("planner: expected 'vsep' or 'nbvp', got '" + planner + "'");
  MissionConfig c = mission_config(config);
  c.engine.planner.mode = planner == "nbvp" ? PlannerMode::kNbvp : PlannerMode::kVsep;
  c.engine.planner.seed = seed;
  if (!duration.is_none()) {
    const double d = duration.cast<double>();
    if (!(d > 0.0)) throw py::value_error("duration: must be > 0 s");
    c.engine.planner.endurance_s = d;
  }
  // Without `out`, the outputs go to a temporary directory that is removed afterwards.
  const bool keep = !out.is_none();
  static std::atomic<uint64_t> missions{0};  // unique per call, also across Python threads
  const fs::path dir =
      keep ? fs::path(std::string(py::str(out)))
           : fs::temp_directory_path() / ("vsep_py_" + std::to_string(::getpid()) + "_" +
                                          std::to_string(missions.fetch_add(1)));
  std::string json;
  {
    py::gil_scoped_release release;
    const sim::SceneSpec spec = io::load_scene(scene);
    const sim::World world(spec);
    cli::RunSpec run;
    run.world = &world;
    run.scene_name = spec.name;
    run.scene_file = scene;
    run.planner = planner;
    run.out = dir;
    run.config = c;
    const std::vector<VoxelKey> observable = observable_voxels(world, c);
    try {
      const cli::RunOutcome r = cli::run_and_write(run, observable);
      json = r.json.dump();
    } catch (...) {
      std::error_code ignored;  // the mission's error is the one to report
      if (!keep) fs::remove_all(dir, ignored);
      throw;
    }
    if (!keep) fs::remove_all(dir);
  }
  return py::module_::import("json").attr("loads")(json);
}

/// A float64 array of the given shape (a copy of any numeric array), or a ValueError naming
/// `what`.
py::array_t<double> doubles(const py::handle& a, std::initializer_list<py::ssize_t> shape,
                            const char* what) {
  auto x = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  bool ok = x && x.ndim() == static_cast<py::ssize_t>(shape.size());
  std::size_t i = 0;
  for (const py::ssize_t n : shape)
    ok = ok && x.shape(static_cast<py::ssize_t>(i++)) == n;
  if (!ok) {
    std::string dims;
    for (const py::ssize_t n : shape)
      dims += (dims.empty() ? "" : " x ") + std::to_string(n);
    throw py::value_error(std::string(what) + ": expected a " + dims + " array of numbers");
  }
  return x;
}

/// The Engine (vsep/engine.hpp) for a caller with its own frames and, optionally, its own
/// attention model.
class PyEngine {
 public:
  PyEngine(const py::object& config, const py::handle& bounds) {
    const auto b = doubles(bounds, {2, 3}, "bounds ((minx, miny, minz), (maxx, maxy, maxz))");
    EngineConfig c = mission_config(config).engine;
    c.map.bounds = {Vec3d(b.at(0, 0), b.at(0, 1), b.at(0, 2)),
                    Vec3d(b.at(1, 0), b.at(1, 1), b.at(1, 2))};
    engine_ = std::make_unique<Engine>(c);  // std::invalid_argument names a bad field
  }

  py::dict integrate(const py::array& rgb, const py::array& depth, const py::handle& K,
                     const py::handle& T_W_C, double stamp, const py::object& saliency) {
    CameraFrame f;
    f.bgr = bgr_of(rgb);
    const auto d = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(depth);
    if (!d || d.ndim() != 2 || d.shape(0) != f.bgr.rows || d.shape(1) != f.bgr.cols)
      throw py::value_error("depth: expected an H x W array of metres, the colour image's size");
    f.depth_m = cv::Mat(f.bgr.rows, f.bgr.cols, CV_32FC1);
    std::copy(d.data(), d.data() + d.size(), f.depth_m.ptr<float>());
    const auto k = doubles(K, {3, 3}, "K");
    f.K = {k.at(0, 0), k.at(1, 1), k.at(0, 2), k.at(1, 2), f.bgr.cols, f.bgr.rows};
    const auto t = doubles(T_W_C, {4, 4}, "T_W_C");
    Eigen::Matrix4d T;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        T(r, c) = t.at(r, c);
    f.T_W_C = Pose(T);
    f.stamp_s = stamp;
    if (!saliency.is_none()) {
      const auto s =
          py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(saliency);
      if (!s || s.ndim() != 2 || s.shape(0) != f.bgr.rows || s.shape(1) != f.bgr.cols)
        throw py::value_error("saliency: expected an H x W uint8 array, the colour image's size");
      f.saliency = cv::Mat(f.bgr.rows, f.bgr.cols, CV_8UC1);
      std::copy(s.data(), s.data() + s.size(), f.saliency.ptr<uint8_t>());
    }
    FrameResult r;
    {
      py::gil_scoped_release release;
      r = engine_->integrate(f);
    }
    py::dict out;
    out["status"] = to_string(r.status);
    out["ok"] = r.ok();
    out["message"] = r.message;
    out["explored_fraction"] = r.explored_fraction;
    out["salient_voxels"] = r.salient_voxels;
    return out;
  }

  py::dict plan(const py::handle& state, double stamp, const py::object& deadline_ms) {
    const auto x = doubles(state, {4}, "state (x, y, z, yaw)");
    PlanRequest req{{Vec3d(x.at(0), x.at(1), x.at(2)), x.at(3)}, stamp};
    Deadline deadline = no_deadline();
    if (!deadline_ms.is_none()) {
      const double ms = deadline_ms.cast<double>();
      if (!(ms > 0.0)) throw py::value_error("deadline_ms: must be > 0");
      deadline = SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                                          std::chrono::duration<double, std::milli>(ms));
    }
    PlanResult r;
    {
      py::gil_scoped_release release;
      r = engine_->plan(req, deadline);
    }
    py::array_t<double> path({static_cast<py::ssize_t>(r.path.size()), py::ssize_t{4}});
    for (std::size_t i = 0; i < r.path.size(); ++i) {
      const State4& w = r.path[i];
      const auto j = static_cast<py::ssize_t>(i);
      path.mutable_at(j, 0) = w.position.x();
      path.mutable_at(j, 1) = w.position.y();
      path.mutable_at(j, 2) = w.position.z();
      path.mutable_at(j, 3) = w.yaw_rad;
    }
    py::dict out;
    out["status"] = to_string(r.status);
    out["phase"] = to_string(r.phase);
    out["message"] = r.message;
    out["path"] = path;
    out["exploration_gain"] = r.exploration_gain;
    out["saliency_gain"] = r.saliency_gain;
    out["straight_saliency_gain"] = r.straight_saliency_gain;
    out["gaze_gain"] = r.gaze_gain;
    return out;
  }

  Map map() const { return Map{std::make_shared<VoxelGrid>(*engine_->map_snapshot())}; }

 private:
  std::unique_ptr<Engine> engine_;
};

}  // namespace
}  // namespace vsep::python

PYBIND11_MODULE(vsep, m) {
  using namespace vsep;
  using namespace vsep::python;
  m.doc() = "vsep: visual saliency-aware exploration (maps, the saliency model, missions)";
  m.attr("STATE_FREE") = static_cast<int>(VoxelState::kFree);
  m.attr("STATE_OCCUPIED_NORMAL") = static_cast<int>(VoxelState::kOccupiedNormal);
  m.attr("STATE_OCCUPIED_SALIENT") = static_cast<int>(VoxelState::kOccupiedSalient);
  m.attr("STATE_OCCUPIED_INHIBITED") = static_cast<int>(VoxelState::kOccupiedInhibited);

  py::class_<Map>(m, "Map", "A voxel map (.vsepmap)")
      .def_property_readonly(
          "resolution", [](const Map& x) { return x.grid->resolution(); }, "r, metres")
      .def_property_readonly(
          "bounds",
          [](const Map& x) {
            const Aabb& b = x.grid->bounds();
            return py::make_tuple(py::make_tuple(b.min.x(), b.min.y(), b.min.z()),
                                  py::make_tuple(b.max.x(), b.max.y(), b.max.z()));
          },
          "V^E as ((minx, miny, minz), (maxx, maxy, maxz)), metres")
      .def("counts", &counts,
           "Voxels per state inside V^E (unknown, free, occupied_normal, occupied_salient, "
           "occupied_inhibited), as `vsep map` prints them")
      .def(
          "occupied", [](const Map& x) { return occupied_voxels(x).first; },
          "Centres of the stored occupied voxels, N x 3, metres")
      .def(
          "states", [](const Map& x) { return occupied_voxels(x).second; },
          "States of the voxels occupied() returns (STATE_OCCUPIED_*), N")
      .def(
          "save",
          [](const Map& x, const fs::path& p) {
            py::gil_scoped_release release;
            io::save_map(*x.grid, p);
          },
          py::arg("path"), "Writes the map as a .vsepmap (atomically)");

  py::class_<PyEngine>(m, "Engine",
                       "The engine: integrate camera frames, plan (vsep/engine.hpp). config: "
                       "None, a YAML path, a list of paths, or a dict in a config file's keys; "
                       "bounds: V^E, ((minx, miny, minz), (maxx, maxy, maxz)) in metres")
      .def(py::init<const py::object&, const py::handle&>(), py::arg("config"), py::arg("bounds"))
      .def("integrate", &PyEngine::integrate, py::arg("rgb"), py::arg("depth"), py::arg("K"),
           py::arg("T_W_C"), py::arg("stamp"), py::arg("saliency") = py::none(),
           "One frame: rgb H x W x 3 uint8, depth H x W metres (z along the optical axis, 0 "
           "none), K 3 x 3, T_W_C 4 x 4 (optical frame in the world), stamp s; saliency an "
           "optional H x W uint8 S_l of one's own attention model. Returns a dict with status")
      .def("plan", &PyEngine::plan, py::arg("state"), py::arg("stamp"),
           py::arg("deadline_ms") = py::none(),
           "One planning iteration from state (x, y, z, yaw); returns status, phase, path "
           "(N x 4) and the gains")
      .def("map", &PyEngine::map, "A copy of the map as of the last frame");

  m.def("load_map", &load_map, py::arg("path"), "Reads a .vsepmap");
  m.def("saliency", &saliency, py::arg("image"), py::arg("scale") = 0.25,
        "The saliency model's S_l of an RGB (H x W x 3) or grey image, uint8 H x W");
  m.def("run_mission", &run_mission, py::arg("scene"), py::arg("planner") = "vsep",
        py::arg("seed") = 1, py::arg("config") = py::none(), py::arg("out") = py::none(),
        py::arg("duration") = py::none(),
        "Flies one simulated mission as `vsep run` does and returns metrics.json as a dict; "
        "`out` keeps its outputs there (default: none kept)");
}
