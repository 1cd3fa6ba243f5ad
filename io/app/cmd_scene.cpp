// vsep scene SCENE [-o FILE.png]: prints a summary of a scene and writes a top-down image.
// vsep scene SCENE --check-path PATH.csv [--box X,Y,Z]: checks a path against the scene's
// ground truth: the collision box at every waypoint and every 2 cm between them must lie
// inside the bounds and touch no object (sim::World::first_collision). PATH.csv has a header
// naming x, y and z (or x_m, y_m, z_m: paths.csv of vsep run) columns (metres, world frame; other
// columns are ignored, e.g. plans.csv of vsep replay); with a `plan` column, only rows of the same
// plan are joined. Exit 1 on a collision.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "images.hpp"
#include "vsep/io/scene_file.hpp"
#include "vsep/sim/render.hpp"
#include "vsep/sim/world.hpp"

namespace vsep::cli {
namespace {

struct SceneOptions {
  std::string scene;
  std::string output;
  double px_per_m = 60.0;
  std::string check_path;
  std::vector<double> box{sim::kCollisionBoxSize_m.x(), sim::kCollisionBoxSize_m.y(),
                          sim::kCollisionBoxSize_m.z()};
};

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');)
    out.push_back(cell);
  return out;
}

/// The --check-path check; returns the exit code.
int check_path(const sim::World& world, const SceneOptions& o) {
  std::ifstream in(o.check_path);
  if (!in) throw std::runtime_error(o.check_path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(o.check_path + ": empty");
  const std::vector<std::string> head = split_csv(line);
  auto column = [&](const std::string& name) {
    const auto it = std::find(head.begin(), head.end(), name);
    return it == head.end() ? -1 : static_cast<int>(it - head.begin());
  };
  auto coordinate = [&](const std::string& axis) {  // x, or x_m as vsep run writes it
    const int c = column(axis);
    return c >= 0 ? c : column(axis + "_m");
  };
  const int cx = coordinate("x"), cy = coordinate("y"), cz = coordinate("z"), cp = column("plan");
  if (cx < 0 || cy < 0 || cz < 0)
    throw std::runtime_error(o.check_path +
                             ": the header must name x, y and z (or x_m, y_m and z_m) columns");
  const Vec3d box(o.box[0], o.box[1], o.box[2]);
  std::size_t rows = 0, samples = 0;
  std::optional<Vec3d> prev;
  std::string prev_plan;
  for (int row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    const std::vector<std::string> c = split_csv(line);
    const int need = std::max({cx, cy, cz, cp});
    if (static_cast<int>(c.size()) <= need)
      throw std::runtime_error(o.check_path + ":" + std::to_string(row) + ": too few columns");
    Vec3d p;
    try {
      p = {std::stod(c[static_cast<std::size_t>(cx)]), std::stod(c[static_cast<std::size_t>(cy)]),
           std::stod(c[static_cast<std::size_t>(cz)])};
    } catch (const std::exception&) {
      throw std::runtime_error(o.check_path + ":" + std::to_string(row) + ": not a number");
    }
    const std::string plan = cp >= 0 ? c[static_cast<std::size_t>(cp)] : "";
    if (prev && plan != prev_plan) prev.reset();
    const Vec3d from = prev ? *prev : p;
    samples += prev ? static_cast<std::size_t>(
                          std::max(1, static_cast<int>(std::ceil((p - from).norm() / 0.02))))
                    : 1;
    if (const std::optional<Vec3d> q =
            world.first_collision(from, p, box, 0.02, prev.has_value())) {
      std::printf(
          "collision: %s row %d: the %.2f x %.2f x %.2f m box at [%.3f %.3f %.3f] "
          "leaves the bounds or touches an object of %s\n",
          o.check_path.c_str(), row, box.x(), box.y(), box.z(), q->x(), q->y(), q->z(),
          o.scene.c_str());
      return 1;
    }
    prev = p;
    prev_plan = plan;
    ++rows;
  }
  if (rows == 0) throw std::runtime_error(o.check_path + ": no waypoints");
  std::printf("collision-free: %zu waypoints, %zu box positions checked in %s\n", rows, samples,
              o.scene.c_str());
  return 0;
}

std::string v3(const Vec3d& v) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(2) << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return s.str();
}

/// Objects lying entirely at or above the top of the bounds: ceilings, hidden in the image.
bool is_ceiling(const sim::World& w, std::size_t i) {
  return w.object_bounds(i).min.z() >= w.bounds().max.z() - 0.01;
}

/// Orthographic view from above (ceilings left out) with the bounds, a 1 m grid, the salient
/// objects outlined and labelled, and the start state with its collision box.
cv::Mat top_down(const sim::World& world, double ppm) {
  const Aabb view = world.bounds().expanded(sim::kBoundsSlack_m);
  const int W = static_cast<int>(std::ceil(view.size().x() * ppm));
  const int H = static_cast<int>(std::ceil(view.size().y() * ppm));
  auto to_px = [&](const Vec3d& p) {
    return cv::Point2d((p.x() - view.min.x()) * ppm - 0.5,
                       (view.max.y() - p.y()) * ppm - 0.5);  // north up
  };
  auto ipt = [&](const Vec3d& p) {
    return cv::Point(static_cast<int>(std::lround(to_px(p).x)),
                     static_cast<int>(std::lround(to_px(p).y)));
  };

  std::vector<WorldMesh> meshes;
  for (std::size_t i = 0; i < world.num_objects(); ++i) {
    if (is_ceiling(world, i)) continue;
    for (const sim::PartSpec& part : world.object(i).parts)
      meshes.push_back(sim::tessellate(part, static_cast<uint32_t>(i)));
  }
  const WorldScene scene(std::move(meshes));
  RenderConfig shading;
  shading.light_dir_W = Vec3f(0.3f, 0.5f, 1.0f).normalized();
  const double z0 = world.bounds().max.z() + 10.0, floor_z = world.bounds().min.z(),
               height = world.bounds().size().z();

  cv::Mat img(H, W, CV_8UC3, cv::Scalar(40, 40, 40));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      WorldRay ray;
      ray.origin =
          Vec3f(static_cast<float>(view.min.x() + (u + 0.5) / ppm),
                static_cast<float>(view.max.y() - (v + 0.5) / ppm), static_cast<float>(z0));
      ray.dir = -Vec3f::UnitZ();
      const WorldHit hit = scene.intersect(ray);
      if (!hit.hit()) continue;
      const double z = z0 - hit.t;
      // Brighter with height so that walls and furniture stand out from the floor.
      const float k =
          static_cast<float>(0.55 + 0.45 * std::clamp((z - floor_z) / height, 0.0, 1.0));
      const Vec3f rgb = shade(scene, hit, shading) * k;
      img.at<cv::Vec3b>(v, u) = cv::Vec3b(cv::saturate_cast<uint8_t>(255 * rgb.z()),
                                          cv::saturate_cast<uint8_t>(255 * rgb.y()),
                                          cv::saturate_cast<uint8_t>(255 * rgb.x()));
    }

