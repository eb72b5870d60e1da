#pragma once

/// @file
/// The comparison of a study's cases: comparison.csv (one row per case, SI units in every
/// column name) and comparison.md (a table per constraint group, the cases as rows, as the
/// seed paper compares its formulations), and the one-line summary of a case.

#include <filesystem>
#include <string>
#include <vector>

#include "odilab/studies/scenario_run.hpp"

namespace odilab::studies {

/// The CSV unit token of a unit: "m/s" -> "mps", "rad/s" -> "radps", "1" -> "1".
std::string unit_token(const std::string& unit);

/// comparison.csv's columns for cases shaped like `first` (the same groups and tasks in every
/// case): case, completed, ticks_done, qp_failures, real_time_factor,
/// controller_median_s, per group GROUP_min_value_UNIT, GROUP_min_h_UNIT,
/// GROUP_max_violation_UNIT, GROUP_time_in_violation_s, GROUP_chattering_UNIT,
/// GROUP_rate_jerk_UNIT, GROUP_time_to_stop_s, GROUP_activations, per task
/// TASK_final_error_UNIT.
std::vector<std::string> comparison_columns(const CaseReport& first);

/// Appends `r`'s values of the per-group and per-task columns of comparison_columns(), each
/// after a comma (the part that comparison.csv and a scenario sweep's rows share).
void append_group_and_task_values(std::string& line, const CaseReport& r);

/// Writes DIR/comparison.csv and DIR/comparison.md (atomically) for `rows`, with `title` the
/// scenario's name. Throws core::InvalidInput naming `parameter` if they cannot be written.
void write_comparison(const std::filesystem::path& dir, const std::string& title,
                      const std::vector<CaseReport>& rows, const std::string& parameter = "--out");

/// One line: for each kind of group (distance, velocity, joint, com, position, fov) the worst
/// group (largest violation, then smallest margin) with its smallest distance or margin and
/// its violation in its own unit (mm for metres), the QP failures and the real-time factor
/// (3 significant digits): the numbers of comparison.md.
std::string summary_line(const CaseReport& report);
/// For each kind of group, the worst group over every case and the case it is in.
std::string worst_line(const std::vector<CaseReport>& rows);

}  // namespace odilab::studies
