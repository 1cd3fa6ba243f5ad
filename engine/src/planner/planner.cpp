#include "vsep/engine/planner/planner.hpp"

#include <tbb/task_group.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "vsep/engine/planner/sampling.hpp"

namespace vsep {

namespace {

constexpr double kPi = std::numbers::pi;

double ms_since(SteadyClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - t0).count();
}

[[noreturn]] void bad(const std::string& what) {
  throw std::invalid_argument("PlannerConfig: " + what);
}

/// splitmix64: decorrelates the per-iteration seeds.
uint64_t mix_seed(uint64_t seed, uint64_t iteration) {
  uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (iteration + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace

void validate(const PlannerConfig& c) {
  const auto& e = c.exploration;
  if (e.n_min < 1 || e.n_max < e.n_min) bad("exploration: need 1 <= n_min <= n_max");
  if (!(e.edge_length_m > 0.0) || !std::isfinite(e.edge_length_m))
    bad("exploration.edge_length_m must be > 0");
  if (!(e.lambda >= 0.0) || !std::isfinite(e.lambda)) bad("exploration.lambda must be >= 0");
  if (!(e.min_gain_voxels >= 0.0)) bad("exploration.min_gain_voxels must be >= 0");
  if (e.batch < 1) bad("exploration.batch must be >= 1");
  const auto& s = c.saliency;
  if (s.n_max < 1 || s.n_hard_max < s.n_max) bad("saliency: need 1 <= n_max <= n_hard_max");
  if (!(s.local_set_radius_m > 0.0)) bad("saliency.local_set_radius_m must be > 0");
  if (!(s.min_edge_length_m > 0.0)) bad("saliency.min_edge_length_m must be > 0");
  if (s.batch < 1) bad("saliency.batch must be >= 1");
  if (s.yaw_candidates < 1) bad("saliency.yaw_candidates must be >= 1");
  if (!(s.gain_sample_period_s >= 0.0) || !std::isfinite(s.gain_sample_period_s))
    bad("saliency.gain_sample_period_s must be >= 0");
  validate(s.budget);
  const auto& d = c.saliency_driven;
  if (!(d.start_explored_fraction > 0.0 && d.start_explored_fraction <= 1.0))
    bad("saliency_driven.start_explored_fraction must be in (0, 1]");
  if (d.n_max < 1 || d.batch < 1 || !(d.edge_length_m > 0.0))
    bad("saliency_driven: n_max, batch, edge_length_m must be positive");
  if (d.yaw_candidates < 1) bad("saliency_driven.yaw_candidates must be >= 1");
  if (!(c.endurance_s > 0.0) || !std::isfinite(c.endurance_s)) bad("endurance_s must be > 0");
  validate(c.collision);
  c.motion.validate();
}

const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kPathFound:
      return "path found";
    case PlanStatus::kDeadlineBestSoFar:
      return "deadline hit, best so far";
    case PlanStatus::kNoAdmissiblePath:
      return "no admissible path";
    case PlanStatus::kExplorationDone:
      return "exploration done";
    case PlanStatus::kMissionOver:
      return "mission over";
    case PlanStatus::kInvalidInput:
      return "invalid input";
    case PlanStatus::kInternalError:
      return "internal error";
  }
  return "?";
}

const char* to_string(PlanPhase p) {
  return p == PlanPhase::kExploration ? "exploration" : "saliency-driven";
}

/// Everything one iteration shares between its layers.

Planner::Planner(const PlannerConfig& config) : config_(config), budget_(config.saliency.budget) {
  validate(config_);
}

void Planner::reset() {
  branch_memory_.clear();
  saliency_branch_memory_.clear();
  budget_.reset();
  iteration_ = 0;
  phase_ = PlanPhase::kExploration;
}

namespace {

/// Extends the tree from the node nearest to `target` by at most `max_len` towards it.
/// Returns the new node's index, or nothing when the motion collides, or starts at the root
/// and is shorter than one voxel: the robot's own voxels are exempt from the collision check
/// (collision.hpp), and a first step that short would leave the robot inside them, so the
/// executed segment would not move it. Deeper in the tree short motions are allowed (NBVP's
/// RRT has no minimum step): rejecting them there made a tree that fills a small V^S at
/// voxel spacing spend its whole attempt budget on rejections (BM_PlanIteration: 22.5 ms
/// against 4 ms, bench/README.md).
template <class YawFn, class AcceptFn>
std::optional<int32_t> extend(Tree& tree, const Vec3d& target, double max_len,
                              const CollisionChecker& checker, const MotionLimits& motion,
                              YawFn&& yaw_of, AcceptFn&& accept) {
  const int32_t parent = tree.nearest(target);
  const TreeNode& p = tree[static_cast<std::size_t>(parent)];
  Vec3d dir = target - p.state.position;
  const double len = dir.norm();
  if (len < (parent == 0 ? checker.resolution() : 1e-6)) return std::nullopt;
  if (len > max_len) dir *= max_len / len;
  const Vec3d pos = p.state.position + dir;
  const double step = dir.norm();
  if (!accept(p, pos, step)) return std::nullopt;
  if (!checker.segment_free(p.state.position, pos)) return std::nullopt;
  TreeNode n;
  n.state = {pos, yaw_of(p, pos, step)};
  n.parent = parent;
  n.length_m = p.length_m + step;
  n.time_s = p.time_s + travel_time_s(p.state, n.state, motion);
  return tree.add(n);
}

Aabb shrink(const Aabb& box, const Vec3d& half) {
  Aabb b{box.min + half, box.max - half};
  for (int a = 0; a < 3; ++a)
    if (b.min[a] > b.max[a]) b.min[a] = b.max[a] = box.center()[a];
  return b;
}

}  // namespace

struct Planner::Iteration {
  const VoxelGrid& grid;
  const GainSource& gains;
  State4 root;
  double t_r;  // remaining endurance
  Deadline deadline;
  CollisionChecker checker;
  Rng rng;
  Aabb sample_box;  // V^E shrunk by half the collision box
  bool deadline_hit = false;
  /// Set by plan_exploration(): gain remains, but no branch that sees it fits t_r.
  bool gain_out_of_reach = false;
  std::vector<State4> views;  // scratch for batched gains
  std::vector<double> values;

