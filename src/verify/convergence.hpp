#pragma once
// `granflow verify NAME`: one case at K resolutions, error against the exact solution, observed
// order and wall time of each solve (error against run time), as a table, a CSV and a PNG.
#include <string>
#include <vector>

namespace gf {

struct ConvergenceRow {
  long long cells = 0;
  int nx = 0, ny = 0;
  double l1 = 0, l2 = 0, linf = 0;
  double order_l1 = 0;  // log2(e_{l-1}/e_l) / log2(h_{l-1}/h_l); 0 on the first row
  double wall_s = 0;
  long long steps = 0;
};

struct VerifyOptions {
  std::string name;            // case name: cases/<name>.toml
  int levels = 0;              // 0: the case's verify.levels
  std::string out_dir;         // default out/verify-<name>
  std::vector<std::string> overrides;
};

std::string find_case_file(const std::string& name);  // ./cases/<name>.toml, else the source tree's
std::vector<ConvergenceRow> run_convergence(const VerifyOptions& opt);
std::string format_table(const std::string& name, const std::vector<ConvergenceRow>& rows);
void write_convergence_csv(const std::string& path, const std::vector<ConvergenceRow>& rows);

}  // namespace gf
