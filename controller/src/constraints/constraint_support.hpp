#pragma once

/// @file
/// Small helpers shared by the constraint sources (header only, private).

#include "odilab/controller/constraint.hpp"
#include "odilab/core/error.hpp"

#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace odilab::controller::detail {

/// `name` with every character that may not appear in a row name (space, comma, control
/// characters) replaced by '_'.
inline std::string row_name_part(std::string_view name) {
  std::string out(name);
  for (char& c : out) {
    if (c == ',' || static_cast<unsigned char>(c) <= ' ') {
      c = '_';
    }
  }
  return out;
}

/// A bound that does not move (a lambda with one double: std::function stores it inline).
inline BoundFunction fixed_bound(double value) {
  return [value](double) { return BoundSignal{value, 0.0, 0.0}; };
}

/// Throws std::invalid_argument (a programming error of the caller) unless rows has at least
/// `size` entries, the first `size` with a 1 x nv jacobian.
inline void check_rows(std::span<const RowEvaluation> rows, int size, int nv) {
  if (static_cast<int>(rows.size()) < size) {
    throw std::invalid_argument("Constraint::evaluate: " + std::to_string(rows.size()) +
                                " rows given, " + std::to_string(size) + " expected");
  }
  for (const RowEvaluation& row : rows.first(static_cast<std::size_t>(size))) {
    if (row.jacobian.size() != nv) {
      throw std::invalid_argument("Constraint::evaluate: a row jacobian has " +
                                  std::to_string(row.jacobian.size()) +
                                  " entries, nv = " + std::to_string(nv));
    }
  }
}

/// Index of row i for row_name(); throws std::out_of_range outside [0, size).
inline std::size_t row_index(int i, std::size_t size) {
  if (i < 0 || static_cast<std::size_t>(i) >= size) {
    throw std::out_of_range("Constraint::row_name: row " + std::to_string(i) + " outside [0, " +
                            std::to_string(size) + ")");
  }
  return static_cast<std::size_t>(i);
}

}  // namespace odilab::controller::detail
