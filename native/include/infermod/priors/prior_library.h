#pragma once
// PriorLibrary: analyzed templates by name, saved to and loaded from a versioned binary file,
// so that an unchanged template is not analyzed again (e.g. each time Blender runs).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "infermod/priors/analyze_template.h"

namespace infermod {

/// The cache key of a template: a 64-bit FNV-1a hash of the file-format version, the vertex
/// and face arrays (bytes) and every analysis option. Any change to any of them changes the key.
std::uint64_t template_key(const Points& vertices, const Faces& faces, const TemplateAnalysisOptions& options);

class PriorLibrary {
 public:
  /// Version of the file layout; files of another version are stale (rejected by load).
  static constexpr std::uint32_t kFormatVersion = 3;  // 2: sub-sample normals; 3: symmetries

  /// Stores priors under name with its cache key, replacing an entry of the same name.
  void add(const std::string& name, std::uint64_t key, TemplatePriors priors);
  bool contains(const std::string& name) const { return entries_.count(name) > 0; }
  /// Throws Error when name is absent.
  const TemplatePriors& get(const std::string& name) const;
  std::uint64_t key(const std::string& name) const;
  std::vector<std::string> names() const;
  std::size_t size() const { return entries_.size(); }
  void remove(const std::string& name) { entries_.erase(name); }

  /// The priors of the template, reused when an entry of that name has the template's key
  /// (*reused = true), otherwise analyzed with analyze_template and stored (*reused = false).
  const TemplatePriors& ensure(const std::string& name, const Points& vertices, const Faces& faces,
                               const TemplateAnalysisOptions& options, Progress& progress = no_progress(),
                               bool* reused = nullptr);

  /// Writes the library (magic, version, then per entry: name, key, payload size, payload
  /// checksum, payload). Written to a temporary file first and renamed, so a crash never
  /// leaves a half-written library behind. Throws Error when the file cannot be written.
  void save(const std::string& path) const;
  /// Reads a library. Throws Error naming the problem for a missing file, another format or
  /// version (stale), a truncated file, or a checksum mismatch (corrupt).
  static PriorLibrary load(const std::string& path);
  /// load(), but a missing, stale or corrupt file gives an empty library (its contents are never
  /// trusted); *problem (when given) receives the reason, or "" after a clean load.
  static PriorLibrary load_or_empty(const std::string& path, std::string* problem = nullptr);

 private:
  struct Entry {
    std::uint64_t key = 0;
    TemplatePriors priors;
  };
  std::map<std::string, Entry> entries_;
};

}  // namespace infermod
