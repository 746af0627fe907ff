#pragma once
// The scalar reference's texture colour (reference_texture.cpp), for reference.cpp's pixels.
#include <array>
#include <utility>

#include "clshade/scene.hpp"

namespace clshade::detail {

// T of SPEC s.3 for material m at (u0, v0) and (u1, v1): the mix of its two textures, one texture
// alone (texture1 alone sampled at uv1), or 1; throws InputError for a texture the scene lacks.
std::array<double, 4> texture_colour(const Scene& scene, const Material& m, float u0, float v0, float u1, float v1);

// Texture `texture` of the scene sampled at (u, v) as SPEC s.3 filters it.
std::array<double, 4> texture_sample(const Scene& scene, int texture, float u, float v);

// SPEC s.3's light map: LM = strength * the map's colour at its uv set; 0 without a light map.
std::array<double, 3> light_map_term(const Scene& scene, const Material& m, float u0, float v0, float u1, float v1);

// SPEC s.3's bump map: the bilinear height field's derivatives (h_u, h_v) at (u, v) in texels of
// the wrapped coordinate; `near_edge` where (u, v) lies within a hair of a cell's edge.
std::pair<double, double> bump_gradient(const Scene& scene, int texture, float u, float v, bool* near_edge);

}  // namespace clshade::detail