  /// A target for T^E and T^SD. NBVP samples in the ball around the root whose radius is
  /// the diagonal of V^E and drops what falls outside V^E. That ball holds all of V^E, so its
  /// samples that are kept are uniform in V^E: sample there directly (in long, flat volumes
  /// such as the arena, 98 % of the ball's samples fall outside and used up the attempt
  /// budget with a dozen nodes).
  [[nodiscard]] Vec3d sample_V_E() { return sample_in_box(sample_box, rng); }
  /// The acceptance test of trees without one (all but T^S).
  static bool any_motion(const TreeNode&, const Vec3d&, double) { return true; }

  [[nodiscard]] bool out_of_time() {
    if (!deadline_hit && SteadyClock::now() >= deadline) deadline_hit = true;
    return deadline_hit;
  }

  /// Samples (`sample()` → a target; targets outside sample_box are dropped) and extends
  /// `tree` until `pending` holds `batch` new nodes, the tree has `max_nodes` nodes besides
  /// the root, or `attempts` reaches `max_attempts`.
  template <class SampleFn, class YawFn, class AcceptFn>
  void grow(Tree& tree, std::vector<int32_t>& pending, int batch, int max_nodes, int& attempts,
            int max_attempts, SampleFn&& sample, double edge_length_m, const MotionLimits& motion,
            YawFn&& yaw_of, AcceptFn&& accept) {
    while (static_cast<int>(pending.size()) < batch &&
           static_cast<int>(tree.size()) - 1 < max_nodes && attempts < max_attempts) {
      ++attempts;
      const Vec3d p = sample();
      if (!sample_box.contains(p)) continue;
      if (const auto n = extend(tree, p, edge_length_m, checker, motion, yaw_of, accept))
        pending.push_back(*n);
    }
  }

