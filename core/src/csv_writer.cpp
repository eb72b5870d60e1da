#include "odilab/core/csv_writer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "odilab/core/error.hpp"

namespace odilab::core {

void CsvField::append_to(std::string& out) const {
  std::visit(
      [&out](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::string_view>) {
          out.append(v);
        } else {
          fmt::format_to(std::back_inserter(out), "{}", v);
        }
      },
      value_);
}

void append_csv_line(std::string& out, std::initializer_list<CsvField> fields) {
  bool first = true;
  for (const auto& field : fields) {
    if (!first) {
      out.push_back(',');
    }
    first = false;
    field.append_to(out);
  }
  out.push_back('\n');
}

CsvWriter::CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& columns,
                     const std::string& parameter)
    : file_(path, parameter), columns_(columns.size()) {
  std::string header;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const auto& name = columns[i];
    if (name.empty() || name.find_first_of(",\"\n") != std::string::npos) {
      throw InvalidInput("csv column", fmt::format("'{}'", name),
                         "a non-empty name without commas, quotes or newlines");
    }
    header += (i == 0 ? "" : ",") + name;
  }
  header.push_back('\n');
  file_.stream() << header;
}

void CsvWriter::write_row(std::initializer_list<CsvField> fields) {
  if (fields.size() != columns_) {
    throw std::invalid_argument(
        fmt::format("CSV row with {} fields, expected {}", fields.size(), columns_));
  }
  line_.clear();
  append_csv_line(line_, fields);
  file_.stream() << line_;
  ++rows_;
}

void CsvWriter::write_lines(std::string_view lines) {
  file_.stream().write(lines.data(), static_cast<std::streamsize>(lines.size()));
  rows_ += static_cast<std::size_t>(std::count(lines.begin(), lines.end(), '\n'));
}

}  // namespace odilab::core
