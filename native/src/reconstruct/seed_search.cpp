#include "infermod/reconstruct/seed_search.h"

#include <algorithm>

#include "infermod/base/random.h"
#include "infermod/reconstruct/reconstruct_options.h"
#include "infermod/reconstruct/reconstruct_result.h"

namespace infermod {

HypothesisOptions hypothesis_options(const ReconstructOptions& options) {
  const SearchStageOptions& s = options.search;
  HypothesisOptions h;
  h.alpha_degrees = options.templates.analysis.alpha_degrees;
  h.ring = s.ring;
  h.min_points = s.min_points;
  h.min_point_fraction = s.min_point_fraction;
  h.roots_per_seed = s.roots_per_seed;
  h.search_alignments = s.search_alignments;
  h.spin_ratio = s.spin_ratio;
  h.spin_steps = s.spin_steps;
  h.support_distance_fraction = s.support_distance_fraction;
  h.min_support_distance = s.min_support_distance;
  h.coarse_support_samples = s.coarse_support_samples;
  h.min_support = s.min_support;
  h.scales = s.scales;
  return h;
}

SeedSearch::SeedSearch(std::vector<Tolerances> start, const SearchStageOptions& options, std::uint64_t seed, std::size_t models)
    : start_(std::move(start)), o_(options), seed_(seed), failed_starts_(models), failed_poses_(models) {}

std::vector<Tolerances> SeedSearch::current() const {
  std::vector<Tolerances> t = start_;
  for (auto& x : t) x.root *= factor_, x.ring *= factor_;
  return t;
}

bool SeedSearch::should_step(const SeedOctree& octree) const {
  return static_cast<double>(octree.tried_active_count()) > o_.tried_fraction * static_cast<double>(octree.active_count());
}

void SeedSearch::step(SeedOctree& octree, ReconstructStats& stats) {
  factor_ *= 1.0 - o_.tolerance_step;
  ++stats.tolerance_steps;
  stats.final_tolerance_factor = factor_;
  octree.reset_tried();
  round_.clear();
  round_pos_ = 0;
  pending_.clear();
  ++idle_;
  exhausted_ = factor_ < o_.tolerance_floor || (o_.idle_steps > 0 && idle_ >= o_.idle_steps);
}

const char* SeedSearch::end_reason() const {
  if (!exhausted_) return "";
  return factor_ < o_.tolerance_floor ? "tolerance floor reached" : "a tolerance step found nothing";
}

bool SeedSearch::next_seeds(SeedOctree& octree, Indices& seeds) {
  if (round_pos_ >= round_.size()) {
    round_ = octree.next_round(derive_seed(seed_, round_counter_++));
    round_pos_ = 0;
    if (round_.empty()) return false;
  }
  const std::size_t end = std::min(round_.size(), round_pos_ + static_cast<std::size_t>(o_.seeds_per_batch));
  seeds.clear();
  for (std::size_t k = round_pos_; k < end; ++k)
    if (octree.is_active(round_[k])) seeds.push_back(round_[k]);
  round_pos_ = end;
  return true;
}

void SeedSearch::queue(std::vector<std::vector<Hypothesis>> found, ReconstructStats& stats) {
  for (auto& f : found)
    for (auto& h : f) pending_.push_back(std::move(h)), ++stats.hypotheses;
}

std::vector<Hypothesis> SeedSearch::next_pending(const SeedOctree& octree, const std::vector<TemplateModel>& models,
                                                 ReconstructStats& stats) {
  std::vector<Hypothesis> batch;
  while (!pending_.empty() && static_cast<std::int32_t>(batch.size()) < o_.seeds_per_batch) {
    const Hypothesis& h = pending_.front();
    if (!octree.is_active(h.seed)) {
    } else if (repeats_failure(h, models)) {
      ++stats.repeats;
    } else {
      batch.push_back(h);
    }
    pending_.pop_front();
  }
  return batch;
}

void SeedSearch::failed(const Hypothesis& h) {
  if (o_.repeat_distance_fraction > 0.0) failed_starts_[static_cast<std::size_t>(h.model)].push_back(h);
}

void SeedSearch::failed_from(const Hypothesis& h, const Similarity& start) {
  if (o_.repeat_distance_fraction > 0.0) failed_poses_[static_cast<std::size_t>(h.model)].push_back(start);
}

void SeedSearch::cloud_changed() {
  idle_ = 0;
  for (auto& f : failed_starts_) f.clear();
  for (auto& f : failed_poses_) f.clear();
}

bool SeedSearch::same_start(const TemplateModel& m, double scale, const Similarity& a, const Similarity& b) const {
  const Eigen::Vector3d box_middle = 0.5 * (m.box_min + m.box_max);
  return (a.apply(box_middle) - b.apply(box_middle)).norm() < o_.repeat_distance_fraction * m.diameter * scale &&
         rotation_angle_degrees(a.rotation, b.rotation) < o_.repeat_angle_degrees;
}

bool SeedSearch::repeats_failure(const Hypothesis& h, const std::vector<TemplateModel>& models) const {
  if (o_.repeat_distance_fraction <= 0.0 || h.voted) return false;
  const TemplateModel& m = models[static_cast<std::size_t>(h.model)];
  for (const Hypothesis& f : failed_starts_[static_cast<std::size_t>(h.model)])
    if (f.scale == h.scale && same_start(m, h.scale, f.root_to_cloud, h.root_to_cloud)) return true;
  return false;
}

bool SeedSearch::repeats_failed_start(const Hypothesis& h, const Similarity& start, const std::vector<TemplateModel>& models) const {
  if (o_.repeat_distance_fraction <= 0.0 || h.voted) return false;
  const TemplateModel& m = models[static_cast<std::size_t>(h.model)];
  for (const Similarity& f : failed_poses_[static_cast<std::size_t>(h.model)])
    if (f.scale == start.scale && same_start(m, h.scale, f, start)) return true;
  return false;
}

}  // namespace infermod
