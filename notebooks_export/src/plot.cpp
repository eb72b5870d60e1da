#include "odilab/notebooks_export/plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "odilab/core/atomic_file.hpp"
#include "odilab/core/error.hpp"
#include "process.hpp"

namespace odilab::notebooks_export {

namespace fs = std::filesystem;
using nlohmann::json;

PlotFormat parse_plot_format(const std::string& text, const std::string& parameter) {
  if (text == "png") {
    return PlotFormat::Png;
  }
  if (text == "svg") {
    return PlotFormat::Svg;
  }
  if (text == "both") {
    return PlotFormat::Both;
  }
  throw core::InvalidInput(parameter, "'" + text + "'", "png, svg or both");
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kMaxGenericFigures = 6;
constexpr std::size_t kMaxPanels = 6;

/// A CSV file read as text with numeric views of its columns.
class Table {
 public:
  explicit Table(const fs::path& path) {
    std::ifstream in(path);
    std::string line;
    bool header = true;
    while (std::getline(in, line)) {
      if (!line.empty() && line.back() == '\r') {
        line.pop_back();
      }
      if (line.empty()) {
        continue;
      }
      std::vector<std::string> fields;
      std::stringstream s(line);
      std::string field;
      while (std::getline(s, field, ',')) {
        fields.push_back(field);
      }
      if (header) {
        columns_ = fields;
        header = false;
        continue;
      }
      fields.resize(columns_.size());
      rows_.push_back(std::move(fields));
    }
    numbers_.assign(columns_.size(), {});
    numeric_.assign(columns_.size(), true);
    for (std::size_t c = 0; c < columns_.size(); ++c) {
      numbers_[c].reserve(rows_.size());
      for (const auto& row : rows_) {
        const std::string& text = row[c];
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool ok = !text.empty() && end == text.c_str() + text.size();
        numeric_[c] = numeric_[c] && ok;
        numbers_[c].push_back(ok ? v : kNaN);
      }
    }
  }

  std::size_t size() const { return rows_.size(); }
  const std::vector<std::string>& columns() const { return columns_; }
  /// Index of column `name`, or npos.
  std::size_t col(const std::string& name) const {
    const auto it = std::find(columns_.begin(), columns_.end(), name);
    return it == columns_.end() ? npos : static_cast<std::size_t>(it - columns_.begin());
  }
  bool has(const std::string& name) const { return col(name) != npos; }
  double num(std::size_t row, std::size_t c) const { return numbers_[c][row]; }
  const std::string& text(std::size_t row, std::size_t c) const { return rows_[row][c]; }
  const std::vector<double>& values(std::size_t c) const { return numbers_[c]; }
  bool numeric(std::size_t c) const { return numeric_[c] && !rows_.empty(); }
  /// Numeric and not constant.
  bool varies(std::size_t c) const {
    if (!numeric(c)) {
      return false;
    }
    const auto& v = numbers_[c];
    return std::any_of(v.begin(), v.end(), [&](double x) { return !(x == v.front()); });
  }

  static constexpr std::size_t npos = static_cast<std::size_t>(-1);

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<std::vector<double>> numbers_;
  std::vector<bool> numeric_;
};

std::string num_text(double v) {
  return std::isfinite(v) ? fmt::format("{}", v) : std::string("NaN");
}

/// A gnuplot single-quoted string.
std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    out += c == '\'' ? std::string("''") : std::string(1, c);
  }
  return out + "'";
}

struct Figure {
  std::string name;  ///< file name without extension
  std::string body;  ///< gnuplot commands drawing it (after `reset`)
  int width = 900;
  int height = 650;
};

/// The script being assembled: data blocks first, then the figures.
struct Script {
  std::string data;
  std::vector<Figure> figures;
  int blocks = 0;

