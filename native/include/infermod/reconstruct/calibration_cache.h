#pragma once
// The calibrate stage's results, kept so that a template calibrated for a cloud of one density
// and noise, with one set of options, is not calibrated again: a scene run again, Blender's
// redo panel, tile jobs of one scan. The file sits beside the prior library (its path +
// ".calibration"): the priors belong to a template, these tolerances to a template in one kind
// of cloud.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "infermod/recognize/template_model.h"

namespace infermod {

struct ReconstructOptions;

/// What calibrate_tolerances sets on a model.
struct CalibratedTolerances {
  double tol_root = 0, tol_ring = 0, tol_node = 0, max_skew = 0;
  std::int32_t seeds = 0, matches = 0;
};

class CalibrationCache {
 public:
  static constexpr std::uint32_t kFormatVersion = 1;
  /// Entries kept; beyond it the oldest go (each is 56 bytes).
  static constexpr std::size_t kMaxEntries = 1024;

  /// The entry of key, or nullptr.
  const CalibratedTolerances* find(std::uint64_t key) const;
  /// Stores (or replaces) the entry of key as the newest.
  void add(std::uint64_t key, const CalibratedTolerances& tolerances);
  std::size_t size() const { return entries_.size(); }

  /// Writes the cache atomically (write_file_atomically). Throws Error when it cannot.
  void save(const std::string& path) const;
  /// Reads a cache; a missing, stale or damaged file gives an empty one (its contents are never
  /// trusted) and *problem (when given) the reason, or "" after a clean read or a missing file.
  static CalibrationCache load_or_empty(const std::string& path, std::string* problem = nullptr);

 private:
  std::vector<std::pair<std::uint64_t, CalibratedTolerances>> entries_;  ///< oldest first
};

/// The calibration cache that goes with a prior library file.
std::string calibration_cache_path(const std::string& prior_cache);

/// The key of each model's calibration: a 64-bit FNV-1a hash of the cache's format version,
/// every model's template_key (its mesh and analysis options: the scan that calibrates one
/// template is thinned to a density all of them set), which model it is, the cloud's measured
/// density, the text of every option of the stages calibration reads (templates, prepare with
/// the measured noise, calibrate, search, structure) and the seed.
std::vector<std::uint64_t> calibration_keys(const std::vector<TemplateModel>& models, double cloud_density,
                                            const ReconstructOptions& options);

/// What a model holds after calibration, and the same put back (which marks it
/// calibration_cached).
CalibratedTolerances calibrated_tolerances(const TemplateModel& model);
void apply_calibration(TemplateModel& model, const CalibratedTolerances& tolerances);

}  // namespace infermod