  // 1 m grid and the bounds.
  for (double x = std::ceil(view.min.x()); x <= view.max.x(); x += 1.0)
    cv::line(img, ipt({x, view.min.y(), 0}), ipt({x, view.max.y(), 0}), cv::Scalar(90, 90, 90), 1);
  for (double y = std::ceil(view.min.y()); y <= view.max.y(); y += 1.0)
    cv::line(img, ipt({view.min.x(), y, 0}), ipt({view.max.x(), y, 0}), cv::Scalar(90, 90, 90), 1);
  cv::rectangle(img, ipt(world.bounds().min), ipt(world.bounds().max), cv::Scalar(255, 255, 0), 2);

  // Salient objects: outline of the footprint (convex hull of the vertices seen from above).
  for (const uint32_t id : world.salient_objects()) {
    std::vector<cv::Point> pts;
    for (const sim::PartSpec& part : world.object(id).parts)
      for (const Vec3f& p : sim::tessellate(part, id).vertices_W)
        pts.push_back(ipt(p.cast<double>()));
    std::vector<cv::Point> hull;
    cv::convexHull(pts, hull);
    cv::polylines(img, std::vector<std::vector<cv::Point>>{hull}, true, cv::Scalar(255, 0, 255), 2,
                  cv::LINE_AA);
    // Label to the right of the footprint, or to its left where it would leave the image.
    const Aabb& b = world.object_bounds(id);
    const std::string& name = world.object(id).name;
    int baseline = 0;
    const cv::Size text = cv::getTextSize(name, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &baseline);
    cv::Point at = ipt({b.max.x() + 0.05, b.center().y(), 0});
    if (at.x + text.width >= W) at.x = ipt({b.min.x() - 0.05, 0, 0}).x - text.width;
    at.x = std::clamp(at.x, 2, std::max(2, W - text.width - 2));
    at.y = std::clamp(at.y + text.height / 2, 22 + text.height, H - 4);
    cv::putText(img, name, at, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 0, 255), 1,
                cv::LINE_AA);
  }

  // Start state: collision box, position, heading.
  const State4& s = world.start();
  const Aabb box = sim::box_at(s.position);
  cv::rectangle(img, ipt(box.min), ipt(box.max), cv::Scalar(0, 220, 0), 2);
  const Vec3d head = s.position + 0.8 * Vec3d(std::cos(s.yaw_rad), std::sin(s.yaw_rad), 0.0);
  cv::arrowedLine(img, ipt(s.position), ipt(head), cv::Scalar(0, 220, 0), 2, cv::LINE_AA, 0, 0.25);
  cv::putText(img, world.spec().name + "  (grid 1 m, cyan: bounds, magenta: salient, green: start)",
              cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
  return img;
}

