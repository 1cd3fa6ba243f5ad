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

#include <filesystem>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "run_support.hpp"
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
  const VoxelCounts& in = g.counts_in_bounds();
  py::dict d;  // inside V^E, as `vsep map` prints them
  d["unknown"] = g.voxels_in_bounds() - in.free - in.occupied;
  d["free"] = in.free;
  d["occupied_normal"] = in.occupied - in.salient - in.inhibited;
  d["occupied_salient"] = in.salient;
  d["occupied_inhibited"] = in.inhibited;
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
  } else if (py::isinstance<py::str>(config) || py::isinstance(config, py::module_::import("pathlib").attr("Path"))) {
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
  const fs::path dir = keep ? fs::path(std::string(py::str(out)))
                            : fs::temp_directory_path() /
                                  ("vsep_py_" + std::to_string(::getpid()) + "_" +
                                   std::to_string(seed) + "_" + planner);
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
      if (!keep) fs::remove_all(dir);
      throw;
    }
    if (!keep) fs::remove_all(dir);
  }
  return py::module_::import("json").attr("loads")(json);
}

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

  m.def("load_map", &load_map, py::arg("path"), "Reads a .vsepmap");
  m.def("saliency", &saliency, py::arg("image"), py::arg("scale") = 0.25,
        "The saliency model's S_l of an RGB (H x W x 3) or grey image, uint8 H x W");
  m.def("run_mission", &run_mission, py::arg("scene"), py::arg("planner") = "vsep",
        py::arg("seed") = 1, py::arg("config") = py::none(), py::arg("out") = py::none(),
        py::arg("duration") = py::none(),
        "Flies one simulated mission as `vsep run` does and returns metrics.json as a dict; "
        "`out` keeps its outputs there (default: none kept)");
}
