// The textures of the scalar reference (SPEC s.3): the wrap modes, the nearest filter's index in
// float32 exactly as the kernels compute it (SPEC s.2), bilinear filtering in double, and the mix
// of a material's two textures. Built, like every source here, without a*b+c fused into an FMA.
#include "reference_texture.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "clshade/error.hpp"
#include "clshade/reference.hpp"

namespace clshade {
namespace {

// The float32 wrap of SPEC s.3, each operation its own float expression (the project builds with
// -ffp-contract=off, so nothing is fused): the nearest filter must pick exactly the texel the
// kernels pick, including at texel edges.
float wrap_coordinate_f(float u, Wrap wrap) {
  if (!std::isfinite(u)) u = 0.0f;
  switch (wrap) {
    case Wrap::Repeat: {
      const float fl = std::floor(u);
      const float x = u - fl;
      return x;
    }
    case Wrap::Clamp:
      return std::min(std::max(u, 0.0f), 1.0f);
    case Wrap::Mirror: {
      const float half = u / 2.0f;
      const float fl = std::floor(half);
      const float twice = 2.0f * fl;
      const float w = u - twice;
      return w < 1.0f ? w : 2.0f - w;
    }
  }
  return 0.0f;
}

// i = min(floor(x * W), W - 1), in float32 as written in SPEC s.3.
int nearest_index_f(float x, int size) {
  const float scaled = x * static_cast<float>(size);
  const float fl = std::floor(scaled);
  const float last = static_cast<float>(size - 1);
  const float i = std::min(fl, last);
  return std::max(0, static_cast<int>(i));  // x >= 0 always; the max only guards the cast
}

// The same wrap in double, for the bilinear filter (continuous at texel edges: no float needed).
double wrap_coordinate_d(double u, Wrap wrap) {
  if (!std::isfinite(u)) u = 0.0;
  switch (wrap) {
    case Wrap::Repeat:
      return u - std::floor(u);
    case Wrap::Clamp:
      return std::min(std::max(u, 0.0), 1.0);
    case Wrap::Mirror: {
      const double w = u - 2.0 * std::floor(u / 2.0);
      return w < 1.0 ? w : 2.0 - w;
    }
  }
  return 0.0;
}

// A texel index of the bilinear footprint wrapped again by the same mode (SPEC s.3).
long long wrap_index(long long i, long long size, Wrap wrap) {
  switch (wrap) {
    case Wrap::Repeat: {
      const long long k = i % size;
      return k < 0 ? k + size : k;
    }
    case Wrap::Clamp:
      return std::min(std::max(i, 0LL), size - 1);
    case Wrap::Mirror: {
      const long long period = 2 * size;
      long long k = i % period;
      if (k < 0) k += period;
      return k < size ? k : period - 1 - k;
    }
  }
  return 0;
}

using RGBA = std::array<double, 4>;

// Texel at column i and "j counted from v = 0": under flip_y, v = 0 is the image's bottom row.
RGBA texel(const Texture& t, long long i, long long j) {
  const long long row = t.flip_y ? (t.height - 1 - j) : j;
  const std::size_t k = (std::size_t(row) * std::size_t(t.width) + std::size_t(i)) * 4;
  return {t.texels[k], t.texels[k + 1], t.texels[k + 2], t.texels[k + 3]};
}

RGBA sample_nearest(const Texture& t, float u, float v) {
  const int i = nearest_index_f(wrap_coordinate_f(u, t.wrap), t.width);
  const int j = nearest_index_f(wrap_coordinate_f(v, t.wrap), t.height);
  return texel(t, i, j);
}

RGBA sample_bilinear(const Texture& t, float u, float v) {
  // OpenGL's texel centres at half-integers: t = x * W - 0.5.
  const double tx = wrap_coordinate_d(u, t.wrap) * t.width - 0.5;
  const double ty = wrap_coordinate_d(v, t.wrap) * t.height - 0.5;
  const double fx = std::floor(tx), fy = std::floor(ty);
  const double wx = tx - fx, wy = ty - fy;
  const long long i0 = wrap_index((long long)fx, t.width, t.wrap);
  const long long i1 = wrap_index((long long)fx + 1, t.width, t.wrap);
  const long long j0 = wrap_index((long long)fy, t.height, t.wrap);
  const long long j1 = wrap_index((long long)fy + 1, t.height, t.wrap);
  const RGBA a = texel(t, i0, j0), b = texel(t, i1, j0), c = texel(t, i0, j1), d = texel(t, i1, j1);
  RGBA out{};
  for (int k = 0; k < 4; ++k) {
    const double bottom = (1 - wx) * a[k] + wx * b[k];
    const double top = (1 - wx) * c[k] + wx * d[k];
    out[k] = (1 - wy) * bottom + wy * top;
  }
  return out;
}

const Texture& texture_at(const Scene& scene, int index) {
  if (index < 0 || std::size_t(index) >= scene.textures.size())
    throw InputError(scene.source, "texture", "material names texture " + std::to_string(index) +
                                                  ", the scene has " + std::to_string(scene.textures.size()));
  return scene.textures[std::size_t(index)];
}

// The bump map's cell on one axis (SPEC s.3): i0 from t = x W - 0.5 in float32, exactly as
// written (SPEC s.2: the kernels take the same cell), the weight from t in double (continuous),
// and the wrap's slope W x'(u).
struct BumpAxis {
  long long i0 = 0;
  double weight = 0, slope = 0;
};

BumpAxis bump_axis(float u, Wrap wrap, int size) {
  BumpAxis a;
  const float xf = wrap_coordinate_f(u, wrap);
  const float pf = xf * static_cast<float>(size);
  const float tf = pf - 0.5f;
  a.i0 = static_cast<long long>(std::floor(tf));
  a.weight = (wrap_coordinate_d(u, wrap) * size - 0.5) - double(a.i0);
  double dx = 1;  // x'(u)
  if (!std::isfinite(u)) {
    dx = 0;
  } else if (wrap == Wrap::Clamp) {
    dx = u >= 0 && u <= 1 ? 1 : 0;
  } else if (wrap == Wrap::Mirror) {
    const double w = double(u) - 2.0 * std::floor(double(u) / 2.0);
    dx = w < 1 ? 1 : -1;
  }
  a.slope = size * dx;
  return a;
}

}  // namespace

std::array<double, 4> reference_sample(const Texture& texture, float u, float v) {
  if (texture.width <= 0 || texture.height <= 0 ||
      texture.texels.size() != std::size_t(texture.width) * std::size_t(texture.height) * 4)
    throw InputError(texture.path, "texels", "expected width * height * 4 texel values");
  return texture.filter == Filter::Nearest ? sample_nearest(texture, u, v) : sample_bilinear(texture, u, v);
}

namespace detail {

// T of SPEC s.3: mix of two textures, one texture alone (texture1 alone is sampled at uv1), or 1.
std::array<double, 4> texture_colour(const Scene& scene, const Material& m, float u0, float v0, float u1, float v1) {
  const bool has0 = m.texture0 >= 0, has1 = m.texture1 >= 0;
  if (has0 && has1) {
    const RGBA a = reference_sample(texture_at(scene, m.texture0), u0, v0);
    const RGBA b = reference_sample(texture_at(scene, m.texture1), u1, v1);
    RGBA out{};
    for (int k = 0; k < 4; ++k) out[k] = (1 - m.mix) * a[k] + m.mix * b[k];
    return out;
  }
  if (has0) return reference_sample(texture_at(scene, m.texture0), u0, v0);
  if (has1) return reference_sample(texture_at(scene, m.texture1), u1, v1);
  return {1, 1, 1, 1};
}

std::array<double, 4> texture_sample(const Scene& scene, int texture, float u, float v) {
  return reference_sample(texture_at(scene, texture), u, v);
}

// LM = strength * texel colour at the map's uv set (0 without a light map).
std::array<double, 3> light_map_term(const Scene& scene, const Material& m, float u0, float v0, float u1, float v1) {
  if (m.light_map.texture < 0) return {};
  const bool on_uv1 = m.light_map.uv == 1;
  const RGBA c = reference_sample(texture_at(scene, m.light_map.texture), on_uv1 ? u1 : u0, on_uv1 ? v1 : v0);
  const double k = m.light_map.strength;
  return {k * c[0], k * c[1], k * c[2]};
}

// The bilinear footprint's first-channel derivatives (h_u, h_v) of SPEC s.3's bump map.
std::pair<double, double> bump_gradient(const Scene& scene, int texture, float u, float v, bool* near_edge) {
  const Texture& t = texture_at(scene, texture);
  const BumpAxis x = bump_axis(u, t.wrap, t.width), y = bump_axis(v, t.wrap, t.height);
  const long long i0 = wrap_index(x.i0, t.width, t.wrap), i1 = wrap_index(x.i0 + 1, t.width, t.wrap);
  const long long j0 = wrap_index(y.i0, t.height, t.wrap), j1 = wrap_index(y.i0 + 1, t.height, t.wrap);
  const double h00 = texel(t, i0, j0)[0], h10 = texel(t, i1, j0)[0];
  const double h01 = texel(t, i0, j1)[0], h11 = texel(t, i1, j1)[0];
  const double a = x.weight, b = y.weight;
  // The derivative along u jumps where the cell in u changes (a at 0 or 1), and along v where
  // the cell in v does; float32 and double then take the same cell (SPEC s.2), but a G-buffer
  // coordinate within a hair of the edge is flagged all the same, as the model's other
  // discontinuities are.
  constexpr double kEdge = 1e-6;
  *near_edge = std::min(std::fabs(a), std::fabs(1 - a)) < kEdge || std::min(std::fabs(b), std::fabs(1 - b)) < kEdge;
  const double hu = x.slope * ((1 - b) * (h10 - h00) + b * (h11 - h01));
  const double hv = y.slope * ((1 - a) * (h01 - h00) + a * (h11 - h10));
  return {hu, hv};
}

}  // namespace detail
}  // namespace clshade
