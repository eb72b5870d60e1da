#pragma once

/// @file
/// JSON files written atomically (nlohmann-json).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace odilab::core {

/// Writes `value` to `path` (two-space indentation, trailing newline) atomically. Non-finite
/// numbers are not valid JSON: they must be replaced by null (or a string) before; this
/// function throws std::invalid_argument if it finds one.
void write_json_file(const std::filesystem::path& path, const nlohmann::json& value,
                     const std::string& parameter = "out");

/// A double as JSON: the number if finite, null otherwise.
nlohmann::json json_number(double value);

}  // namespace odilab::core
