#include "infermod/base/atomic_file.h"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <thread>

#include "infermod/base/error.h"

namespace infermod {

void write_file_atomically(const std::string& path, const std::string& bytes, const std::string& what) {
  namespace fs = std::filesystem;
  const fs::path parent = fs::absolute(path).parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  INFERMOD_CHECK(!ec, "cannot make the folder " << parent.string() << " for " << what << ": " << ec.message());
  // A temporary name per writer, so that two runs never write into one temporary file; the last
  // writer's file wins.
  std::random_device entropy;
  const std::uint64_t tag = (static_cast<std::uint64_t>(entropy()) << 32) ^ std::hash<std::thread::id>{}(std::this_thread::get_id()) ^
                            static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  char suffix[32];
  std::snprintf(suffix, sizeof suffix, ".%016llx.tmp", static_cast<unsigned long long>(tag));
  const std::string tmp = path + suffix;
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    INFERMOD_CHECK(f.good(), "cannot write " << what << " " << tmp);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    f.close();
    INFERMOD_CHECK(!f.fail(), "failed writing " << what << " " << tmp << " (disk full?)");
  }
  fs::rename(tmp, path, ec);
  std::error_code ignored;
  if (ec) fs::remove(tmp, ignored);
  INFERMOD_CHECK(!ec, "cannot replace " << what << " " << path << ": " << ec.message());
}

}  // namespace infermod
