// The host G-buffer's own functions (gbuffer.hpp), in the core library; reading and writing
// EXR files is gbuffer_io.cpp's (the io library).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "clshade/context.hpp"
#include "clshade/error.hpp"
#include "clshade/gbuffer.hpp"

namespace clshade {

void GBuffer::resize(int w, int h) {
  // Refused before anything is allocated (or changed) where the planes would not fit the host's
  // memory: 10 float planes and the material plane, 44 bytes a pixel.
  const std::size_t n = std::size_t(w > 0 ? w : 0) * std::size_t(h > 0 ? h : 0);
  const std::size_t host = host_memory_bytes(), need = n * (10 * sizeof(float) + sizeof(int32_t));
  if (host > 0 && need > host)
    throw InputError("", "gbuffer",
                     "a " + std::to_string(w) + " x " + std::to_string(h) + " G-buffer needs " + std::to_string(need) +
                         " bytes of host memory, more than the host's " + std::to_string(host));
  width = w;
  height = h;
  for (std::vector<float>* plane : {&px, &py, &pz, &nx, &ny, &nz, &u0, &v0, &u1, &v1}) plane->assign(n, 0.0f);
  material.assign(n, 0);
  depth.clear();  // absent unless a depth file or positions_from_depth() puts it there
}

std::uint16_t float_to_half(float f) {
  std::uint32_t x = 0;
  std::memcpy(&x, &f, sizeof x);
  const std::uint32_t sign = (x >> 16) & 0x8000u, mag = x & 0x7fffffffu;
  if (mag >= 0x7f800000u)  // infinity, or NaN (kept quiet, with its top payload bits)
    return std::uint16_t(sign | 0x7c00u | (mag > 0x7f800000u ? 0x200u | ((mag >> 13) & 0x3ffu) : 0u));
  if (mag >= 0x477ff000u) return std::uint16_t(sign | 0x7c00u);  // 65520 and above round to infinity
  if (mag < 0x38800000u) {  // below 2^-14: a subnormal half (units of 2^-24) or zero
    float v = 0;
    std::memcpy(&v, &mag, sizeof v);
    return std::uint16_t(sign | std::uint32_t(std::nearbyint(v * 16777216.0f)));  // exact scaling, then RNE
  }
  std::uint32_t h = ((((mag >> 23) - 127u + 15u) << 10) | ((mag >> 13) & 0x3ffu));
  const std::uint32_t rest = mag & 0x1fffu;
  if (rest > 0x1000u || (rest == 0x1000u && (h & 1u))) ++h;  // a carry moves into the exponent, as it should
  return std::uint16_t(sign | h);
}

float half_to_float(std::uint16_t h) {
  const std::uint32_t sign = std::uint32_t(h & 0x8000u) << 16, e = (h >> 10) & 0x1fu, m = h & 0x3ffu;
  std::uint32_t x = 0;
  if (e == 0x1f) {
    x = sign | 0x7f800000u | (m << 13);
  } else if (e != 0) {
    x = sign | ((e - 15u + 127u) << 23) | (m << 13);
  } else {
    const float v = float(m) * (1.0f / 16777216.0f);  // subnormal: m 2^-24, exact
    std::memcpy(&x, &v, sizeof x);
    x |= sign;
  }
  float f = 0;
  std::memcpy(&f, &x, sizeof f);
  return f;
}

GBuffer rounded_to_half(const GBuffer& g) {
  GBuffer r = g;
  for (std::vector<float>* p : {&r.px, &r.py, &r.pz, &r.nx, &r.ny, &r.nz, &r.u0, &r.v0, &r.u1, &r.v1})
    for (float& v : *p) v = half_to_float(float_to_half(v));
  return r;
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
