#include "engine/vk/shader_registry.hpp"

namespace ar {

std::span<const uint32_t> findShaderIn(const detail::EmbeddedShader* table, std::string_view name) {
  for (const detail::EmbeddedShader* s = table; s->name; ++s)
    if (name == s->name) return {s->code, s->words};
  return {};
}

std::span<const uint32_t> findShader(std::string_view name) { return findShaderIn(detail::kEmbeddedShaders, name); }

} // namespace ar
