#pragma once

/// @file
/// Helpers of the end-to-end CLI tests: run bin/odilab in a scratch folder, read its CSV and
/// JSON, and reference solutions of the saturated ODE written independently of odilab (the
/// closed form from the two real roots, and a fixed-step RK4 for nonlinear gains).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace odilab::cli_test {

namespace fs = std::filesystem;

/// ODILAB_BINARY_DIR/bin/odilab.
fs::path odilab_binary();

/// A fresh folder under the system temporary folder, removed with its content on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

/// Exit status and captured streams of one run.
struct RunResult {
  bool exited = false;  ///< terminated normally (WIFEXITED)
  int code = -1;        ///< WEXITSTATUS
  std::string out;
  std::string err;
};

/// Runs `odilab ARGS...` with `cwd` as working folder (stdout and stderr captured in files
/// outside `cwd`). The words of `wrapper`, if any, come before the executable: a command that
/// runs it, e.g. {"setpriv", "--reuid=65534", ...} to run it as another user.
RunResult run_odilab(const std::vector<std::string>& args, const fs::path& cwd,
                     const std::vector<std::string>& wrapper = {});

/// Whole file as text; empty if it cannot be read.
std::string read_text(const fs::path& path);

/// Lines of `text` without their '\n' (a final line without '\n' is kept).
std::vector<std::string> split_lines(const std::string& text);

/// Fields of one CSV line (no quoting in odilab's files).
std::vector<std::string> split_fields(const std::string& line);

/// A parsed CSV file; every row has exactly header.size() fields (checked on reading).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  /// Index of column `name`; fails the current test (and returns 0) if there is none.
  std::size_t col(const std::string& name) const;
  double num(std::size_t row, const std::string& name) const;
  const std::string& text(std::size_t row, const std::string& name) const;
};

/// Reads `path`; `complete` is false when some line has the wrong number of fields or the
/// file does not end with '\n'.
Csv read_csv(const fs::path& path, bool* complete = nullptr);

nlohmann::json read_json(const fs::path& path);

/// Every regular file under `dir` whose name ends with ".tmp".
std::vector<fs::path> tmp_files_under(const fs::path& dir);

/// Every entry under `dir` (recursively).
std::vector<fs::path> entries_under(const fs::path& dir);

/// Real roots of s^2 + kv s + kp = 0 for kv^2 >= 4 kp: lambda_1 (slow) >= lambda_2 (fast).
struct RealRoots {
  double lambda_1;
  double lambda_2;
  bool repeated;  ///< kv^2/4 - kp <= 1e-12 kp: treated as the double root -kv/2
};
RealRoots real_roots(double kp, double kv);

/// h(t), hd(t) of h'' + kv h' + kp h = 0 from (h0, hd0), written from the roots
/// (c1 e^{l1 t} + c2 e^{l2 t}, or (h0 + (hd0 - l h0) t) e^{l t} for the double root).
struct HState {
  double h;
  double hd;
};
HState linear_state(double kp, double kv, double h0, double hd0, double t);

/// Brute-force minimum of the linear closed form over [0, t_max]: a uniform grid of `n`
/// points, then a second uniform grid of `n` points around the best one.
struct BruteMinimum {
  double t;
  double h;
};
BruteMinimum brute_force_minimum(double kp, double kv, double h0, double hd0, double t_max, int n);

/// Nonlinear gains of eqs. 28-29 with the factor held at 1 above h_d.
struct NonlinearParams {
  double kp, kv, phi_p, phi_v, h_d;
  double kp_eq(double h) const;
  double kv_eq(double h) const;
  double hdd(double h, double hd) const { return -kv_eq(h) * hd - kp_eq(h) * h; }
};

/// Classic RK4 with step `step` from (h0, hd0) to time t (the last step shortened).
HState rk4_state(const NonlinearParams& p, double h0, double hd0, double t, double step);

/// Minimum of h along an RK4 trajectory on [0, t_end] (sampled at every step).
double rk4_minimum(const NonlinearParams& p, double h0, double hd0, double t_end, double step);

/// |a - b| <= abs_tol + rel_tol max(|a|, |b|).
bool near(double a, double b, double rel_tol, double abs_tol = 0.0);

}  // namespace odilab::cli_test
