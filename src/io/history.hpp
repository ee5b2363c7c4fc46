#pragma once
// history.csv: one row of global diagnostics per call (time, mass, energy, ...), flushed at once so
// a crashed or killed run keeps every row it reported.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gf::io {

class History {
 public:
  // Without resume_time: starts a new file (replacing any old one) with the header line.
  // With resume_time (a restart): keeps the existing rows whose "time" column is <= resume_time,
  // drops later rows and a half-written last line, then appends. The existing header must equal
  // `columns`, and `columns` must contain "time". A missing file is started new.
  // Column names must be non-empty and free of commas, quotes and line breaks. Throws gf::IoError.
  History(std::string path, std::vector<std::string> columns,
          std::optional<double> resume_time = std::nullopt);

  // Appends one row (values in column order, shortest round-trip decimal) and flushes it.
  void row(const std::vector<double>& values);

  const std::string& path() const { return path_; }
  const std::vector<std::string>& columns() const { return columns_; }

 private:
  struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  void keep_rows_up_to(double resume_time, const std::string& header);

  std::string path_;
  std::vector<std::string> columns_;
  std::unique_ptr<std::FILE, FileCloser> file_;
};

}  // namespace gf::io
