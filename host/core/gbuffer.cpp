// The host G-buffer's own functions (gbuffer.hpp), in the core library; reading and writing
// EXR files is gbuffer_io.cpp's (the io library).
#include <algorithm>
#include <array>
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
  for (std::vector<float>* plane : {&px, &py, &pz, &nx, &ny, &nz, &u0, &v0}) plane->assign(n, 0.0f);
  material.assign(n, 0);
  // Absent: uv1 is uv0 (SPEC s.5) until add_uv1() gives it planes; depth until a depth file or
  // positions_from_depth() puts it there.
  u1.clear();
  v1.clear();
  for (std::vector<float>* plane : {&tx, &ty, &tz, &tw}) plane->clear();
  depth.clear();
}

void GBuffer::add_tangents() {
  for (std::vector<float>* plane : {&tx, &ty, &tz}) plane->assign(pixels(), 0.0f);
  tw.assign(pixels(), 1.0f);
}

void GBuffer::add_uv1() {
  u1.assign(pixels(), 0.0f);
  v1.assign(pixels(), 0.0f);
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
  for (std::vector<float>* p :
       {&r.px, &r.py, &r.pz, &r.nx, &r.ny, &r.nz, &r.u0, &r.v0, &r.u1, &r.v1, &r.tx, &r.ty, &r.tz, &r.tw})
    for (float& v : *p) v = half_to_float(float_to_half(v));
  return r;
}

std::array<float, 2> octahedral_encode(double x, double y, double z) {
  const double l1 = std::abs(x) + std::abs(y) + std::abs(z);
  if (!std::isfinite(l1) || l1 == 0) return {NAN, NAN};
  double u = x / l1, v = y / l1;
  if (z < 0) {
    const double fu = (1 - std::abs(v)) * (u >= 0 ? 1 : -1), fv = (1 - std::abs(u)) * (v >= 0 ? 1 : -1);
    u = fu;
    v = fv;
  }
  return {float(u), float(v)};
}

std::array<double, 3> octahedral_decode(float u, float v) {
  const double z = 1 - std::abs(double(u)) - std::abs(double(v));
  const double t = std::max(-z, 0.0);
  return {u + (u >= 0 ? -t : t), v + (v >= 0 ? -t : t), z};
}

GBuffer with_octahedral_normals(const GBuffer& g) {
  GBuffer o = g;
  for (std::size_t i = 0; i < g.pixels(); ++i) {
    const std::array<float, 2> e = octahedral_encode(g.nx[i], g.ny[i], g.nz[i]);
    o.nx[i] = e[0];
    o.ny[i] = e[1];
  }
  o.nz.clear();
  return o;
}

GBuffer with_decoded_normals(const GBuffer& g) {
  GBuffer o = g;
  o.nz.resize(g.pixels());
  for (std::size_t i = 0; i < g.pixels(); ++i) {
    const std::array<double, 3> n = octahedral_decode(g.nx[i], g.ny[i]);
    o.nx[i] = float(n[0]);
    o.ny[i] = float(n[1]);
    o.nz[i] = float(n[2]);
  }
  return o;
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
