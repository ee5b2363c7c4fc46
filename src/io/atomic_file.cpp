#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/errors.hpp"

namespace gf::io {

namespace {
std::string errno_text() { return std::strerror(errno); }

// Flushes a file's data to the device; rename() without it can leave an empty file after a crash.
void fsync_path(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw gf::IoError("cannot open " + path + " to sync it: " + errno_text());
  const int rc = ::fsync(fd);
  const int saved = errno;
  ::close(fd);
  if (rc != 0) throw gf::IoError("fsync of " + path + " failed: " + std::strerror(saved));
}
}  // namespace

std::string tmp_path_for(const std::string& path) { return path + ".tmp"; }

void remove_file_quietly(const std::string& path) { ::unlink(path.c_str()); }

void commit_tmp_file(const std::string& tmp, const std::string& path) {
  try {
    fsync_path(tmp);
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
      throw gf::IoError("cannot rename " + tmp + " to " + path + ": " + errno_text());
  } catch (...) {
    remove_file_quietly(tmp);
    throw;
  }
}

void write_text_atomic(const std::string& path, const std::string& text) {
  write_bytes_atomic(path, text.data(), text.size());
}

void write_bytes_atomic(const std::string& path, const void* data, std::size_t size) {
  const std::string tmp = tmp_path_for(path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw gf::IoError("cannot create " + tmp + " (for " + path + "): " + errno_text());
  const bool written = std::fwrite(data, 1, size, f) == size;
  const bool flushed = std::fflush(f) == 0;
  const int saved = errno;
  const bool closed = std::fclose(f) == 0;
  if (!written || !flushed || !closed) {
    remove_file_quietly(tmp);
    throw gf::IoError("cannot write " + tmp + " (for " + path + "): " + std::strerror(saved));
  }
  commit_tmp_file(tmp, path);
}

}  // namespace gf::io
