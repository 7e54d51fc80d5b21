#include "infermod/priors/prior_library.h"

#include <cstring>
#include <fstream>

#include "infermod/base/atomic_file.h"
#include "infermod/base/error.h"
#include "io/detail/file_bytes.h"
#include "priors/detail/binary_stream.h"

namespace infermod {
namespace {

constexpr char kMagic[8] = {'I', 'N', 'F', 'M', 'P', 'R', 'I', '\n'};

void put_options(detail::Writer& w, const TemplateAnalysisOptions& o) {
  w.put(o.delta), w.put(o.delta_fraction), w.put(o.alpha_degrees), w.put<std::int32_t>(o.omega);
  w.put(o.sample_count), w.put(o.sample_spacing), w.put<std::int32_t>(o.sample_iterations);
  w.put(o.subsample_count), w.put<std::int32_t>(o.subsample_iterations), w.put(o.feature_angle_degrees);
  w.put<std::int32_t>(o.occlusion_rays), w.put(o.tau_scale), w.put<std::int32_t>(o.max_ring), w.put(o.seed);
}

TemplateAnalysisOptions get_options(detail::Reader& r) {
  TemplateAnalysisOptions o;
  o.delta = r.get<double>(), o.delta_fraction = r.get<double>(), o.alpha_degrees = r.get<double>();
  o.omega = r.get<std::int32_t>();
  o.sample_count = r.get<std::int32_t>(), o.sample_spacing = r.get<double>(), o.sample_iterations = r.get<std::int32_t>();
  o.subsample_count = r.get<std::int32_t>(), o.subsample_iterations = r.get<std::int32_t>();
  o.feature_angle_degrees = r.get<double>();
  o.occlusion_rays = r.get<std::int32_t>(), o.tau_scale = r.get<double>(), o.max_ring = r.get<std::int32_t>();
  o.seed = r.get<std::uint64_t>();
  return o;
}

template <typename M>
void put_fixed(detail::Writer& w, const M& m) {
  w.put_bytes(m.data(), sizeof(typename M::Scalar) * static_cast<std::size_t>(m.size()));
}
template <typename M>
void get_fixed(detail::Reader& r, M& m) {
  r.get_bytes(m.data(), sizeof(typename M::Scalar) * static_cast<std::size_t>(m.size()));
}

std::string encode(const TemplatePriors& p) {
  detail::Writer w;
  put_options(w, p.options);
  w.put(p.delta), w.put(p.diagonal), w.put(p.area), w.put<std::uint8_t>(p.delta_clamped);
  w.put_matrix(p.samples), w.put_matrix(p.sample_normals), w.put_vector(p.sample_faces);
  w.put_vector(p.patch_offsets), w.put_vector(p.patch_faces);
  w.put_vector(p.subsample_offsets), w.put_matrix(p.subsamples), w.put_matrix(p.subsample_normals);
  w.put<std::uint64_t>(p.frames.size());
  for (const auto& f : p.frames) put_fixed(w, f.center), put_fixed(w, f.rotation), w.put(f.scale), put_fixed(w, f.variances);
  w.put_matrix(p.signatures), w.put_matrix(p.feature_lengths), w.put_matrix(p.feature_weights);
  w.put_matrix(p.occlusion_weights);
  const NeighborGraph& g = p.graph;
  w.put<std::int32_t>(g.max_ring), w.put_vector(g.edge_nodes), w.put_matrix(g.offsets), w.put_matrix(g.canonical_offsets);
  w.put<std::uint64_t>(g.relative.size());
  for (const auto& m : g.relative) put_fixed(w, m);
  w.put_vector(g.ring_offsets), w.put_vector(g.ring_nodes), w.put_vector(g.ring_distance);
  const Symmetries& s = p.symmetries;
  put_fixed(w, s.center), put_fixed(w, s.axis), w.put(s.extent);
  w.put<std::uint8_t>(s.continuous), w.put<std::uint8_t>(s.spherical);
  w.put<std::uint64_t>(s.discrete.size());
  for (const auto& m : s.discrete) put_fixed(w, m);
  const AnalysisTimings& t = p.timings;
  for (double v : {t.prepare, t.sampling, t.patches, t.subsampling, t.signatures, t.features, t.occlusion, t.graph,
                   t.symmetry, t.total})
    w.put(v);
  return w.bytes();
}

TemplatePriors decode(detail::Reader& r, const std::string& what) {
  TemplatePriors p;
  p.options = get_options(r);
  p.delta = r.get<double>(), p.diagonal = r.get<double>(), p.area = r.get<double>();
  p.delta_clamped = r.get<std::uint8_t>() != 0;
  r.get_matrix(p.samples), r.get_matrix(p.sample_normals);
  p.sample_faces = r.get_vector<std::int32_t>();
  p.patch_offsets = r.get_vector<std::int64_t>(), p.patch_faces = r.get_vector<std::int32_t>();
  p.subsample_offsets = r.get_vector<std::int64_t>();
  r.get_matrix(p.subsamples);
  r.get_matrix(p.subsample_normals);
  const auto nf = r.get<std::uint64_t>();
  INFERMOD_CHECK(nf <= r.remaining() / (16 * sizeof(double)), what << ": truncated (frames)");
  p.frames.resize(static_cast<std::size_t>(nf));
  for (auto& f : p.frames) get_fixed(r, f.center), get_fixed(r, f.rotation), f.scale = r.get<double>(), get_fixed(r, f.variances);
  r.get_matrix(p.signatures), r.get_matrix(p.feature_lengths), r.get_matrix(p.feature_weights);
  r.get_matrix(p.occlusion_weights);
  NeighborGraph& g = p.graph;
  g.max_ring = r.get<std::int32_t>();
  g.edge_nodes = r.get_vector<std::array<std::int32_t, 2>>();
  r.get_matrix(g.offsets), r.get_matrix(g.canonical_offsets);
  const auto nr = r.get<std::uint64_t>();
  INFERMOD_CHECK(nr <= r.remaining() / (16 * sizeof(double)), what << ": truncated (graph)");
  g.relative.resize(static_cast<std::size_t>(nr));
  for (auto& m : g.relative) get_fixed(r, m);
  g.ring_offsets = r.get_vector<std::int64_t>(), g.ring_nodes = r.get_vector<std::int32_t>();
  g.ring_distance = r.get_vector<std::uint8_t>();
  Symmetries& s = p.symmetries;
  get_fixed(r, s.center), get_fixed(r, s.axis), s.extent = r.get<double>();
  s.continuous = r.get<std::uint8_t>() != 0, s.spherical = r.get<std::uint8_t>() != 0;
  const auto ns = r.get<std::uint64_t>();
  INFERMOD_CHECK(ns >= 1 && ns <= r.remaining() / (9 * sizeof(double)), what << ": truncated or empty (symmetries)");
  s.discrete.resize(static_cast<std::size_t>(ns));
  for (auto& m : s.discrete) get_fixed(r, m);
  AnalysisTimings& t = p.timings;
  for (double* v : {&t.prepare, &t.sampling, &t.patches, &t.subsampling, &t.signatures, &t.features, &t.occlusion, &t.graph,
                    &t.symmetry, &t.total})
    *v = r.get<double>();
  // Consistency of the arrays with each other (a checksum collision or a bug must not yield
  // priors whose indices run off their arrays).
  const auto n = static_cast<std::size_t>(p.samples.rows());
  INFERMOD_CHECK(p.sample_normals.rows() == p.samples.rows() && p.sample_faces.size() == n && p.frames.size() == n &&
                     p.patch_offsets.size() == n + 1 && p.subsample_offsets.size() == n + 1 &&
                     static_cast<std::size_t>(p.signatures.rows()) == n && static_cast<std::size_t>(p.feature_weights.size()) == n &&
                     static_cast<std::size_t>(p.occlusion_weights.size()) == n &&
                     static_cast<std::size_t>(p.feature_lengths.size()) == n && g.ring_offsets.size() == n + 1 &&
                     g.relative.size() == g.edge_nodes.size() && static_cast<std::size_t>(g.offsets.rows()) == g.edge_nodes.size() &&
                     static_cast<std::size_t>(g.canonical_offsets.rows()) == g.edge_nodes.size() &&
                     g.ring_nodes.size() == g.ring_distance.size(),
                 what << ": inconsistent array sizes");
  INFERMOD_CHECK(p.patch_offsets.back() == static_cast<std::int64_t>(p.patch_faces.size()) &&
                     p.subsample_offsets.back() == p.subsamples.rows() && p.subsample_normals.rows() == p.subsamples.rows() &&
                     g.ring_offsets.back() == static_cast<std::int64_t>(g.ring_nodes.size()),
                 what << ": inconsistent offsets");
  for (const auto& e : g.edge_nodes)
    INFERMOD_CHECK(e[0] >= 0 && e[1] >= 0 && static_cast<std::size_t>(e[0]) < n && static_cast<std::size_t>(e[1]) < n,
                   what << ": graph edge out of range");
  for (const auto v : g.ring_nodes)
    INFERMOD_CHECK(v >= 0 && static_cast<std::size_t>(v) < n, what << ": ring node out of range");
  INFERMOD_CHECK(r.remaining() == 0, what << ": " << r.remaining() << " unexpected trailing bytes");
  return p;
}

void put_key_options(std::uint64_t& h, const TemplateAnalysisOptions& o) {
  detail::Writer w;
  put_options(w, o);
  h = detail::fnv1a(w.bytes().data(), w.bytes().size(), h);
}

}  // namespace

std::uint64_t template_key(const Points& vertices, const Faces& faces, const TemplateAnalysisOptions& options) {
  std::uint64_t h = detail::fnv1a(&PriorLibrary::kFormatVersion, sizeof(PriorLibrary::kFormatVersion));
  const std::int64_t shape[2] = {vertices.rows(), faces.rows()};
  h = detail::fnv1a(shape, sizeof shape, h);
  h = detail::fnv1a(vertices.data(), static_cast<std::size_t>(vertices.size()) * sizeof(float), h);
  h = detail::fnv1a(faces.data(), static_cast<std::size_t>(faces.size()) * sizeof(std::int32_t), h);
  put_key_options(h, options);
  return h;
}

void PriorLibrary::add(const std::string& name, std::uint64_t key, TemplatePriors priors) {
  INFERMOD_CHECK(!name.empty(), "a prior library entry needs a name");
  entries_[name] = Entry{key, std::move(priors)};
}

const TemplatePriors& PriorLibrary::get(const std::string& name) const {
  const auto it = entries_.find(name);
  INFERMOD_CHECK(it != entries_.end(), "the prior library has no template named '" << name << "'");
  return it->second.priors;
}

std::uint64_t PriorLibrary::key(const std::string& name) const {
  const auto it = entries_.find(name);
  INFERMOD_CHECK(it != entries_.end(), "the prior library has no template named '" << name << "'");
  return it->second.key;
}

std::vector<std::string> PriorLibrary::names() const {
  std::vector<std::string> out;
  for (const auto& [name, entry] : entries_) out.push_back(name);
  return out;
}

const TemplatePriors& PriorLibrary::ensure(const std::string& name, const Points& vertices, const Faces& faces,
                                           const TemplateAnalysisOptions& options, Progress& progress, bool* reused) {
  const std::uint64_t k = template_key(vertices, faces, options);
  const auto it = entries_.find(name);
  if (it != entries_.end() && it->second.key == k) {
    if (reused) *reused = true;
    return it->second.priors;
  }
  if (reused) *reused = false;
  add(name, k, analyze_template(vertices, faces, options, progress));
  return entries_.at(name).priors;
}

void PriorLibrary::save(const std::string& path) const {
  detail::Writer w;
  w.put_bytes(kMagic, sizeof kMagic);
  w.put(kFormatVersion);
  w.put<std::uint64_t>(entries_.size());
  for (const auto& [name, entry] : entries_) {
    const std::string payload = encode(entry.priors);
    w.put_string(name);
    w.put(entry.key);
    w.put<std::uint64_t>(payload.size());
    w.put(detail::fnv1a(payload.data(), payload.size()));
    w.put_bytes(payload.data(), payload.size());
  }
  write_file_atomically(path, w.bytes(), "the prior library");
}

PriorLibrary PriorLibrary::load(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  INFERMOD_CHECK(f.good(), "cannot open the prior library " << path);
  f.close();
  const std::string bytes = detail::read_file_bytes(path);
  detail::Reader r(bytes.data(), bytes.size(), "prior library " + path);
  char magic[sizeof kMagic] = {};
  INFERMOD_CHECK(bytes.size() >= sizeof kMagic, "prior library " << path << " is not a prior library (too short)");
  r.get_bytes(magic, sizeof magic);
  INFERMOD_CHECK(std::memcmp(magic, kMagic, sizeof kMagic) == 0, "prior library " << path << " is not a prior library (bad magic)");
  const auto version = r.get<std::uint32_t>();
  INFERMOD_CHECK(version == kFormatVersion, "prior library " << path << " has format version " << version
                                                             << ", this build reads version " << kFormatVersion << " (stale)");
  const auto count = r.get<std::uint64_t>();
  PriorLibrary lib;
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::string name = r.get_string();
    const auto key = r.get<std::uint64_t>();
    const auto size = r.get<std::uint64_t>();
    const auto checksum = r.get<std::uint64_t>();
    INFERMOD_CHECK(size <= r.remaining(), "prior library " << path << ": entry '" << name << "' is truncated");
    std::string payload(static_cast<std::size_t>(size), '\0');
    r.get_bytes(payload.data(), payload.size());
    INFERMOD_CHECK(detail::fnv1a(payload.data(), payload.size()) == checksum,
                   "prior library " << path << ": entry '" << name << "' is corrupt (checksum mismatch)");
    const std::string what = "prior library " + path + ", entry '" + name + "'";
    detail::Reader pr(payload.data(), payload.size(), what);
    lib.add(name, key, decode(pr, what));
  }
  INFERMOD_CHECK(r.remaining() == 0, "prior library " << path << " has " << r.remaining() << " unexpected trailing bytes");
  return lib;
}

PriorLibrary PriorLibrary::load_or_empty(const std::string& path, std::string* problem) {
  if (problem) problem->clear();
  try {
    return load(path);
  } catch (const Error& e) {
    if (problem) *problem = e.what();
    return {};
  }
}

}  // namespace infermod