  /// Extends `tree` towards the states of a remembered branch, in order and with their yaws,
  /// into `pending`, and forgets the branch.
  void seed(Tree& tree, std::vector<State4>& memory, std::vector<int32_t>& pending,
            double edge_length_m, const MotionLimits& motion) {
    for (const State4& s : memory) {
      const double yaw = s.yaw_rad;
      if (const auto n = extend(
              tree, s.position, edge_length_m, checker, motion,
              [yaw](const TreeNode&, const Vec3d&, double) { return yaw; }, any_motion))
        pending.push_back(*n);
    }
    memory.clear();
  }

  enum class GainKind { kExploration, kSaliency };
  /// The gains of the `pending` nodes into their `gain`, in one batched (parallel) call.
  /// A saliency gain is that of the edge from the parent (edge_views()).
  void evaluate(Tree& tree, const std::vector<int32_t>& pending, GainKind kind,
                const MotionLimits& motion, double sample_period_s) {
    prepare(tree, pending, kind, motion, sample_period_s);
    compute(kind);
    store(tree, pending);
  }
  /// evaluate() in three steps, so that compute() can run beside the tree's growth: it reads
  /// and writes only `views` and `values`.
  void prepare(const Tree& tree, const std::vector<int32_t>& pending, GainKind kind,
               const MotionLimits& motion, double sample_period_s) {
    views.clear();
    counts.clear();
    for (const int32_t i : pending) {
      const TreeNode& n = tree[static_cast<std::size_t>(i)];
      if (kind == GainKind::kExploration) {
        views.push_back(n.state);
        counts.push_back(1);
      } else {
        counts.push_back(edge_views(tree[static_cast<std::size_t>(n.parent)].state, n.state, motion,
                                    sample_period_s, views));
      }
    }
    values.assign(views.size(), 0.0);
  }
  void compute(GainKind kind) {
    if (kind == GainKind::kExploration)
      gains.exploration_gains(views, values);
    else
      gains.saliency_gains(views, values);
  }
  void store(Tree& tree, const std::vector<int32_t>& pending) {
    sum_groups(counts, values, sums);
    for (std::size_t j = 0; j < pending.size(); ++j)
      tree[static_cast<std::size_t>(pending[j])].gain = sums[j];
  }

  /// sums[j] = the sum of the counts[j] consecutive values of group j, groups in order.
  static void sum_groups(const std::vector<int>& counts, const std::vector<double>& values,
                         std::vector<double>& sums) {
    sums.assign(counts.size(), 0.0);
    std::size_t v = 0;
    for (std::size_t j = 0; j < counts.size(); ++j)
      for (int k = 0; k < counts[j]; ++k)
        sums[j] += values[v++];
  }

  /// Appends the views at which eq. (11) is evaluated for the edge a → b and returns their
  /// number: b alone (sample_period_s = 0), or the states every sample_period_s of travel
  /// with b last.
  static int edge_views(const State4& a, const State4& b, const MotionLimits& motion,
                        double sample_period_s, std::vector<State4>& views) {
    int k = 1;
    if (sample_period_s > 0.0)
      k = std::max(
          1, static_cast<int>(std::ceil(travel_time_s(a, b, motion) / sample_period_s - 1e-9)));
    for (int i = 1; i <= k; ++i)
      views.push_back(i == k ? b : interpolate(a, b, static_cast<double>(i) / k));
    return k;
  }

  /// Eq. (11) of the single edge a → b (see edge_views()).
  double edge_saliency_gain(const State4& a, const State4& b, const MotionLimits& motion,
                            double sample_period_s) {
    views.clear();
    edge_views(a, b, motion, sample_period_s, views);
    values.assign(views.size(), 0.0);
    gains.saliency_gains(views, values);
    double g = 0.0;
    for (const double x : values)
      g += x;
    return g;
  }
  std::vector<int> counts;   // scratch: views per pending node
  std::vector<double> sums;  // scratch: gain per pending node

