#pragma once
// The scalar reference's texture colour (reference_texture.cpp), for reference.cpp's pixels.
#include <array>

#include "clshade/scene.hpp"

namespace clshade::detail {

// T of SPEC s.3 for material m at (u0, v0) and (u1, v1): the mix of its two textures, one texture
// alone (texture1 alone sampled at uv1), or 1; throws InputError for a texture the scene lacks.
std::array<double, 4> texture_colour(const Scene& scene, const Material& m, float u0, float v0, float u1, float v1);

}  // namespace clshade::detail
