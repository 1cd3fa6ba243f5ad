// Fuzz target: Planner::plan (what Engine::plan runs on its snapshot) on the fixed maps of
// data/maps, with planner configs, states, mission times and deadlines from the input, and a
// second iteration from a point of the first path (the branch memory between iterations).
// Contract (planner.hpp): the constructor throws std::invalid_argument for a bad config and
// nothing else; plan() never throws, never reports kInternalError, and a path starts at the
// requested position and keeps to the map's bounds.

#include <cstdint>
#include <stdexcept>

#include "fuzz_support.hpp"
#include "vsep/engine/config.hpp"
#include "vsep/engine/kernel_gain_source.hpp"
#include "vsep/engine/planner/planner.hpp"
#include "vsep/io/map_file.hpp"

namespace {

using vsep::fuzz::any_double;

struct FixedMap {
  vsep::VoxelGrid grid;
  vsep::GainEvaluator eval;
};

FixedMap load(const char* name) {
  vsep::VoxelGrid g = vsep::io::load_map(std::filesystem::path(VSEP_DATA_DIR) / "maps" / name);
  vsep::GainConfig c;
  c.resolution_m = g.resolution();
  return {std::move(g), vsep::GainEvaluator(c)};
}

void check(const vsep::PlanResult& r, const vsep::State4& from, const vsep::VoxelGrid& grid) {
  using vsep::fuzz::finding;
  if (r.status == vsep::PlanStatus::kInternalError) finding("plan: kInternalError: " + r.message);
  if (!r.has_path()) return;
  if (r.path.front().position != from.position) finding("plan: the path does not start at ξ_0");
  const vsep::Aabb box = grid.config().bounds.expanded(1e-9);
  for (const vsep::State4& s : r.path) {
    if (!s.position.allFinite() || !std::isfinite(s.yaw_rad))
      finding("plan: a non-finite waypoint");
    if (!box.contains(s.position)) finding("plan: a waypoint outside the bounds");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace vsep;
  static FixedMap maps[] = {load("arena_half.vsepmap"), load("e_x_start.vsepmap")};
  FuzzedDataProvider in(data, size);
  const FixedMap& m = maps[in.ConsumeIntegralInRange<int>(0, 1)];
  PlannerConfig c = default_planner();
  c.mode = in.ConsumeBool() ? PlannerMode::kVsep : PlannerMode::kNbvp;
  c.seed = in.ConsumeIntegral<uint64_t>();
  c.endurance_s = in.ConsumeBool() ? 300.0 : any_double(in, 100.0);
  c.exploration.n_max = in.ConsumeIntegralInRange<int>(-1, 60);
  c.exploration.n_min = in.ConsumeIntegralInRange<int>(0, 20);
  c.exploration.edge_length_m = in.ConsumeBool() ? 2.0 : any_double(in, 1.0);
  c.exploration.goal_yaw_candidates = in.ConsumeIntegralInRange<int>(0, 9);
  c.saliency.n_max = in.ConsumeIntegralInRange<int>(0, 120);
  c.saliency.yaw_candidates = in.ConsumeIntegralInRange<int>(0, 9);
  c.saliency.gain_sample_period_s = in.ConsumeBool() ? 0.0 : any_double(in, 1.0);
  if (in.ConsumeBool()) {
    c.saliency.budget.mode = TimeBudgetConfig::Mode::kFixedRatio;
    c.saliency.budget.fixed_ratio = any_double(in, 2.0);
  }
  c.saliency_driven.start_explored_fraction = in.ConsumeFloatingPointInRange(0.0, 1.0);
  c.saliency_driven.n_max = in.ConsumeIntegralInRange<int>(0, 60);
  c.gaze.enabled = in.ConsumeBool();
  c.gaze.period_s = in.ConsumeBool() ? 1.0 : any_double(in, 1.0);
  c.gaze.min_exploration_ratio = in.ConsumeFloatingPointInRange(-0.5, 1.5);
  std::optional<Planner> planner;
  try {
    planner.emplace(c);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  const KernelGainSource gains(m.eval, m.grid);
  const Aabb& b = m.grid.config().bounds;
  State4 s;
  if (in.ConsumeBool()) {  // inside the bounds
    for (int i = 0; i < 3; ++i)
      s.position[i] = b.min[i] + in.ConsumeProbability<double>() * (b.max[i] - b.min[i]);
    s.yaw_rad = in.ConsumeFloatingPointInRange(-10.0, 10.0);
  } else {
    s = {{any_double(in, 3.0), any_double(in, 3.0), any_double(in, 1.0)}, any_double(in, 3.0)};
  }
  const double t =
      in.ConsumeBool() ? in.ConsumeFloatingPointInRange(0.0, 400.0) : any_double(in, 100.0);
  auto deadline = [&] {
    return SteadyClock::now() + std::chrono::milliseconds(in.ConsumeIntegralInRange<int>(0, 40));
  };
  const PlanResult first = planner->plan(m.grid, gains, s, t, deadline());
  check(first, s, m.grid);
  if (first.has_path()) {
    const State4 next =
        first.path[in.ConsumeIntegralInRange<std::size_t>(0, first.path.size() - 1)];
    check(planner->plan(m.grid, gains, next, t + 5.0, deadline()), next, m.grid);
  }
  return 0;
}