  /// Starts a new data block and returns its name ($D1, $D2, ...).
  std::string block(const std::string& content) {
    std::string name = fmt::format("$D{}", ++blocks);
    data += name + " << EOD\n" + content + "EOD\n";
    return name;
  }
};

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  bool valid() const { return lo <= hi; }
  std::string padded(double fraction = 0.05) const {
    const double pad = hi > lo ? (hi - lo) * fraction : std::max(1e-3, std::abs(lo) * 0.1);
    return fmt::format("[{}:{}]", lo - pad, hi + pad);
  }
};

// ---- viable-map -----------------------------------------------------------------------

void viable_map_figures(const ResultsFolder& folder, const json& run, const std::string& csv,
                        Script& script) {
  const Table t(folder.dir / csv);
  const std::size_t h0 = t.col("h0_m");
  const std::size_t hd0 = t.col("hd0_mps");
  const std::size_t viable = t.col("viable");
  const std::size_t min_h = t.col("min_h_m");
  if (h0 == Table::npos || hd0 == Table::npos || viable == Table::npos || t.size() == 0) {
    throw std::runtime_error(csv + " lacks the columns h0_m, hd0_mps, viable or has no rows");
  }
  // The swept parameters other than (h0, hd0): run.json's axes, else the usual ones.
  const std::map<std::string, std::string> axis_column = {{"xi", "xi"},       {"kp", "kp"},
                                                          {"kv", "kv"},       {"phi_p", "phi_p"},
                                                          {"phi_v", "phi_v"}, {"h_d", "h_d_m"}};
  std::vector<std::string> candidates;
  if (run.contains("axes") && run["axes"].is_object()) {
    for (const auto& [axis, unused] : run["axes"].items()) {
      (void)unused;
      if (axis_column.count(axis) != 0U) {
        candidates.push_back(axis_column.at(axis));
      }
    }
  } else {
    candidates = {"xi", "phi_p", "phi_v", "h_d_m"};
    if (run.value("gains", std::string()) == "fixed") {
      candidates.insert(candidates.end(), {"kp", "kv"});
    }
  }
  std::vector<std::size_t> group;
  for (const auto& c : candidates) {
    if (t.has(c) && t.varies(t.col(c))) {
      group.push_back(t.col(c));
    }
  }
  // The first combination (smallest values), as the notebook's first panel.
  std::vector<double> first(group.size(), std::numeric_limits<double>::infinity());
  std::set<std::vector<double>> combinations;
  for (std::size_t r = 0; r < t.size(); ++r) {
    std::vector<double> key;
    key.reserve(group.size());
    for (std::size_t g : group) {
      key.push_back(t.num(r, g));
    }
    combinations.insert(key);
  }
  if (!combinations.empty()) {
    first = *combinations.begin();
  }
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < t.size(); ++r) {
    bool match = true;
    for (std::size_t i = 0; i < group.size(); ++i) {
      match = match && t.num(r, group[i]) == first[i];
    }
    if (match) {
      rows.push_back(r);
    }
  }
  std::sort(rows.begin(), rows.end(), [&](std::size_t a, std::size_t b) {
    return std::make_pair(t.num(a, hd0), t.num(a, h0)) <
           std::make_pair(t.num(b, hd0), t.num(b, h0));
  });
  std::string data;
  Range x;
  Range y;
  Range m;
  std::size_t viable_count = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::size_t r = rows[i];
    if (i > 0 && t.num(r, hd0) != t.num(rows[i - 1], hd0)) {
      data += "\n";
    }
    const double mh = min_h == Table::npos ? kNaN : t.num(r, min_h);
    data += fmt::format("{} {} {} {}\n", num_text(t.num(r, h0)), num_text(t.num(r, hd0)),
                        num_text(t.num(r, viable)), num_text(mh));
    x.add(t.num(r, h0));
    y.add(t.num(r, hd0));
    m.add(mh);
    viable_count += t.num(r, viable) > 0.5 ? 1U : 0U;
  }
  const std::string block = script.block(data);
  std::string nominal;
  if (run.contains("h0_nominal_m") && run["h0_nominal_m"].is_number() &&
      run.contains("hd0_nominal_mps") && run["hd0_nominal_mps"].is_number()) {
    nominal = fmt::format(
        ", {} using 1:2 with points pt 3 ps 2.5 lw 2 lc rgb 'black' title 'nominal activation'",
        script.block(fmt::format("{} {}\n", run["h0_nominal_m"].get<double>(),
                                 run["hd0_nominal_mps"].get<double>())));
  }
  std::string which;
  for (std::size_t i = 0; i < group.size(); ++i) {
    which += fmt::format("{}{} = {}", i == 0 ? "" : ", ", t.columns()[group[i]], first[i]);
  }
  if (combinations.size() > 1) {
    which += fmt::format(" (first of {} combinations)", combinations.size());
  }
  const std::string subtitle = which.empty() ? "" : "\\n" + which;
  // Half a cell of margin so that the border cells are drawn whole.
  const std::string common = fmt::format(
      "set xlabel 'h0 [m]'\nset ylabel 'hd0 [m/s]'\nset xrange {}\nset yrange {}\nset tics out\n"
      "set key below\nset bmargin 5\nset rmargin 14\n",
      x.padded(0.02), y.padded(0.02));
  Figure v;
  v.name = "viable_map";
  v.body =
      common +
      fmt::format(
          "set title {}\n",
          quoted(fmt::format("Viable region over (h0, hd0): {} of {} points viable, gains {}",
                             viable_count, rows.size(), run.value("gains", std::string("?"))) +
                 subtitle)) +
      "set palette defined (0 '#d62728', 1 '#2ca02c')\nset palette maxcolors 2\nset cbrange [0:1]\n"
      "set cbtics ('not viable' 0.25, 'viable' 0.75)\n" +
      fmt::format("plot {} using 1:2:3 with image notitle{}\n", block, nominal);
  script.figures.push_back(v);
  if (m.valid()) {
    // Red below 0, white at 0, blue above, each side stretched to its own extreme.
    std::string palette;
    if (m.lo < 0.0 && m.hi > 0.0) {
      palette = fmt::format("({} '#b2182b', 0 '#f7f7f7', {} '#2166ac')", m.lo, m.hi);
    } else if (m.hi <= 0.0) {
      palette = "(0 '#b2182b', 1 '#f7f7f7')";
    } else {
      palette = "(0 '#f7f7f7', 1 '#2166ac')";
    }
    const double pad = m.hi > m.lo ? 0.0 : 1e-9;
    Figure f;
    f.name = "min_h_map";
    f.body =
        common +
        fmt::format("set title {}\n", quoted("Minimum of h along each trajectory [m]" + subtitle)) +
        fmt::format("set palette defined {}\nset cbrange [{}:{}]\nset cblabel 'min h [m]'\n",
                    palette, m.lo - pad, m.hi + pad) +
        fmt::format("plot {} using 1:2:4 with image notitle{}\n", block, nominal);
    script.figures.push_back(f);
  }
}