int run_scene(const SceneOptions& o) {
  const sim::World world(io::load_scene(o.scene));
  if (!o.check_path.empty()) return check_path(world, o);
  const Aabb& b = world.bounds();
  const State4& s = world.start();
  std::size_t parts = 0;
  for (std::size_t i = 0; i < world.num_objects(); ++i)
    parts += world.object(i).parts.size();
  std::cout << "scene " << world.spec().name << " (" << o.scene << ")\n"
            << "  bounds V^E " << v3(b.min) << " to " << v3(b.max) << ", " << std::setprecision(4)
            << b.size().x() << " x " << b.size().y() << " x " << b.size().z() << " m, "
            << b.volume() << " m^3\n"
            << "  start " << v3(s.position) << " yaw " << s.yaw_rad * 180.0 / std::numbers::pi
            << " deg, collision box " << (world.is_free(s.position) ? "free" : "NOT FREE") << "\n"
            << "  " << world.num_objects() << " objects (" << world.salient_objects().size()
            << " salient), " << parts << " parts, " << world.scene().num_triangles()
            << " triangles\n";
  for (std::size_t i = 0; i < world.num_objects(); ++i) {
    const sim::ObjectSpec& obj = world.object(i);
    std::string kinds;
    for (const sim::PartSpec& p : obj.parts) {
      if (!kinds.empty()) kinds += '+';
      kinds += sim::to_string(p.kind);
    }
    if (obj.parts.size() > 3) kinds = std::to_string(obj.parts.size()) + " parts";
    std::cout << "  " << std::setw(3) << i << " " << (obj.salient ? "*" : " ") << " " << std::left
              << std::setw(24) << obj.name << std::right << " " << std::setw(16) << kinds << "  "
              << v3(world.object_bounds(i).min) << " to " << v3(world.object_bounds(i).max) << "\n";
  }
  std::cout << "  (* salient: ground truth for evaluation)\n";

  const std::string out =
      o.output.empty() ? std::filesystem::path(o.scene).stem().string() + "_top.png" : o.output;
  write_image(out, top_down(world, o.px_per_m));
  std::cout << "wrote " << out << "\n";
  return 0;
}

}  // namespace

void add_scene(CLI::App& app, Runner& run) {
  auto o = std::make_shared<SceneOptions>();
  CLI::App* cmd =
      app.add_subcommand("scene", "Print a summary of a scene file and write a top-down image");
  cmd->add_option("scene", o->scene, "Scene file (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", o->output, "Top-down image (default: <scene name>_top.png)");
  cmd->add_option("--px-per-m", o->px_per_m, "Image resolution, pixels per metre")
      ->capture_default_str()
      ->check(CLI::Range(5.0, 400.0));
  cmd->add_option("--check-path", o->check_path,
                  "Check a path (CSV with x,y,z columns) against the scene instead; exit 1 on "
                  "a collision")
      ->check(CLI::ExistingFile);
  cmd->add_option("--box", o->box, "With --check-path: the collision box X,Y,Z in metres")
      ->expected(3)
      ->delimiter(',')
      ->capture_default_str();
  cmd->callback([o, &run] { run = [o] { return run_scene(*o); }; });
}

}  // namespace vsep::cli
