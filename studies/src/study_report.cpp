#include "odilab/studies/study_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "odilab/core/atomic_file.hpp"
#include "odilab/core/csv_writer.hpp"
#include "odilab/core/error.hpp"

namespace odilab::studies {
namespace {

/// Chattering index unit of a group: the quantity's unit per s^3 (position rows) or per s^2
/// (velocity rows: the margin is already a rate).
std::string chattering_unit(const GroupReport& g) {
  return g.value_unit + (g.unit.ends_with("/s") ? "/s^2" : "/s^3");
}

/// A number with the precision a table needs ("-" for NaN or infinity).
std::string shown(double x, const char* spec) {
  return std::isfinite(x) ? fmt::format(fmt::runtime(spec), x) : std::string("-");
}

/// Millimetres for metres, as the seed paper reports distances.
bool in_mm(const std::string& unit) {
  return unit == "m";
}

}  // namespace

std::string unit_token(const std::string& unit) {
  std::string out;
  for (const char c : unit) {
    if (c == '/') {
      out += "p";
    } else if (c == '^') {
      continue;
    } else if (c == ' ') {
      out += "_";
    } else {
      out += c;
    }
  }
  return out;
}

std::vector<std::string> comparison_columns(const CaseReport& first) {
  std::vector<std::string> c = {"case",        "completed",        "ticks_done",
                                "qp_failures", "real_time_factor", "controller_median_s"};
  for (const GroupReport& g : first.groups) {
    c.push_back(fmt::format("{}_min_value_{}", g.name, unit_token(g.value_unit)));
    c.push_back(fmt::format("{}_min_h_{}", g.name, unit_token(g.unit)));
    c.push_back(fmt::format("{}_max_violation_{}", g.name, unit_token(g.unit)));
    c.push_back(fmt::format("{}_time_in_violation_s", g.name));
    c.push_back(fmt::format("{}_chattering_{}", g.name, unit_token(chattering_unit(g))));
    c.push_back(fmt::format("{}_rate_jerk_{}", g.name, unit_token(g.value_unit + "/s^3")));
    c.push_back(fmt::format("{}_time_to_stop_s", g.name));
    c.push_back(fmt::format("{}_activations", g.name));
  }
  for (const TaskReport& t : first.tasks) {
    c.push_back(fmt::format("{}_final_error_{}", t.name, unit_token(t.unit)));
  }
  return c;
}

void append_group_and_task_values(std::string& line, const CaseReport& r) {
  const auto put = [&line](const core::CsvField& f) {
    line += ',';
    f.append_to(line);
  };
  for (const GroupReport& g : r.groups) {
    put(g.metrics.min_value);
    put(g.metrics.min_h);
    put(g.metrics.max_violation);
    put(g.metrics.time_in_violation_s);
    put(g.metrics.chattering);
    put(g.metrics.rate_jerk);
    put(g.metrics.time_to_stop_s);
    put(g.metrics.activations);
  }
  for (const TaskReport& t : r.tasks) {
    put(t.final_error);
  }
}

void write_comparison(const std::filesystem::path& dir, const std::string& title,
                      const std::vector<CaseReport>& rows, const std::string& parameter) {
  if (rows.empty()) {
    return;
  }
  core::CsvWriter csv(dir / "comparison.csv", comparison_columns(rows.front()), parameter);
  for (const CaseReport& r : rows) {
    std::string line;
    std::string label = r.label;
    std::replace(label.begin(), label.end(), ',', ';');
    core::CsvField(std::string_view(label)).append_to(line);
    const auto put = [&line](const core::CsvField& f) {
      line += ',';
      f.append_to(line);
    };
    put(r.completed);
    put(r.ticks_done);
    put(r.qp_failures);
    put(r.real_time_factor);
    put(r.controller_median_s);
    append_group_and_task_values(line, r);
    line += '\n';
    csv.write_lines(line);
  }

  std::string md = fmt::format("# {}: comparison\n\n", title);
  md += "| case | completed | QP failures | RTF | controller median [us] |";
  for (const TaskReport& t : rows.front().tasks) {
    md += fmt::format(" {} final error [{}] |", t.name, in_mm(t.unit) ? "mm" : t.unit);
  }
  md += "\n|---|---|---|---|---|";
  for (std::size_t i = 0; i < rows.front().tasks.size(); ++i) {
    md += "---|";
  }
  md += "\n";
  for (const CaseReport& r : rows) {
    md += fmt::format("| {} | {} | {} | {} | {} |", r.label, r.completed ? "yes" : "no",
                      r.qp_failures, shown(r.real_time_factor, "{:.3g}"),
                      shown(1e6 * r.controller_median_s, "{:.0f}"));
    for (const TaskReport& t : r.tasks) {
      md += fmt::format(" {} |", in_mm(t.unit) ? shown(1e3 * t.final_error, "{:.2f}")
                                               : shown(t.final_error, "{:.4g}"));
    }
    md += "\n";
  }
  for (std::size_t g = 0; g < rows.front().groups.size(); ++g) {
    const GroupReport& head = rows.front().groups[g];
    const bool mm = in_mm(head.value_unit) && !head.unit.ends_with("/s");
    const std::string vu = mm ? "mm" : head.value_unit;
    const std::string hu = mm ? "mm" : head.unit;
    md += fmt::format("\n## {} ({} constraint{}, {})\n\n", head.name, head.type,
                      head.kind.empty() ? "" : ", " + head.kind + " group", head.unit);
    md += fmt::format(
        "| case | min value [{}] | min margin [{}] | max violation [{}] | time in violation [s] "
        "| chattering [{}] | rate jerk [{}/s^3] | time to stop [s] | activations "
        "|\n|---|---|---|---|---|---|---|---|---|\n",
        vu, hu, hu, chattering_unit(head), head.value_unit);
    const double scale = mm ? 1e3 : 1.0;
    for (const CaseReport& r : rows) {
      const MarginMetrics& m = r.groups[g].metrics;
      md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", r.label,
                        shown(scale * m.min_value, "{:.4g}"), shown(scale * m.min_h, "{:.4g}"),
                        shown(scale * m.max_violation, "{:.4g}"),
                        shown(m.time_in_violation_s, "{:.3g}"), shown(m.chattering, "{:.3g}"),
                        shown(m.rate_jerk, "{:.3g}"),
                        m.time_to_stop_s == std::numeric_limits<double>::infinity()
                            ? std::string("not stopped")
                            : shown(m.time_to_stop_s, "{:.3g}"),
                        m.activations);
    }
  }
  md +=
      "\nmin value: the smallest true value of the constrained quantity (a distance, a joint "
      "angle, ...) over the run; margin: the value minus its bound (velocity rows: the rate minus "
      "its bound); max violation = max(0, -min margin); time in violation: ticks with a margin "
      "below -1e-6; chattering: the index of docs/method.md on the commanded margin "
      "acceleration; rate jerk: the mean |third derivative| of the true distance (position rows) "
      "over "
      "the active ticks; time to stop: the longest time from an activation while approaching "
      "until the true margin rate is above -1e-3 per s; activations: of the group's rows; RTF: "
      "simulated seconds per wall "
      "second.\n";
  core::write_file_atomically(dir / "comparison.md", md, parameter);
  csv.commit();
}