// ---- portrait -------------------------------------------------------------------------

void portrait_figure(const ResultsFolder& folder, const json& run, Script& script) {
  const Table t(folder.dir / "portrait.csv");
  const std::size_t traj = t.col("traj");
  const std::size_t h = t.col("h_m");
  const std::size_t hd = t.col("hd_mps");
  if (traj == Table::npos || h == Table::npos || hd == Table::npos || t.size() == 0) {
    throw std::runtime_error("portrait.csv lacks the columns traj, h_m, hd_mps or has no rows");
  }
  // Viability per trajectory: trajectories.csv, else whether h stays >= 0.
  std::map<double, bool> viable;
  if (folder.find_csv("trajectories.csv") != nullptr) {
    const Table s(folder.dir / "trajectories.csv");
    if (s.has("traj") && s.has("viable")) {
      for (std::size_t r = 0; r < s.size(); ++r) {
        viable[s.num(r, s.col("traj"))] = s.num(r, s.col("viable")) > 0.5;
      }
    }
  }
  if (viable.empty()) {
    for (std::size_t r = 0; r < t.size(); ++r) {
      auto [it, inserted] = viable.emplace(t.num(r, traj), true);
      (void)inserted;
      it->second = it->second && t.num(r, h) >= 0.0;
    }
  }
  std::string good;
  std::string bad;
  std::string good_start;
  std::string bad_start;
  Range x;
  Range y;
  x.add(0.0);
  for (std::size_t r = 0; r < t.size(); ++r) {
    const bool ok = viable[t.num(r, traj)];
    const bool start = r == 0 || t.num(r, traj) != t.num(r - 1, traj);
    std::string& out = ok ? good : bad;
    if (start && !out.empty()) {
      out += "\n";
    }
    const std::string point = fmt::format("{} {}\n", num_text(t.num(r, h)), num_text(t.num(r, hd)));
    out += point;
    if (start) {
      (ok ? good_start : bad_start) += point;
    }
    x.add(t.num(r, h));
    y.add(t.num(r, hd));
  }
  std::vector<std::string> plots;
  if (!good.empty()) {
    plots.push_back(
        fmt::format("{} using 1:2 with lines lw 1 lc rgb '#2ca02c' title 'viable trajectory'",
                    script.block(good)));
    plots.push_back(fmt::format("{} using 1:2 with points pt 7 ps 0.5 lc rgb '#2ca02c' notitle",
                                script.block(good_start)));
  }
  if (!bad.empty()) {
    plots.push_back(fmt::format("{} using 1:2 with lines lw 1 lc rgb '#d62728' title 'not viable'",
                                script.block(bad)));
    plots.push_back(fmt::format("{} using 1:2 with points pt 7 ps 0.5 lc rgb '#d62728' notitle",
                                script.block(bad_start)));
  }
  if (folder.find_csv("eigenvectors.csv") != nullptr) {
    const Table e(folder.dir / "eigenvectors.csv");
    if (e.has("direction") && e.has("h_m") && e.has("hd_mps")) {
      for (std::size_t r = 0; r < e.size(); ++r) {
        const double eh = e.num(r, e.col("h_m"));
        const double ehd = e.num(r, e.col("hd_mps"));
        if (!std::isfinite(eh) || !std::isfinite(ehd) || std::abs(eh) < 1e-15) {
          continue;
        }
        const bool fast = e.text(r, e.col("direction")) == "fast";
        const double lambda = e.has("lambda_1ps") ? e.num(r, e.col("lambda_1ps")) : kNaN;
        plots.push_back(fmt::format(
            "({}) * x with lines {} lc rgb 'black' title {}", ehd / eh,
            fast ? "lw 2.5" : "lw 1 dt 2",
            quoted(fmt::format("{} eigenvector, lambda = {:.4g} 1/s{}", fast ? "fast" : "slow",
                               lambda, fast ? " (viable boundary)" : ""))));
      }
    }
  }
  std::string gains;
  for (const char* k : {"xi", "kp", "kv", "phi_p", "phi_v", "h_d_m"}) {
    if (run.contains(k) && run[k].is_number()) {
      gains += fmt::format("{}{} = {:.4g}", gains.empty() ? "" : ", ", k, run[k].get<double>());
    }
  }
  Figure f;
  f.name = "portrait";
  f.width = 900;
  f.height = 700;
  f.body = fmt::format(
      "set title {}\nset xlabel 'h [m]'\nset ylabel 'hd [m/s]'\nset xrange {}\nset yrange {}\n"
      "set samples 400\nset key bottom right opaque box\n"
      "set arrow 1 from first 0, graph 0 to first 0, graph 1 nohead lw 1.5 lc rgb 'black'\n"
      "set label 1 'h = 0' at first 0, graph 0.97 offset 0.5,0\n"
      "plot {}\n",
      quoted(gains.empty() ? std::string("Phase portrait")
                           : fmt::format("Phase portrait ({})", gains)),
      x.padded(), y.padded(), fmt::format("{}", fmt::join(plots, ", \\\n  ")));
  script.figures.push_back(f);
}

