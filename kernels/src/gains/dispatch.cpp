// The gain evaluator's public calls (gains.hpp): validation, single calls, and the batches'
// TBB dispatch across viewpoints. The kernels themselves are in ray_march.cpp (alternative),
// shadow_scan.cpp (default exploration kernel) and saliency_walk.cpp.

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>

#include "evaluator_impl.hpp"
#include "vsep/kernels/gains.hpp"

namespace vsep {
namespace {

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("GainConfig." + what);
}

bool finite_positive(double v) {
  return std::isfinite(v) && v > 0.0;
}

}  // namespace

void validate(const GainConfig& c) {
  validate(c.camera, "GainConfig.camera");
  if (!finite_positive(c.resolution_m)) fail("resolution_m must be finite and > 0");
  if (c.resolution_m >= 0.5 * c.camera.max_range_m)
    fail("resolution_m must be < camera.max_range_m / 2");
  if (c.camera.max_range_m / c.resolution_m > kMaxRangeInVoxels)
    fail(
        "camera.max_range_m / resolution_m must be <= 256 (the per-thread visited cube holds "
        "(2 d/r + 5)^3 stamps)");
  const ExplorationWeights& w = c.weights;
  if (!std::isfinite(w.unmapped) || !std::isfinite(w.occupied) || !std::isfinite(w.free))
    fail("weights must be finite");
  if (!std::isfinite(c.tau) || c.tau < 0.0) fail("tau must be finite and >= 0");
  if (!finite_positive(c.fx)) fail("fx must be finite and > 0");
  if (!finite_positive(c.fy)) fail("fy must be finite and > 0");
}

uint32_t GainEvaluator::Impl::weighted_classes() const {
  const ExplorationWeights& w = config.weights;
  return (w.unmapped != 0.0 ? 1u << kUnknown : 0u) | (w.free != 0.0 ? 1u << kFree : 0u) |
         (w.occupied != 0.0 ? 1u << kOccupied : 0u);
}

GainEvaluator::GainEvaluator(const GainConfig& config) {
  validate(config);
  impl_ = std::make_unique<Impl>(config);
}

GainEvaluator::~GainEvaluator() = default;
GainEvaluator::GainEvaluator(GainEvaluator&&) noexcept = default;
GainEvaluator& GainEvaluator::operator=(GainEvaluator&&) noexcept = default;

const GainConfig& GainEvaluator::config() const {
  return impl_->config;
}
const RaySet& GainEvaluator::rays() const {
  return impl_->rays;
}

void GainEvaluatorTestAccess::check_every_count(GainEvaluator& evaluator, bool on) {
  evaluator.impl_->check_every_count = on;
}

ExplorationCounts GainEvaluator::exploration_counts(const VoxelGrid& grid, const State4& xi) const {
  impl_->check(grid);
  AccessorClasses classes(grid);
  GainScratch& s = impl_->scratch.local();
  if (impl_->config.exploration_kernel == ExplorationKernel::kRays)
    return impl_->exploration(grid, classes, xi, s);
  s.occupied.build(grid);
  return impl_->exploration_scan(grid, classes, s.occupied, xi, s, 7u);
}

double GainEvaluator::exploration_gain(const VoxelGrid& grid, const State4& xi) const {
  return exploration_volume(exploration_counts(grid, xi), impl_->config.weights,
                            impl_->config.resolution_m);
}

double GainEvaluator::saliency_gain(const VoxelGrid& grid, const State4& xi) const {
  impl_->check(grid);
  GainScratch& s = impl_->scratch.local();
  collect_salient(grid, s.salient);
  AccessorClasses classes(grid);
  return impl_->saliency(grid, classes, xi, s.salient, s);
}

namespace {

void check_sizes(std::span<const State4> xi, std::span<double> out) {
  if (xi.size() != out.size())
    throw std::invalid_argument("GainEvaluator: " + std::to_string(xi.size()) + " viewpoints but " +
                                std::to_string(out.size()) + " outputs");
}

}  // namespace

void GainEvaluator::exploration_gains(const VoxelGrid& grid, std::span<const State4> xi,
                                      std::span<double> out) const {
  impl_->check(grid);
  check_sizes(xi, out);
  exploration_gains(PreparedGrid(grid), xi, out);
}

void GainEvaluator::saliency_gains(const VoxelGrid& grid, std::span<const State4> xi,
                                   std::span<double> out) const {
  impl_->check(grid);
  check_sizes(xi, out);
  saliency_gains(PreparedGrid(grid), xi, out);
}

void GainEvaluator::exploration_gains(const PreparedGrid& prepared, std::span<const State4> xi,
                                      std::span<double> out) const {
  const VoxelGrid& grid = prepared.grid();
  impl_->check(grid);
  check_sizes(xi, out);
  const Impl& impl = *impl_;
  const DenseClasses& dense = prepared.data_->classes;
  const OccupiedIndex& occupied = prepared.data_->occupied;
  const bool rays = impl.config.exploration_kernel == ExplorationKernel::kRays;
  const uint32_t mask = impl.weighted_classes();  // a class of weight 0 adds nothing
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, xi.size()),
      [&](const tbb::blocked_range<std::size_t>& range) {
        GainScratch& s = impl.scratch.local();
        AccessorClasses hashed(grid);
        for (std::size_t i = range.begin(); i < range.end(); ++i) {
          ExplorationCounts n;
          if (rays)
            n = dense.dense ? impl.exploration(grid, dense, xi[i], s)
                            : impl.exploration(grid, hashed, xi[i], s);
          else
            n = dense.dense ? impl.exploration_scan(grid, dense, occupied, xi[i], s, mask)
                            : impl.exploration_scan(grid, hashed, occupied, xi[i], s, mask);
          out[i] = exploration_volume(n, impl.config.weights, impl.config.resolution_m);
        }
      });
}

void GainEvaluator::saliency_gains(const PreparedGrid& prepared, std::span<const State4> xi,
                                   std::span<double> out) const {
  const VoxelGrid& grid = prepared.grid();
  impl_->check(grid);
  check_sizes(xi, out);
  const Impl& impl = *impl_;
  const DenseClasses& dense = prepared.data_->classes;
  const SalientIndex& salient = prepared.data_->salient;  // shared read-only by the threads
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, xi.size()),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      GainScratch& s = impl.scratch.local();
                      AccessorClasses hashed(grid);
                      for (std::size_t i = range.begin(); i < range.end(); ++i)
                        out[i] = dense.dense ? impl.saliency(grid, dense, xi[i], salient, s)
                                             : impl.saliency(grid, hashed, xi[i], salient, s);
                    });
}

}  // namespace vsep
