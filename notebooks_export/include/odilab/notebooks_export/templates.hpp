#pragma once

/// @file
/// The notebook code: Python cell sources kept as files in notebooks_export/templates/ and
/// embedded into the library at build time. A template's `{{NAME}}` placeholders are
/// replaced by Python string literals when a notebook is written.

#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace odilab::notebooks_export {

/// Names of the embedded templates ("setup.py", "viable_map.py", ...), sorted.
std::vector<std::string> template_names();

/// Text of template `name`; throws std::out_of_range for an unknown name.
std::string_view template_text(std::string_view name);

/// `text` with every `{{KEY}}` of `values` replaced by its value; throws
/// std::invalid_argument if a placeholder is left without a value.
std::string fill_template(std::string_view text, const std::map<std::string, std::string>& values);

/// `text` as a Python string literal (double quotes, JSON escapes, which Python accepts).
std::string python_string(std::string_view text);

}  // namespace odilab::notebooks_export
