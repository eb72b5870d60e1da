#pragma once

/// @file
/// The templates embedded by embed_templates.cmake (internal).

#include <cstddef>
#include <string_view>

namespace odilab::notebooks_export::detail {

struct EmbeddedTemplate {
  std::string_view name;
  std::string_view text;
};

extern const EmbeddedTemplate kEmbeddedTemplates[];
extern const std::size_t kEmbeddedTemplateCount;

}  // namespace odilab::notebooks_export::detail
