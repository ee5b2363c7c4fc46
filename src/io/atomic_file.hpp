#pragma once
// Atomic replacement of output files: write "<path>.tmp" in the same folder, make it durable,
// then rename() over the final name, so a reader (or a crash) only ever sees the old or the new
// complete file, never a half-written one.
#include <cstddef>
#include <string>

namespace gf::io {

// The temporary name used for `path` ("<path>.tmp": same folder, so rename() stays atomic).
std::string tmp_path_for(const std::string& path);

// fsyncs `tmp` and renames it onto `path`. Throws gf::IoError (and removes tmp) on failure.
void commit_tmp_file(const std::string& tmp, const std::string& path);

// Removes a regular file left by a failed write; never removes directories; ignores errors.
void remove_file_quietly(const std::string& path);

// Writes `text` to `path` atomically (tmp + rename). Throws gf::IoError naming the path and the
// system's reason (e.g. "No space left on device"); the final name keeps its previous content.
void write_text_atomic(const std::string& path, const std::string& text);
// The same for any bytes (an HDF5 file image).
void write_bytes_atomic(const std::string& path, const void* data, std::size_t size);

}  // namespace gf::io
