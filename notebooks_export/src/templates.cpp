#include "odilab/notebooks_export/templates.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "embedded_templates.hpp"

namespace odilab::notebooks_export {

std::vector<std::string> template_names() {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < detail::kEmbeddedTemplateCount; ++i) {
    names.emplace_back(detail::kEmbeddedTemplates[i].name);
  }
  return names;
}

std::string_view template_text(std::string_view name) {
  for (std::size_t i = 0; i < detail::kEmbeddedTemplateCount; ++i) {
    if (detail::kEmbeddedTemplates[i].name == name) {
      return detail::kEmbeddedTemplates[i].text;
    }
  }
  throw std::out_of_range("no notebook template named " + std::string(name));
}

std::string fill_template(std::string_view text, const std::map<std::string, std::string>& values) {
  std::string out;
  out.reserve(text.size());
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t open = text.find("{{", pos);
    if (open == std::string_view::npos) {
      out.append(text.substr(pos));
      break;
    }
    const std::size_t close = text.find("}}", open + 2);
    if (close == std::string_view::npos) {
      throw std::invalid_argument("unterminated placeholder in a notebook template");
    }
    const std::string key(text.substr(open + 2, close - open - 2));
    const auto it = values.find(key);
    if (it == values.end()) {
      throw std::invalid_argument("no value for the template placeholder {{" + key + "}}");
    }
    out.append(text.substr(pos, open - pos));
    out.append(it->second);
    pos = close + 2;
  }
  return out;
}

std::string python_string(std::string_view text) {
  return nlohmann::json(std::string(text)).dump(-1, ' ', true);
}

}  // namespace odilab::notebooks_export
