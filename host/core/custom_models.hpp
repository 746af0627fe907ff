#pragma once
// The kernel program's part of a scene's custom shading models (custom_models.cpp). Not installed.
#include <cstddef>
#include <string>
#include <string_view>

#include "clshade/scene.hpp"

namespace clshade::detail {

// Model `name`'s index among the scene's models (name order): its kernel id is SPEC_CUSTOM + it.
// scene.models.size() where there is no such model.
std::size_t custom_model_index(const Scene& scene, const std::string& name);
// The text model.cl's marker line becomes: each model's source under its own name, and the
// dispatch custom_model(k, in). Empty for a scene without models.
std::string custom_models_text(const Scene& scene);
unsigned long long custom_models_hash(const std::string& text);
// The kernel program: `base` with `text` in place of the marker (base itself where text is empty).
std::string with_custom_models(std::string_view base, const std::string& text);

}  // namespace clshade::detail
