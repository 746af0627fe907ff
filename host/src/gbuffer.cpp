// The host G-buffer's own functions (gbuffer.hpp), in the core library; reading and writing
// EXR files is gbuffer_io.cpp's (the io library).
#include <cmath>
#include <cstddef>
#include <vector>

#include "clshade/gbuffer.hpp"

namespace clshade {

void GBuffer::resize(int w, int h) {
  width = w;
  height = h;
  std::size_t n = pixels();
  for (std::vector<float>* plane : {&px, &py, &pz, &nx, &ny, &nz, &u0, &v0, &u1, &v1}) plane->assign(n, 0.0f);
  material.assign(n, 0);
  depth.clear();  // absent unless a depth file or positions_from_depth() puts it there
}

bool is_background(const GBuffer& g, std::size_t i) {
  if (g.px.empty() && !g.depth.empty()) {  // depth only (SPEC s.5): its own background rule
    const float z = g.depth[i];
    if (!std::isfinite(z) || z >= 1e10f) return true;
    const float n[3] = {g.nx[i], g.ny[i], g.nz[i]};
    for (float c : n)
      if (!std::isfinite(c)) return true;
    return n[0] == 0.0f && n[1] == 0.0f && n[2] == 0.0f;
  }
  float p[3] = {g.px[i], g.py[i], g.pz[i]};
  float n[3] = {g.nx[i], g.ny[i], g.nz[i]};
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(p[k]) || !std::isfinite(n[k])) return true;
  return n[0] == 0.0f && n[1] == 0.0f && n[2] == 0.0f;
}

}  // namespace clshade
