#pragma once
// The analytic ray-caster of SPEC section 4: turns a scene's `geometry` into a G-buffer.
#include "clshade/gbuffer.hpp"
#include "clshade/scene.hpp"

namespace clshade {

// Requires scene.geometry; throws InputError if it is absent.
GBuffer raycast(const Scene& scene);

// The G-buffer a scene describes: ray-cast from `geometry`, or read from `gbuffer` and checked
// against the scene; a file that gives depth instead of position gets its positions from the
// scene's camera (positions_from_depth), keeping the depth for the reference.
GBuffer scene_gbuffer(const Scene& scene, const std::string& layer = "");

}  // namespace clshade
