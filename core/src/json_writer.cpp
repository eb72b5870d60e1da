#include "odilab/core/json_writer.hpp"

#include <cmath>
#include <stdexcept>

#include "odilab/core/atomic_file.hpp"

namespace odilab::core {
namespace {

bool all_finite(const nlohmann::json& value) {
  if (value.is_number_float()) {
    return std::isfinite(value.get<double>());
  }
  if (value.is_structured()) {
    for (const auto& item : value) {
      if (!all_finite(item)) {
        return false;
      }
    }
  }
  return true;
}

}  // namespace

void write_json_file(const std::filesystem::path& path, const nlohmann::json& value,
                     const std::string& parameter) {
  if (!all_finite(value)) {
    throw std::invalid_argument("JSON output for " + path.string() +
                                " contains a non-finite number");
  }
  write_file_atomically(path, value.dump(2) + "\n", parameter);
}

nlohmann::json json_number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

}  // namespace odilab::core
