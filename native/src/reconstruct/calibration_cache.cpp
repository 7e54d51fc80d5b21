#include "infermod/reconstruct/calibration_cache.h"

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "infermod/base/atomic_file.h"
#include "infermod/priors/prior_library.h"
#include "infermod/reconstruct/option_table.h"
#include "io/detail/file_bytes.h"
#include "priors/detail/binary_stream.h"

namespace infermod {
namespace {

constexpr char kMagic[8] = {'I', 'N', 'F', 'M', 'C', 'A', 'L', '\n'};
/// The option stages whose values calibration reads (tolerance_calibration.cpp).
constexpr const char* kStages[] = {"templates.", "prepare.", "calibrate.", "search.", "structure.", "seed"};

bool read_by_calibration(const std::string& key) {
  return std::any_of(std::begin(kStages), std::end(kStages), [&](const char* s) { return key.rfind(s, 0) == 0; });
}

CalibrationCache load(const std::string& path) {
  const std::string bytes = detail::read_file_bytes(path);
  const std::string what = "calibration cache " + path;
  detail::Reader r(bytes.data(), bytes.size(), what);
  char magic[sizeof kMagic] = {};
  INFERMOD_CHECK(bytes.size() >= sizeof kMagic, what << " is not a calibration cache (too short)");
  r.get_bytes(magic, sizeof magic);
  INFERMOD_CHECK(std::memcmp(magic, kMagic, sizeof kMagic) == 0, what << " is not a calibration cache (bad magic)");
  const auto version = r.get<std::uint32_t>();
  INFERMOD_CHECK(version == CalibrationCache::kFormatVersion,
                 what << " has format version " << version << ", this build reads version " << CalibrationCache::kFormatVersion << " (stale)");
  const auto count = r.get<std::uint64_t>();
  INFERMOD_CHECK(count <= CalibrationCache::kMaxEntries, what << " holds " << count << " entries, more than a cache keeps (damaged)");
  CalibrationCache cache;
  std::uint64_t sum = 0;
  for (std::uint64_t i = 0; i < count; ++i) {
    const auto key = r.get<std::uint64_t>();
    CalibratedTolerances t;
    t.tol_root = r.get<double>(), t.tol_ring = r.get<double>(), t.tol_node = r.get<double>(), t.max_skew = r.get<double>();
    t.seeds = r.get<std::int32_t>(), t.matches = r.get<std::int32_t>();
    sum = detail::fnv1a(&key, sizeof key, sum);
    sum = detail::fnv1a(&t, sizeof t, sum);
    cache.add(key, t);
  }
  INFERMOD_CHECK(r.get<std::uint64_t>() == sum, what << " is corrupt (checksum mismatch)");
  INFERMOD_CHECK(r.remaining() == 0, what << " has " << r.remaining() << " unexpected trailing bytes");
  return cache;
}

}  // namespace

const CalibratedTolerances* CalibrationCache::find(std::uint64_t key) const {
  for (const auto& [k, t] : entries_)
    if (k == key) return &t;
  return nullptr;
}

void CalibrationCache::add(std::uint64_t key, const CalibratedTolerances& tolerances) {
  entries_.erase(std::remove_if(entries_.begin(), entries_.end(), [&](const auto& e) { return e.first == key; }), entries_.end());
  entries_.emplace_back(key, tolerances);
  if (entries_.size() > kMaxEntries) entries_.erase(entries_.begin(), entries_.end() - static_cast<std::ptrdiff_t>(kMaxEntries));
}

void CalibrationCache::save(const std::string& path) const {
  detail::Writer w;
  w.put_bytes(kMagic, sizeof kMagic);
  w.put(kFormatVersion);
  w.put<std::uint64_t>(entries_.size());
  std::uint64_t sum = 0;
  for (const auto& [key, t] : entries_) {
    w.put(key);
    w.put(t.tol_root), w.put(t.tol_ring), w.put(t.tol_node), w.put(t.max_skew), w.put(t.seeds), w.put(t.matches);
    // CalibratedTolerances has no padding (four doubles, two 32-bit integers).
    sum = detail::fnv1a(&key, sizeof key, sum);
    sum = detail::fnv1a(&t, sizeof t, sum);
  }
  w.put(sum);
  write_file_atomically(path, w.bytes(), "the calibration cache");
}

CalibrationCache CalibrationCache::load_or_empty(const std::string& path, std::string* problem) {
  if (problem) problem->clear();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return {};
  try {
    return load(path);
  } catch (const Error& e) {
    if (problem) *problem = e.what();
    return {};
  }
}

std::string calibration_cache_path(const std::string& prior_cache) { return prior_cache + ".calibration"; }

std::vector<std::uint64_t> calibration_keys(const std::vector<TemplateModel>& models, double cloud_density,
                                            const ReconstructOptions& options) {
  std::uint64_t h = detail::fnv1a(&CalibrationCache::kFormatVersion, sizeof CalibrationCache::kFormatVersion);
  for (const TemplateModel& m : models) {
    const std::uint64_t k = template_key(m.mesh.vertices, m.mesh.faces, m.priors.options);
    h = detail::fnv1a(&k, sizeof k, h);
  }
  h = detail::fnv1a(&cloud_density, sizeof cloud_density, h);
  for (const OptionInfo& o : option_table()) {
    if (!read_by_calibration(o.key)) continue;
    const std::string text = o.key + "=" + option_text(get_option(options, o.key)) + ";";
    h = detail::fnv1a(text.data(), text.size(), h);
  }
  std::vector<std::uint64_t> keys;
  for (std::uint64_t i = 0; i < models.size(); ++i) keys.push_back(detail::fnv1a(&i, sizeof i, h));
  return keys;
}

CalibratedTolerances calibrated_tolerances(const TemplateModel& m) {
  return {m.tol_root, m.tol_ring, m.tol_node, m.max_skew, m.calibration_seeds, m.calibration_matches};
}

void apply_calibration(TemplateModel& m, const CalibratedTolerances& t) {
  m.tol_root = t.tol_root, m.tol_ring = t.tol_ring, m.tol_node = t.tol_node, m.max_skew = t.max_skew;
  m.calibration_seeds = t.seeds, m.calibration_matches = t.matches;
  m.calibration_cached = true;
}

}  // namespace infermod