// ---- any other CSV --------------------------------------------------------------------

std::string figure_name(const std::string& csv_path) {
  std::string name = csv_path.substr(0, csv_path.size() - 4);  // without ".csv"
  std::replace(name.begin(), name.end(), '/', '_');
  return name;
}

void generic_figure(const ResultsFolder& folder, const CsvFile& csv, Script& script) {
  const Table t(folder.dir / csv.path);
  if (t.size() == 0 || t.columns().empty()) {
    return;
  }
  const bool series = csv.is_time_series();
  std::size_t x = series ? t.col("t_s") : 0;
  const bool x_is_row = !t.numeric(x);
  std::size_t group = Table::npos;
  for (const char* g : {"traj", "case", "run"}) {
    if (series && group == Table::npos && t.has(g) && t.varies(t.col(g))) {
      group = t.col(g);
    }
  }
  // Panels: a list of columns each; the bound joins the panel of h.
  std::vector<std::vector<std::size_t>> panels;
  std::set<std::size_t> placed = {x, group};
  if (series) {
    for (const char* c : {"h_m", "hd_mps", "hdd_mps2"}) {
      if (t.has(c) && t.numeric(t.col(c))) {
        panels.push_back({t.col(c)});
        placed.insert(t.col(c));
        if (std::string(c) == "h_m") {
          for (std::size_t b = 0; b < t.columns().size(); ++b) {
            if (t.columns()[b].starts_with("bound") && t.numeric(b)) {
              panels.back().push_back(b);
              placed.insert(b);
            }
          }
        }
      }
    }
  }
  for (std::size_t c = 0; c < t.columns().size() && panels.size() < kMaxPanels; ++c) {
    if (placed.count(c) == 0U && t.varies(c)) {
      panels.push_back({c});
    }
  }
  if (panels.size() > kMaxPanels) {
    panels.resize(kMaxPanels);
  }
  if (panels.empty()) {
    return;
  }
  std::vector<std::size_t> used_columns;
  for (const auto& p : panels) {
    used_columns.insert(used_columns.end(), p.begin(), p.end());
  }
  std::string data;
  for (std::size_t r = 0; r < t.size(); ++r) {
    if (group != Table::npos && r > 0 && t.num(r, group) != t.num(r - 1, group)) {
      data += "\n";
    }
    data += x_is_row ? std::to_string(r) : num_text(t.num(r, x));
    for (std::size_t c : used_columns) {
      data += ' ';
      data += num_text(t.num(r, c));
    }
    data += "\n";
  }
  const std::string block = script.block(data);
  const std::string x_label = x_is_row ? std::string("row") : t.columns()[x];
  const std::string style = t.size() <= 60 && !series ? "linespoints pt 7 ps 0.6" : "lines";
  Figure f;
  f.name = figure_name(csv.path);
  f.width = 900;
  f.height = 80 + 230 * static_cast<int>(panels.size());
  f.body = fmt::format("set multiplot layout {},1 title {}\nset key top right\n", panels.size(),
                       quoted((series ? "Time series: " : "") + csv.path));
  std::size_t column = 2;  // data column of the next series (1 is x)
  for (std::size_t i = 0; i < panels.size(); ++i) {
    std::vector<std::string> parts;
    for (std::size_t k = 0; k < panels[i].size(); ++k) {
      parts.push_back(fmt::format("{} using 1:{} with {} {} title {}", block, column++,
                                  k == 0 ? style : "lines dt 2 lc rgb 'black'", "lw 1.2",
                                  quoted(t.columns()[panels[i][k]])));
    }
    f.body += fmt::format("set xlabel {}\nset ylabel {}\nplot {}\n",
                          quoted(i + 1 == panels.size() ? x_label : ""),
                          quoted(t.columns()[panels[i][0]]), fmt::join(parts, ", "));
  }
  f.body += "unset multiplot\n";
  script.figures.push_back(f);
}

