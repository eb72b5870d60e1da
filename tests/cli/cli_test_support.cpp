#include "cli_test_support.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace odilab::cli_test {

fs::path odilab_binary() {
  return fs::path(ODILAB_BINARY_DIR) / "bin" / "odilab";
}

TempDir::TempDir() {
  std::string pattern = (fs::temp_directory_path() / "odilab_cli_test_XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) {
    throw std::runtime_error("mkdtemp failed");
  }
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q.append("'\\''");
    } else {
      q.push_back(c);
    }
  }
  q.push_back('\'');
  return q;
}

}  // namespace

RunResult run_odilab(const std::vector<std::string>& args, const fs::path& cwd,
                     const std::vector<std::string>& wrapper) {
  const TempDir capture;
  // Appended piece by piece (GCC 12 warns falsely on "literal" + std::string&&).
  std::string command = "cd ";
  command.append(shell_quote(cwd.string())).append(" && ");
  for (const auto& w : wrapper) {
    command.append(shell_quote(w)).append(" ");
  }
  command.append(shell_quote(odilab_binary().string()));
  for (const auto& a : args) {
    command.append(" ").append(shell_quote(a));
  }
  command.append(" >").append(shell_quote((capture / "stdout").string()));
  command.append(" 2>").append(shell_quote((capture / "stderr").string()));
  command.append(" </dev/null");
  const int status = std::system(command.c_str());
  RunResult r;
  r.exited = status != -1 && WIFEXITED(status);
  r.code = r.exited ? WEXITSTATUS(status) : -1;
  r.out = read_text(capture / "stdout");
  r.err = read_text(capture / "stderr");
  return r;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) {
      lines.push_back(text.substr(start));
      break;
    }
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = line.find(',', start);
    fields.push_back(
        line.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) {
      return fields;
    }
    start = end + 1;
  }
}

std::size_t Csv::col(const std::string& name) const {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) {
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  return static_cast<std::size_t>(it - header.begin());
}

double Csv::num(std::size_t row, const std::string& name) const {
  const std::string& t = rows.at(row).at(col(name));
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || end != t.c_str() + t.size()) {
    ADD_FAILURE() << "column " << name << " row " << row << ": not a number '" << t << "'";
  }
  return v;
}

const std::string& Csv::text(std::size_t row, const std::string& name) const {
  return rows.at(row).at(col(name));
}

Csv read_csv(const fs::path& path, bool* complete) {
  const std::string text = read_text(path);
  Csv csv;
  bool ok = !text.empty() && text.back() == '\n';
  const auto lines = split_lines(text);
  if (!lines.empty()) {
    csv.header = split_fields(lines.front());
  }
  for (std::size_t i = 1; i < lines.size(); ++i) {
    auto fields = split_fields(lines[i]);
    if (fields.size() != csv.header.size()) {
      ok = false;
      continue;
    }
    csv.rows.push_back(std::move(fields));
  }
  if (complete != nullptr) {
    *complete = ok;
  }
  return csv;
}

nlohmann::json read_json(const fs::path& path) {
  return nlohmann::json::parse(read_text(path));
}

std::vector<fs::path> tmp_files_under(const fs::path& dir) {
  std::vector<fs::path> found;
  for (const auto& p : entries_under(dir)) {
    if (p.extension() == ".tmp") {
      found.push_back(p);
    }
  }
  return found;
}

std::vector<fs::path> entries_under(const fs::path& dir) {
  std::vector<fs::path> found;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    found.push_back(it->path());
  }
  return found;
}

RealRoots real_roots(double kp, double kv) {
  const double a = kv / 2.0;
  const double disc = a * a - kp;
  if (disc <= 1e-12 * kp) {
    return {-a, -a, true};
  }
  const double s = std::sqrt(disc);
  // lambda_1 = -a + s written without cancellation: lambda_1 lambda_2 = kp.
  const double lambda_2 = -a - s;
  return {kp / lambda_2, lambda_2, false};
}

