#include "io/detail/file_bytes.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>

#include "infermod/base/error.h"

namespace infermod::detail {

std::string read_file_bytes(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  INFERMOD_CHECK(fs::exists(path, ec), path << ": no such file");
  INFERMOD_CHECK(!fs::is_directory(path, ec), path << ": is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  INFERMOD_CHECK(in, path << ": cannot be opened for reading");
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::size_t>(in.tellg());
  in.seekg(0, std::ios::beg);
  std::string bytes(size, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  INFERMOD_CHECK(static_cast<std::size_t>(in.gcount()) == size, path << ": read failed after " << in.gcount() << " bytes");
  return bytes;
}

void write_file_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  INFERMOD_CHECK(out, path << ": cannot be opened for writing");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.flush();
  INFERMOD_CHECK(out, path << ": write failed (disk full?)");
}

std::string lower_extension(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext.empty()) return ext;
  std::string lower = ext.substr(1);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return lower;
}

}  // namespace infermod::detail