std::string first_error_line(const std::string& output) {
  std::stringstream s(output);
  std::string line;
  std::string last;
  while (std::getline(s, line)) {
    if (line.find("rror") != std::string::npos) {
      return line;
    }
    if (!line.empty()) {
      last = line;
    }
  }
  return last.empty() ? std::string("no output") : last;
}

}  // namespace

std::vector<fs::path> plot_results_folder(const ResultsFolder& folder, PlotFormat format) {
  const auto gnuplot = detail::find_on_path("gnuplot");
  if (!gnuplot) {
    throw GnuplotNotFound(
        "gnuplot is not installed (not on PATH): install the Debian package gnuplot-nox "
        "(scripts/setup does)");
  }
  const json parsed = json::parse(folder.run_json, nullptr, false);
  const json run = parsed.is_object() ? parsed : json::object();
  Script script;
  std::set<std::string> used;
  if (folder.command == "viable-map") {
    std::string csv = run.value("csv", std::string("viable_map.csv"));
    if (folder.find_csv(csv) == nullptr) {
      csv = folder.find_csv("viable_map.csv") != nullptr ? "viable_map.csv" : "";
    }
    if (!csv.empty()) {
      viable_map_figures(folder, run, csv, script);
      used.insert(csv);
    }
  } else if (folder.command == "portrait" && folder.find_csv("portrait.csv") != nullptr) {
    portrait_figure(folder, run, script);
    used.insert({"portrait.csv", "trajectories.csv", "eigenvectors.csv"});
  }
  std::size_t generic = 0;
  for (const auto& csv : folder.csv_files) {
    if (used.count(csv.path) == 0U && generic < kMaxGenericFigures) {
      const std::size_t before = script.figures.size();
      generic_figure(folder, csv, script);
      generic += script.figures.size() - before;
    }
  }
  if (script.figures.empty()) {
    throw std::runtime_error(fmt::format("nothing to plot in {}: no CSV file with numeric columns",
                                         folder.dir.string()));
  }

  const fs::path figures = folder.dir / "figures";
  core::ensure_directory(figures, "RESULTS_DIR");
  std::string text = "set encoding utf8\nset datafile missing 'NaN'\n" + script.data;
  std::vector<fs::path> outputs;
  for (const auto& f : script.figures) {
    std::vector<std::pair<std::string, std::string>> formats;
    if (format != PlotFormat::Svg) {
      formats.emplace_back(
          "png", fmt::format("set terminal pngcairo size {},{} noenhanced font 'sans,10'", f.width,
                             f.height));
    }
    if (format != PlotFormat::Png) {
      formats.emplace_back(
          "svg",
          fmt::format(
              "set terminal svg size {},{} dynamic noenhanced font 'sans,10' background '#ffffff'",
              f.width, f.height));
    }
    for (const auto& [ext, terminal] : formats) {
      const std::string file = f.name + "." + ext;
      text += fmt::format("reset\n{}\nset output {}\n{}unset output\n", terminal,
                          quoted(file + ".tmp"), f.body);
      outputs.push_back(figures / file);
    }
  }
  const fs::path script_path = figures / ".odilab-plot.gp";
  core::write_file_atomically(script_path, text, "RESULTS_DIR");
  const auto r = detail::run_process(*gnuplot, {script_path.filename().string()}, figures);
  std::error_code ec;
  fs::remove(script_path, ec);
  bool ok = r.exited && r.code == 0;
  for (const auto& out : outputs) {
    const fs::path tmp = out.string() + ".tmp";
    ok = ok && fs::is_regular_file(tmp, ec) && fs::file_size(tmp, ec) > 0;
  }
  if (!ok) {
    for (const auto& out : outputs) {
      fs::remove(out.string() + ".tmp", ec);
    }
    throw std::runtime_error(
        fmt::format("gnuplot failed (exit {}): {}", r.code, first_error_line(r.output)));
  }
  for (const auto& out : outputs) {
    fs::rename(out.string() + ".tmp", out);
  }
  return outputs;
}

}  // namespace odilab::notebooks_export