namespace {

/// The group of `kind` with the largest violation (then the smallest margin), or nullptr.
const GroupReport* worst_of_kind(const CaseReport& r, const std::string& kind) {
  const GroupReport* worst = nullptr;
  for (const GroupReport& g : r.groups) {
    if (g.kind != kind) {
      continue;
    }
    if (worst == nullptr || g.metrics.max_violation > worst->metrics.max_violation ||
        (g.metrics.max_violation == worst->metrics.max_violation &&
         g.metrics.min_h < worst->metrics.min_h)) {
      worst = &g;
    }
  }
  return worst;
}

/// "collision 62.28 mm (violation 0 mm)": a distance group by its smallest distance, the
/// others by their smallest margin, in their own unit (mm for metres).
std::string group_text(const GroupReport& g) {
  const bool mm = in_mm(g.value_unit) && !g.unit.ends_with("/s");
  const double scale = mm ? 1e3 : 1.0;
  const bool distance = g.kind == "distance";
  const std::string unit = mm ? "mm" : (distance ? g.value_unit : g.unit);
  return fmt::format("{} {} {} {} (violation {} {})", g.name, distance ? "min" : "margin",
                     shown(scale * (distance ? g.metrics.min_value : g.metrics.min_h), "{:.4g}"),
                     unit, shown(scale * g.metrics.max_violation, "{:.3g}"), mm ? "mm" : g.unit);
}

constexpr const char* kKinds[] = {"distance", "velocity", "joint", "com", "position", "fov"};

}  // namespace

std::string summary_line(const CaseReport& r) {
  std::string out = fmt::format("case {}:", r.label);
  for (const char* kind : kKinds) {
    if (const GroupReport* g = worst_of_kind(r, kind)) {
      out += fmt::format(" {}: {};", kind, group_text(*g));
    }
  }
  out += fmt::format(" {} QP failures, RTF {}", r.qp_failures, shown(r.real_time_factor, "{:.3g}"));
  if (!r.completed) {
    out += " (incomplete)";
  }
  return out;
}

std::string worst_line(const std::vector<CaseReport>& rows) {
  std::string out;
  for (const char* kind : kKinds) {
    const GroupReport* worst = nullptr;
    const CaseReport* where = nullptr;
    for (const CaseReport& r : rows) {
      const GroupReport* g = worst_of_kind(r, kind);
      if (g != nullptr &&
          (worst == nullptr || g->metrics.max_violation > worst->metrics.max_violation ||
           (g->metrics.max_violation == worst->metrics.max_violation &&
            g->metrics.min_h < worst->metrics.min_h))) {
        worst = g;
        where = &r;
      }
    }
    if (worst != nullptr) {
      out += fmt::format("{}{}: {} in {}", out.empty() ? "" : "; ", kind, group_text(*worst),
                         where->label);
    }
  }
  return out;
}

}  // namespace odilab::studies
