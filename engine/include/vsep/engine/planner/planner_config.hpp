#pragma once
// Planner parameters, grouped by layer. Defaults are the paper's Table I where it gives a
// value and DESIGN.md's decisions otherwise.

#include <cstdint>

#include "vsep/engine/motion.hpp"
#include "vsep/engine/planner/collision.hpp"
#include "vsep/engine/planner/time_budget.hpp"

namespace vsep {

enum class PlannerMode { kVsep, kNbvp };

/// First layer: the exploration tree T^E (NBVP).
struct ExplorationLayerConfig {
  int n_min = 15;              // N_min^E: nodes grown before a positive gain may stop the tree
  int n_max = 150;             // N_TOT^E
  double edge_length_m = 2.0;  // ℓ_E
  double lambda = 0.5;         // λ, the e^(−λ c) discount
  /// Exploration is done when no admissible node of a full tree sees this many voxels of
  /// unmapped volume (× r³) itself (the undiscounted viewpoint gain; NBVP's zero-gain test).
  double min_gain_voxels = 1.0;
  int batch = 16;  // nodes grown between parallel gain evaluations
  /// ξ_RH's yaw: the best by exploration gain of this many yaws evenly spaced on the circle
  /// from the sampled one (ties keep the earlier, so 1 is the sampled yaw, the paper); the
  /// released implementation uses 8. [1, 360]. Both planners: it is the first layer.
  int goal_yaw_candidates = 1;
};

/// Second layer: the saliency-aware tree T^S inside V^S (Algorithm 1, lines 18–36).
struct SaliencyLayerConfig {
  int n_max = 500;                  // N_max^S
  int n_hard_max = 1000;            // cap when no vertex has reached the local set by N_max^S
  double local_set_radius_m = 0.4;  // the ball S_ξRH
  double min_edge_length_m = 0.4;   // ℓ_S = max(ℓ'_E, this)
  int batch = 32;
  TimeBudgetConfig budget;
  /// Where eq. (11) is evaluated along a path, here and in the saliency-driven phase.
  /// 0 (the paper): at the vertices. > 0: at the states the robot passes through every
  /// `gain_sample_period_s` seconds of travel (0, or >= 0.05 s) along each edge (the
  /// edge's end included), so
  /// that a path scores what the camera sees while flying it rather than at its vertices.
  double gain_sample_period_s = 0.0;
  /// The yaw of a new vertex, within the turn ψ̇_max allows over its edge: 1 (the default),
  /// one uniform sample; k > 1, the best by eq. (11) of its edge of k yaws stratified over
  /// that range, the middle of the best on ties (the released implementation's second layer
  /// also optimises headings: it scores several sampled sets of them per branch).
  int yaw_candidates = 1;
};

/// Post-exploration saliency-driven phase: one tree T^SD in V^E scored by saliency gain.
struct SaliencyDrivenConfig {
  /// Enter the phase at this ε even if gain remains. Close to 1 so that VSEP explores as
  /// much of the volume as NBVP does (the evaluation asks ≥ 95 % of the reachable volume).
  double start_explored_fraction = 0.97;
  int n_max = 150;
  double edge_length_m = 2.0;
  int batch = 16;
  /// The yaw of a new vertex: 1, uniform on the circle; k > 1, the best by eq. (11) of its
  /// edge of k yaws stratified over the circle (as SaliencyLayerConfig::yaw_candidates).
  int yaw_candidates = 1;
};

/// Headings along the chosen path (gaze.hpp): VSEP's paths, in both phases; never NBVP's.
/// Off: the yaw is interpolated between the path's vertices (the paper; off here, on in
/// EngineConfig's defaults, vsep's default algorithm).
struct GazeConfig {
  bool enabled = false;
  double period_s = 1.0;     // time between heading decisions along the path, [0.05, 60] s
  int steps_per_period = 2;  // yaw bins the heading may move per stage (sets their width)
  /// The schedule's Σ G_E over its stages may not fall below this share of the path's own
  /// headings' (gaze.hpp), [0, 1]; 0 turns the floor off. 1: gaze must not cost exploration.
  double min_exploration_ratio = 1.0;
};

/// Throws std::invalid_argument naming the field.
void validate(const GazeConfig& c);

struct PlannerConfig {
  PlannerMode mode = PlannerMode::kVsep;
  uint64_t seed = 1;
  double endurance_s = 300.0;  // mission time
  ExplorationLayerConfig exploration;
  SaliencyLayerConfig saliency;
  SaliencyDrivenConfig saliency_driven;
  GazeConfig gaze;
  CollisionConfig collision;
  MotionLimits motion;
};

/// Throws std::invalid_argument naming the offending field.
void validate(const PlannerConfig& c);

}  // namespace vsep