  /// The yaw of a new vertex at `pos` reached from `parent`, as an offset from `center` in
  /// [-half, half): of k offsets stratified over that interval with one random phase, the
  /// one whose edge from `parent` has the largest eq. (11) (edge_views()). With k = 1 it is
  /// one uniform offset and no gain is evaluated; when no candidate sees a salient voxel, a
  /// random one of them.
  ///
  /// Ties are the rule, not the exception: eq. (11) depends on the yaw only through which
  /// voxels are in the frustum, so neighbouring candidates that see the same voxels score the
  /// same. Of the longest run of adjacent best candidates (`circular`: the run may wrap
  /// around, as on the full circle) the middle one is taken, a random one of the two middle
  /// ones for an even run, so that the salient voxels end up in the middle of the view and
  /// not at one edge of it.
  double best_yaw_offset(const State4& parent, const Vec3d& pos, double center, double half, int k,
                         bool circular, const MotionLimits& motion, double sample_period_s) {
    const double u = rng.uniform();
    auto offset = [&](int i) { return -half + (2.0 * half) * ((i + u) / k); };
    if (k <= 1) return offset(0);
    cand_views.clear();
    cand_counts.clear();
    for (int i = 0; i < k; ++i)
      cand_counts.push_back(edge_views(parent, {pos, wrap_angle(center + offset(i))}, motion,
                                       sample_period_s, cand_views));
    cand_values.assign(cand_views.size(), 0.0);
    gains.saliency_gains(cand_views, cand_values);
    sum_groups(cand_counts, cand_values, cand_gains);
    const double best_g = *std::max_element(cand_gains.begin(), cand_gains.end());
    if (!(best_g > 0.0)) return offset(std::min(k - 1, static_cast<int>(rng.uniform() * k)));
    // Indices run over [0, 2k) below: the scan of a circle starts anywhere in [0, k).
    auto is_best = [&](int i) { return cand_gains[static_cast<std::size_t>(i % k)] >= best_g; };
    // Scan from a candidate that is not best (on a circle), so that no run is cut in two.
    int first = 0;
    if (circular)
      while (first < k && is_best(first))
        ++first;
    if (first == k) first = 0;  // every candidate is best: one run, the whole circle
    int run_start = -1, run_len = 0;
    for (int i = first; i < first + k;) {
      if (!is_best(i)) {
        ++i;
        continue;
      }
      int j = i;
      while (j < first + k && is_best(j))
        ++j;
      if (j - i > run_len) {
        run_start = i;
        run_len = j - i;
      }
      i = j;
    }
    int mid = run_start + (run_len - 1) / 2;
    if (run_len % 2 == 0 && rng.uniform() < 0.5) ++mid;
    return offset(mid % k);
  }
  std::vector<State4> cand_views;  // scratch of best_yaw_offset()
  std::vector<double> cand_values;
  std::vector<int> cand_counts;
  std::vector<double> cand_gains;
};

PlanResult Planner::plan(const VoxelGrid& grid, const GainSource& gains, const State4& state,
                         double mission_time_s, Deadline deadline) noexcept {
  const auto t0 = SteadyClock::now();
  PlanResult out;
  out.phase = phase_;
  try {
    if (!state.position.allFinite() || !std::isfinite(state.yaw_rad) ||
        !std::isfinite(mission_time_s)) {
      out.status = PlanStatus::kInvalidInput;
      out.message = "state or mission time is not finite";
      return out;
    }
    if (!grid.bounds().contains(state.position)) {
      out.status = PlanStatus::kInvalidInput;
      out.message = "the robot is outside the exploration bounds";
      return out;
    }
    const double t_r = config_.endurance_s - mission_time_s;
    if (t_r <= 0.0) {
      out.status = PlanStatus::kMissionOver;
      out.message = "endurance spent";
      out.endurance_limited = true;
      return out;
    }
    Iteration it{grid,
                 gains,
                 {state.position, wrap_angle(state.yaw_rad)},
                 t_r,
                 deadline,
                 CollisionChecker(grid, config_.collision, state.position),
                 Rng(mix_seed(config_.seed, iteration_)),
                 shrink(grid.bounds(), 0.5 * config_.collision.box_size_m),
                 false,
                 false,
                 {},
                 {},
                 {},
                 {},
                 {},
                 {},
                 {},
                 {}};
    ++iteration_;
    budget_.record(mission_time_s, grid.explored_fraction());

    if (phase_ == PlanPhase::kExploration) {
      plan_exploration(it, out);
      // Exploration is over when no gain is left, or (VSEP) when ε reaches the threshold or
      // what is left cannot be reached within the remaining endurance: the rest of it then
      // goes to re-observing salient voxels instead of hovering.
      const bool done =
          out.status == PlanStatus::kExplorationDone ||
          (config_.mode == PlannerMode::kVsep &&
           (it.gain_out_of_reach ||
            grid.explored_fraction() >= config_.saliency_driven.start_explored_fraction));
      if (done && config_.mode == PlannerMode::kVsep) {
        phase_ = PlanPhase::kSaliencyDriven;
        out.path.clear();
      } else if (config_.mode == PlannerMode::kVsep && out.has_path()) {
        const auto ts = SteadyClock::now();
        plan_saliency_layer(it, out);
        out.timings.saliency_ms = ms_since(ts);
      }
    }
    if (phase_ == PlanPhase::kSaliencyDriven) {
      const auto ts = SteadyClock::now();
      plan_saliency_driven(it, out);
      out.timings.saliency_ms = ms_since(ts);
    }
    out.phase = phase_;
    if (it.deadline_hit && out.has_path()) out.status = PlanStatus::kDeadlineBestSoFar;
  } catch (const std::exception& e) {
    out = PlanResult{};
    out.status = PlanStatus::kInternalError;
    out.message = e.what();
  } catch (...) {
    out = PlanResult{};
    out.status = PlanStatus::kInternalError;
    out.message = "unknown exception";
  }
  out.timings.total_ms = ms_since(t0);
  return out;
}

// --- first layer: exploration (NBVP) -----------------------------------------------------

void Planner::plan_exploration(Iteration& it, PlanResult& out) {
  const auto t0 = SteadyClock::now();
  const ExplorationLayerConfig& c = config_.exploration;
  Tree& tree = out.exploration_tree;
  tree.reset(it.root);
  auto in_V_E = [&] { return it.sample_V_E(); };
  const double r3 = std::pow(it.grid.resolution(), 3);
  const double min_gain = c.min_gain_voxels * r3;
  const int max_attempts = 50 * c.n_max;
  int attempts = 0;
  int32_t best = -1;
  double best_score = 0.0;
  double best_view_gain = 0.0;  // the largest undiscounted gain of an admissible node

  auto uniform_yaw = [&](const TreeNode&, const Vec3d&, double) {
    return it.rng.uniform(-kPi, kPi);
  };
  std::vector<int32_t> pending;

  // NBVP's re-use: the remainder of the previous best branch seeds the tree (its yaws kept).
  it.seed(tree, branch_memory_, pending, c.edge_length_m, config_.motion);

  for (;;) {
    // Uniform in V^E (NBVP's sampling, see Iteration::sample_V_E()).
    it.grow(tree, pending, c.batch, c.n_max, attempts, max_attempts, in_V_E, c.edge_length_m,
            config_.motion, uniform_yaw, Iteration::any_motion);
    if (pending.empty()) break;
    it.evaluate(tree, pending, Iteration::GainKind::kExploration, config_.motion, 0.0);
    for (std::size_t j = 0; j < pending.size(); ++j) {
      TreeNode& n = tree[static_cast<std::size_t>(pending[j])];
      // Branch gain with NBVP's discount on the path length from the root.
      n.score = tree[static_cast<std::size_t>(n.parent)].score +
                n.gain * std::exp(-c.lambda * n.length_m);
      if (n.time_s > it.t_r) continue;  // only branches that fit the endurance
      best_view_gain = std::max(best_view_gain, n.gain);
      if (n.score > best_score) {
        best_score = n.score;
        best = pending[j];
      }
    }
    pending.clear();
    // A gain is "found" when some node sees at least min_gain_voxels of unmapped volume
    // itself: the threshold is on the undiscounted gain, so far-away unexplored regions,
    // whose branch scores the e^(-λc) discount makes small, still count.
    const int nodes = static_cast<int>(tree.size()) - 1;
    if ((nodes >= c.n_min && best_view_gain >= min_gain) || nodes >= c.n_max ||
        attempts >= max_attempts)
      break;
    if (it.out_of_time()) break;
  }
  out.timings.exploration_ms = ms_since(t0);
  out.exploration_gain = best_score;
  out.best_exploration_node = best;

  if (best < 0) {
    const bool any_gain = std::any_of(tree.nodes().begin() + 1, tree.nodes().end(),
                                      [](const TreeNode& n) { return n.score > 0.0; });
    if (tree.size() <= 1) {
      out.status = it.deadline_hit ? PlanStatus::kDeadlineBestSoFar : PlanStatus::kNoAdmissiblePath;
      out.message = "no collision-free motion from the current state";
    } else if (any_gain) {
      out.status = PlanStatus::kNoAdmissiblePath;
      out.message = "no branch with gain fits the remaining endurance";
      it.gain_out_of_reach = true;
    } else {
      out.status = it.deadline_hit ? PlanStatus::kDeadlineBestSoFar : PlanStatus::kExplorationDone;
      out.message = "no positive exploration gain";
    }
    return;
  }
  if (best_view_gain < min_gain && !it.deadline_hit) {
    out.status = PlanStatus::kExplorationDone;
    out.message = "no node sees min_gain_voxels of unmapped volume";
    return;
  }
  // ExtractBestPathSegment: the first edge of the best branch; keep the rest as a seed.
  const std::vector<int32_t> branch = tree.path_to(best);
  for (std::size_t j = 2; j < branch.size(); ++j)
    branch_memory_.push_back(tree[static_cast<std::size_t>(branch[j])].state);
  out.path = {it.root, tree[static_cast<std::size_t>(branch[1])].state};
  out.t_E_s = travel_time_s(out.path[0], out.path[1], config_.motion);
  out.status = PlanStatus::kPathFound;
}

// --- second layer: saliency-aware path to ξ_RH -------------------------------------------

void Planner::plan_saliency_layer(Iteration& it, PlanResult& out) {
  const SaliencyLayerConfig& c = config_.saliency;
  const State4 xi_0 = it.root;
  const State4 xi_RH = out.path.back();
  const double straight_len = (xi_RH.position - xi_0.position).norm();
  out.t_E_s = travel_time_s(xi_0, xi_RH, config_.motion);
  out.zeta = c.budget.mode == TimeBudgetConfig::Mode::kAdaptive
                 ? budget_.zeta(it.t_r, it.grid.explored_fraction())
                 : 0.0;
  out.t_S_max_s = budget_.max_time_s(out.t_E_s, it.t_r, it.grid.explored_fraction());
  const double d_S_max = std::max(straight_len, config_.motion.v_t_m_s * out.t_S_max_s);

  // The straight edge σ_RH^E is always a candidate.
  const double period = c.gain_sample_period_s;
  const double gain_RH = it.edge_saliency_gain(xi_0, xi_RH, config_.motion, period);
  out.straight_saliency_gain = gain_RH;
  out.saliency_gain = gain_RH;
  out.admissible_branches = 1;
  if (!it.gains.any_salient() || d_S_max <= straight_len + 1e-9) return;

  Tree& tree = out.saliency_tree;
  tree.reset(xi_0);
  const ProlateSpheroid V_S(xi_0.position, xi_RH.position, d_S_max);
  const double l_S = std::max(straight_len, c.min_edge_length_m);  // ℓ_S = ℓ'_E
  const MotionLimits& m = config_.motion;
  // The yaw of a new vertex: within the turn the yaw rate allows over the edge, the best of
  // c.yaw_candidates stratified yaws by the edge's eq. (11) (one random yaw when 1).
  auto bounded_yaw = [&](const TreeNode& parent, const Vec3d& pos, double step) {
    const double max_turn = std::min(kPi, m.yaw_rate_max_rad_s * step / m.v_t_m_s);
    return wrap_angle(parent.state.yaw_rad +
                      it.best_yaw_offset(parent.state, pos, parent.state.yaw_rad, max_turn,
                                         c.yaw_candidates, false, m, period));
  };
  // A node from which ξ_RH cannot be reached within the length budget is useless.
  auto within_budget = [&](const TreeNode& parent, const Vec3d& pos, double step) {
    return parent.length_m + step + (xi_RH.position - pos).norm() <= d_S_max;
  };

  std::vector<int32_t> best_branch;  // empty: the straight edge
  double best_score = gain_RH;
  bool reached = false;
  int attempts = 0;
  const int max_attempts = 50 * c.n_hard_max;
  auto grow = [&](std::vector<int32_t>& into) {
    it.grow(
        tree, into, c.batch, c.n_hard_max, attempts, max_attempts,
        [&] { return V_S.sample(it.rng); }, l_S, m, bounded_yaw, within_budget);
  };
  // The tree grows from positions and random draws only (with one yaw candidate no gain is
  // evaluated while it grows), so the next batch grows while this batch's gains are computed
  // beside it (the gains are read only when the batches are scored, in order, as before):
  // the same tree and scores as one batch after the other, for any number of threads. The
  // deadline is checked where it was, after a batch is scored; a batch grown beside it is then
  // taken back.
  const bool overlap = c.yaw_candidates <= 1;
  auto in_local_set = [&](const TreeNode& n) {  // S_ξRH
    return (n.state.position - xi_RH.position).norm() <= c.local_set_radius_m;
  };
  std::vector<int32_t> pending, next;
  grow(pending);
  while (!pending.empty()) {
    // Whether another batch follows: the stopping rule needs positions only.
    for (const int32_t i : pending)
      reached = reached || in_local_set(tree[static_cast<std::size_t>(i)]);
    const int nodes = static_cast<int>(tree.size()) - 1;
    const bool last_batch =
        (nodes >= c.n_max && reached) || nodes >= c.n_hard_max || attempts >= max_attempts;
    const std::size_t grown = tree.size();  // the nodes before the next batch
    it.prepare(tree, pending, Iteration::GainKind::kSaliency, m, period);
    if (overlap && !last_batch) {
      tbb::task_group beside;
      beside.run([&] { it.compute(Iteration::GainKind::kSaliency); });
      try {
        grow(next);
      } catch (...) {
        beside.wait();
        throw;
      }
      beside.wait();
    } else {
      it.compute(Iteration::GainKind::kSaliency);
    }
    it.store(tree, pending);
    for (std::size_t j = 0; j < pending.size(); ++j) {
      TreeNode& n = tree[static_cast<std::size_t>(pending[j])];
      n.score =
          tree[static_cast<std::size_t>(n.parent)].score + n.gain;  // eq. (11): sum over vertices
      if (!in_local_set(n)) continue;
      // Admissible: the extra connection to exactly ξ_RH is free and the whole branch fits.
      const double total = n.length_m + (xi_RH.position - n.state.position).norm();
      if (total > d_S_max + 1e-9 || !it.checker.segment_free(n.state.position, xi_RH.position))
        continue;
      ++out.admissible_branches;
      // The last connection ends at ξ_RH: at the vertices that adds ξ_RH's own gain.
      const double last = period > 0.0 ? it.edge_saliency_gain(n.state, xi_RH, m, period) : gain_RH;
      const double score = n.score + last;
      if (score > best_score) {
        best_score = score;
        best_branch = tree.path_to(pending[j]);
      }
    }
    if (last_batch || it.out_of_time()) {
      tree.truncate(grown);  // no batch after the deadline: what the sequential loop grew
      break;
    }
    if (!overlap) grow(next);
    pending.swap(next);
    next.clear();
  }
  out.saliency_gain = best_score;
  if (best_branch.empty()) return;  // the straight edge stays
  out.path.clear();
  for (const int32_t i : best_branch)
    out.path.push_back(tree[static_cast<std::size_t>(i)].state);
  out.path.push_back(xi_RH);
}

// --- after exploration: the saliency-driven phase ------------------------------------------

void Planner::plan_saliency_driven(Iteration& it, PlanResult& out) {
  const SaliencyDrivenConfig& c = config_.saliency_driven;
  out.path.clear();
  if (!it.gains.any_salient()) {
    out.status = PlanStatus::kMissionOver;
    out.message = "no salient voxel left";
    return;
  }
  Tree& tree = out.saliency_tree;
  tree.reset(it.root);
  auto in_V_E = [&] { return it.sample_V_E(); };
  // Yaw: the best of c.yaw_candidates stratified over the circle (one random yaw when 1).
  // (k = 1 returns the offset unwrapped, in [-π, π), as the uniform yaw always was; k > 1
  // stores the wrapped yaw its gain was evaluated at.) With gain_sample_period_s > 0 a larger
  // turn on a short edge takes longer and so has more sampled views.
  auto sd_yaw = [&](const TreeNode& parent, const Vec3d& pos, double) {
    const double off = it.best_yaw_offset(parent.state, pos, 0.0, kPi, c.yaw_candidates, true,
                                          config_.motion, config_.saliency.gain_sample_period_s);
    return c.yaw_candidates > 1 ? wrap_angle(off) : off;
  };
  int32_t best = -1;
  double best_score = 0.0;
  int seen_beyond_t_r = 0;  // nodes that see a salient voxel but do not fit the endurance
  int attempts = 0;
  const int max_attempts = 50 * c.n_max;
  std::vector<int32_t> pending;
  // As in the first layer: the remainder of the previous best branch seeds the tree, so the
  // robot keeps heading for the views it chose unless the new tree finds better ones.
  it.seed(tree, saliency_branch_memory_, pending, c.edge_length_m, config_.motion);
  for (;;) {
    it.grow(tree, pending, c.batch, c.n_max, attempts, max_attempts, in_V_E, c.edge_length_m,
            config_.motion, sd_yaw, Iteration::any_motion);
    if (pending.empty()) break;
    it.evaluate(tree, pending, Iteration::GainKind::kSaliency, config_.motion,
                config_.saliency.gain_sample_period_s);
    for (std::size_t j = 0; j < pending.size(); ++j) {
      TreeNode& n = tree[static_cast<std::size_t>(pending[j])];
      n.score =
          tree[static_cast<std::size_t>(n.parent)].score + n.gain;  // eq. (11) over the branch
      if (n.gain > 0.0 && n.time_s > it.t_r) ++seen_beyond_t_r;
      if (n.time_s <= it.t_r && n.score > best_score) {
        best_score = n.score;
        best = pending[j];
      }
    }
    pending.clear();
    if (static_cast<int>(tree.size()) - 1 >= c.n_max || attempts >= max_attempts ||
        it.out_of_time())
      break;
  }
  out.saliency_gain = best_score;
  if (best < 0) {
    // Salient voxels remain but no admissible node sees one: hovering would wait forever, so
    // explore what is left (the phase may have started at ε ≥ start_explored_fraction with
    // gain remaining); when nothing is left to explore either, the phase is complete.
    plan_exploration(it, out);
    if (out.has_path()) {
      out.message = "no salient voxel visible from any admissible node; exploring instead";
      return;
    }
    out.path.clear();
    if (tree.size() <= 1 || it.deadline_hit) {  // nothing decided: not the end of the mission
      out.status = it.deadline_hit ? PlanStatus::kDeadlineBestSoFar : PlanStatus::kNoAdmissiblePath;
      out.message = it.deadline_hit ? "the deadline stopped the saliency-driven tree"
                                    : "no collision-free motion from the current state";
      return;
    }
    out.status = PlanStatus::kMissionOver;
    // No node within the endurance left sees a salient voxel (best < 0 means every such node
    // scores 0), and nothing within it is left to explore.
    out.endurance_limited = seen_beyond_t_r > 0 || it.gain_out_of_reach;
    if (seen_beyond_t_r > 0)
      out.message = std::to_string(seen_beyond_t_r) +
                    " nodes see a salient voxel, all beyond the endurance left (" +
                    std::to_string(it.t_r) + " s)";
    else if (it.gain_out_of_reach)
      out.message =
          "no node sees a salient voxel, and the unexplored space left is beyond the "
          "endurance left";
    else
      out.message = "no remaining salient voxel is visible from any node of the tree";
    return;
  }
  const std::vector<int32_t> branch = tree.path_to(best);
  for (std::size_t j = 2; j < branch.size(); ++j)
    saliency_branch_memory_.push_back(tree[static_cast<std::size_t>(branch[j])].state);
  out.path = {it.root, tree[static_cast<std::size_t>(branch[1])].state};
  out.status = PlanStatus::kPathFound;
}

}  // namespace vsep
