#include "engine/vk/shader_registry.hpp"

namespace ar {

std::span<const uint32_t> findShader(std::string_view name) {
  for (const detail::EmbeddedShader* s = detail::kEmbeddedShaders; s->name; ++s)
    if (name == s->name) return {s->code, s->words};
  return {};
}

} // namespace ar