HState linear_state(double kp, double kv, double h0, double hd0, double t) {
  const RealRoots r = real_roots(kp, kv);
  if (r.repeated) {
    const double l = r.lambda_2;
    const double e = std::exp(l * t);
    const double h = (h0 + (hd0 - l * h0) * t) * e;
    return {h, l * h + (hd0 - l * h0) * e};
  }
  const double c1 = (hd0 - r.lambda_2 * h0) / (r.lambda_1 - r.lambda_2);
  const double c2 = (r.lambda_1 * h0 - hd0) / (r.lambda_1 - r.lambda_2);
  const double e1 = std::exp(r.lambda_1 * t);
  const double e2 = std::exp(r.lambda_2 * t);
  return {c1 * e1 + c2 * e2, c1 * r.lambda_1 * e1 + c2 * r.lambda_2 * e2};
}

BruteMinimum brute_force_minimum(double kp, double kv, double h0, double hd0, double t_max, int n) {
  BruteMinimum best{0.0, h0};
  int best_k = 0;
  const double dt = t_max / (n - 1);
  for (int k = 0; k < n; ++k) {
    const double t = dt * k;
    const double h = linear_state(kp, kv, h0, hd0, t).h;
    if (h < best.h) {
      best = {t, h};
      best_k = k;
    }
  }
  const double lo = dt * std::max(0, best_k - 1);
  const double hi = dt * std::min(n - 1, best_k + 1);
  for (int k = 0; k < n; ++k) {
    const double t = lo + (hi - lo) * k / (n - 1);
    const double h = linear_state(kp, kv, h0, hd0, t).h;
    if (h < best.h) {
      best = {t, h};
    }
  }
  return best;
}

double NonlinearParams::kp_eq(double h) const {
  return kp * (1.0 + phi_p * std::max(0.0, h_d - h));
}

double NonlinearParams::kv_eq(double h) const {
  return kv * (1.0 + phi_v * std::max(0.0, h_d - h));
}

namespace {

HState rk4_step(const NonlinearParams& p, HState x, double dt) {
  auto f = [&p](HState s) { return HState{s.hd, p.hdd(s.h, s.hd)}; };
  const HState k1 = f(x);
  const HState k2 = f({x.h + 0.5 * dt * k1.h, x.hd + 0.5 * dt * k1.hd});
  const HState k3 = f({x.h + 0.5 * dt * k2.h, x.hd + 0.5 * dt * k2.hd});
  const HState k4 = f({x.h + dt * k3.h, x.hd + dt * k3.hd});
  return {x.h + dt / 6.0 * (k1.h + 2 * k2.h + 2 * k3.h + k4.h),
          x.hd + dt / 6.0 * (k1.hd + 2 * k2.hd + 2 * k3.hd + k4.hd)};
}

}  // namespace

HState rk4_state(const NonlinearParams& p, double h0, double hd0, double t, double step) {
  HState x{h0, hd0};
  const long steps = static_cast<long>(std::floor(t / step));
  for (long k = 0; k < steps; ++k) {
    x = rk4_step(p, x, step);
  }
  const double rest = t - static_cast<double>(steps) * step;
  if (rest > 0.0) {
    x = rk4_step(p, x, rest);
  }
  return x;
}

double rk4_minimum(const NonlinearParams& p, double h0, double hd0, double t_end, double step) {
  HState x{h0, hd0};
  double best = h0;
  const long steps = static_cast<long>(std::ceil(t_end / step));
  for (long k = 0; k < steps; ++k) {
    x = rk4_step(p, x, std::min(step, t_end - static_cast<double>(k) * step));
    best = std::min(best, x.h);
  }
  return best;
}

bool near(double a, double b, double rel_tol, double abs_tol) {
  return std::abs(a - b) <= abs_tol + rel_tol * std::max(std::abs(a), std::abs(b));
}

}  // namespace odilab::cli_test
