#include "device_scene.hpp"

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <numbers>
#include <string>

#include "clshade/kernel_config.hpp"
#include "layout.hpp"

namespace clshade::detail {

using namespace layout;

namespace {

// The first capacity of the scene's arrays, in elements: a scene may gain this many lights of a
// type, or materials, before a buffer is made again (then capacities double).
constexpr std::size_t kMinLights = 16, kMinMaterials = 8;

// The fewest point lights (or spots) that space_order() sorts: four of culling's groups of 16;
// fewer are tested in a few groups whatever their order.
constexpr std::size_t kSpaceOrderMin = 64;

// An exponent in (0, 2 FLT_MIN) would become 0 or a subnormal that the device flushes to 0 (or
// whose half, Blinn-Phong's s / 2, is one), and the kernel would then take 0^0 = 1 where SPEC
// gives 0^s = 0. 2 FLT_MIN changes x^s by less than float's rounding for any x the kernel can
// hold (|ln x| < 104, so |s ln x| < 3e-36).
float exponent_to_float(double s) {
  return s > 0 && s < 2 * double(FLT_MIN) ? 2 * FLT_MIN : to_float_clamped(s);
}

// A new record of `stride` zeros at the end of `out`: its fields are written by name.
float* new_record(std::vector<float>& out, int stride) {
  out.resize(out.size() + size_t(stride), 0.0f);
  return out.data() + (out.size() - size_t(stride));
}

// The power of two 2^e a light's intensity and attenuation coefficients are divided by in its
// record: 0 for lights of ordinary size, whose records hold their values as they are. A light
// whose intensity lies outside [2^-64, 2^64] (an HDR intensity of 1e30, say) has e near the
// exponent of its largest channel, so that Ip f_att forms from factors of ordinary size: with
// Ip = 1e30 and c3 = 1e32, f_att at d = 1e5 is 1e-42, below float's normal range, while
// Ip f_att = 1e-12 is well within it. e is kept where the scaled coefficients stay below 2^100
// and every non-zero channel above 2^-100.
// `att` is the attenuation as the record holds it (a gltf light's c3 = 1, kAttGltf), `top` the
// largest e whose scaled bound stays in float's range.
int record_scale(const Light& l, const Vec3& att, int top) {
  const double ip = std::max({l.intensity[0], l.intensity[1], l.intensity[2]});
  const double c = std::max({att[0], att[1], att[2]});
  if (!(ip > 0) || !std::isfinite(ip) || (ip >= 0x1p-64 && ip <= 0x1p64)) return 0;
  int e = std::ilogb(ip);
  if (c > 0 && std::isfinite(c)) e = std::max(e, std::ilogb(c) - 100);
  // Nor may a small channel of the same light fall out of the normal range: a light of
  // (1e30, 1e-30, 0) keeps e = 0, as its channels could not share another scale.
  for (const double v : l.intensity)
    if (v > 0) e = std::min(e, std::ilogb(v) + 100);
  return std::clamp(e, -120, top);
}

// SPEC s.1's falloff "gltf" as the lecture's attenuation with a bound: 1 / max(d^2, 1e-4) is
// min(1 / (0 + 0 d + 1 d^2), 1e4), exactly (layout.h). Its scale stays below 2^112, where the
// bound 1e4 2^e is still a float.
constexpr Vec3 kAttGltf{0, 0, 1};
constexpr double kGltfBound = 1e4;

// The fields a point light and a spot share (LP_ in layout.h). The position relative to
// `origin`, in double before the split; intensity and attenuation divided by 2^e
// (record_scale), exactly, so that the kernel's Ip' f_att' is Ip f_att.
void write_position_and_attenuation(float* r, const Light& l, const Vec3& origin) {
  const bool gltf = l.falloff == Falloff::Gltf;
  const Vec3& att = gltf ? kAttGltf : l.attenuation;
  const int e = record_scale(l, att, gltf ? 112 : 120);
  for (int k = 0; k < 3; ++k) {
    split(l.position[size_t(k)] - origin[size_t(k)], r[LP_POS_HI + k], r[LP_POS_LO + k]);
    r[LP_IP + k] = to_float_clamped(std::ldexp(l.intensity[size_t(k)], -e));
    r[LP_ATT + k] = to_float_clamped(std::ldexp(att[size_t(k)], -e));
  }
  // Constant attenuation (c2 = c3 = 0) is one number per light, computed here in double.
  const bool constant = !gltf && att[1] == 0 && att[2] == 0;
  const double c1 = att[0];
  r[LP_F_CONST] = gltf ? -1.0f : float(std::ldexp(c1 == 0 ? 1.0 : std::min(1.0 / c1, 1.0), e));
  // The flag and the bound of f_att in the record's scale, 2^e, in one: its sign says which
  // attenuation the kernel takes.
  r[LP_IS_CONST] = float(std::ldexp(constant ? 1.0 : gltf ? -kGltfBound : -1.0, e));
  // The range window's 1 / r and 1 / r^2 (0 without a range: the window is then exactly 1).
  // Clamped to float's largest: a range below 3e-39 then still reaches d = 0 and nothing beyond.
  const double inv_r = std::isfinite(l.range) ? 1.0 / l.range : 0.0;
  r[LP_INV_RANGE] = to_float_clamped(inv_r);
  r[LP_INV_RANGE2] = to_float_clamped(inv_r * inv_r);
}

Vec3 unit(const Vec3& v) {
  const double m = std::max({std::abs(v[0]), std::abs(v[1]), std::abs(v[2])});
  const Vec3 s{v[0] / m, v[1] / m, v[2] / m};
  const double l = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  return {s[0] / l, s[1] / l, s[2] / l};
}

cl_int4 texture_info_of(const Texture& t, int offset) {
  const int flags = (t.filter == Filter::Linear ? TEX_LINEAR : 0) |
                    ((t.wrap == Wrap::Clamp ? TEX_CLAMP : t.wrap == Wrap::Mirror ? TEX_MIRROR : TEX_REPEAT) << TEX_WRAP_SHIFT) |
                    (t.flip_y ? TEX_FLIP_Y : 0);
  return cl_int4{{t.width, t.height, offset, flags}};
}

bool same_bits(float a, float b) { return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b); }

}  // namespace

// Not inlined: GCC 12.2 at -O3 vectorised three inlined calls (the x, y, z of a position) and
// computed lo as x - x = 0 for y and z, dropping their low parts (docs/DECISIONS.md).
[[gnu::noinline]] void split(double x, float& hi, float& lo) {
  hi = float(x);
  lo = float(x - double(hi));
}

float to_float_clamped(double x) { return float(std::clamp(x, -double(FLT_MAX), double(FLT_MAX))); }

void DeviceScene::wait_all() noexcept {
  for (DeviceArray* a : {&point_lights_, &directional_lights_, &spot_lights_, &materials_, &texture_info_, &texels_})
    if (a->written() != nullptr) a->written.wait();
}

void DeviceScene::check_lights(const std::vector<Light>& lights) const {
  size_t point = 0, directional = 0, spot = 0;
  for (const Light& l : lights)
    ++(l.type == LightType::Directional                   ? directional
       : !has_cone(l)                                      ? point
                                                          : spot);
  const size_t max_alloc = context_.limits().max_alloc_bytes;
  auto fits = [&](size_t count, size_t stride, const char* what) {
    const size_t each = stride * sizeof(float);
    if (count * each > max_alloc)
      throw Error(std::to_string(count) + " " + what + " need " + std::to_string(count * each) +
                  " bytes, more than the device's largest allocation (CL_DEVICE_MAX_MEM_ALLOC_SIZE) of " +
                  std::to_string(max_alloc) + " bytes: at most " + std::to_string(max_alloc / each) + " per launch");
  };
  fits(point, POINT_STRIDE, "point lights");
  fits(directional, DIRECTIONAL_STRIDE, "directional lights");
  fits(spot, SPOT_STRIDE, "spot lights");
}

void DeviceScene::set_frame_constants(const Scene& scene) {
  scene_.eye = scene.eye;
  scene_.ambient = scene.ambient;
  scene_.background = scene.background;
  scene_.source = scene.source;
  scene_.camera = scene.camera;
  scene_.models = scene.models;  // the light cutoff reads their bounds
  for (int k = 0; k < 3; ++k) {
    split(scene.eye[size_t(k)], eye_hi_[k], eye_lo_[k]);
    ambient_[k] = to_float_clamped(scene.ambient[size_t(k)]);
    background_[k] = to_float_clamped(scene.background[size_t(k)]);
  }
}

void DeviceScene::set_eye(const Vec3& eye) {
  scene_.eye = eye;
  for (int k = 0; k < 3; ++k) split(eye[size_t(k)], eye_hi_[k], eye_lo_[k]);
}

void DeviceScene::write(DeviceArray& array, const void* data, std::size_t bytes, std::size_t min_bytes,
                        const char* what) {
  buffers_created_ += write_array(context_, array, data, bytes, min_bytes, what);
}

// Point lights and spots in space order (a Morton curve over their bounding box, 10 bits an
// axis) where a type has more than kSpaceOrderMin of them. Light culling tests groups of 16
// consecutive lights against a tile or block of tiles at once, and leaves out a group none of
// whose lights reaches it: in the scene's order a group's lights are anywhere, and nearly every
// group holds one that reaches a large tile; in space order a group is a small cluster, and the
// groups that reach a tile hold mostly lights that do. Measured on bench_cull's horizon frame at
// 16,384 lights: the count pass 10.4 to 2.3 ms, the fill pass 8.1 to 2.7 (docs/PERFORMANCE.md).
// The order is the sum's order too, so an image may differ by rounding from one made in the
// scene's order (within the stated bound); culled and unculled frames take the same order.
// Ties (equal codes) keep the scene's order; the sort is O(n log n) on the host per upload.
namespace {
std::vector<std::size_t> space_order(const std::vector<Light>& lights, std::vector<std::size_t> which) {
  if (which.size() <= kSpaceOrderMin) return which;
  Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (std::size_t i : which)
    for (std::size_t c = 0; c < 3; ++c)
      if (std::isfinite(lights[i].position[c])) {
        lo[c] = std::min(lo[c], lights[i].position[c]);
        hi[c] = std::max(hi[c], lights[i].position[c]);
      }
  // Bit k of v at bit 3k (v below 2^10).
  auto spread = [](std::uint64_t v) {
    v &= 0x3ff;
    v = (v | v << 16) & 0x30000ff;
    v = (v | v << 8) & 0x300f00f;
    v = (v | v << 4) & 0x30c30c3;
    return (v | v << 2) & 0x9249249;
  };
  std::vector<std::uint64_t> keyed;  // code << 32 | place in `which`
  keyed.reserve(which.size());
  for (std::size_t k = 0; k < which.size(); ++k) {
    std::uint64_t code = 0;
    for (std::size_t c = 0; c < 3; ++c) {
      const double extent = hi[c] - lo[c];
      const double t = extent > 0 ? (lights[which[k]].position[c] - lo[c]) / extent : 0.0;
      // NaN and positions beyond the finite ones' box go to the box's ends.
      const double cell = std::isnan(t) ? 0.0 : std::clamp(t, 0.0, 1.0) * 1023.0;
      code |= spread(std::uint64_t(cell)) << c;
    }
    keyed.push_back(code << 32 | std::uint64_t(k));
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::size_t> out(which.size());
  for (std::size_t k = 0; k < keyed.size(); ++k) out[k] = which[keyed[k] & 0xffffffffu];
  return out;
}
}  // namespace

void DeviceScene::upload_lights(const std::vector<Light>& lights, const Vec3& origin) {
  settle(point_lights_, "clEnqueueWriteBuffer(point lights)");
  settle(directional_lights_, "clEnqueueWriteBuffer(directional lights)");
  settle(spot_lights_, "clEnqueueWriteBuffer(spot lights)");
  // Sorted by type so the kernel's loops have no branch on it; point lights and spots each in
  // space order (space_order).
  std::vector<float>& points = point_staging_, &directionals = directional_staging_, &spots = spot_staging_;
  points.clear();
  directionals.clear();
  spots.clear();
  std::vector<std::size_t> point_of, spot_of;
  for (std::size_t i = 0; i < lights.size(); ++i) {
    const Light& l = lights[i];
    if (l.type == LightType::Directional) {
      float* r = new_record(directionals, DIRECTIONAL_STRIDE);
      const Vec3 L = unit(l.direction);  // L = -D / |D|
      for (int k = 0; k < 3; ++k) {
        r[LD_L + k] = float(-L[size_t(k)]);
        r[LD_IP + k] = to_float_clamped(l.intensity[size_t(k)]);
      }
    } else {
      // SPEC: a spot with cutoff 180 has factor 1 whatever its exponent: a point light.
      (has_cone(l) ? spot_of : point_of).push_back(i);
    }
  }
  point_source_ = space_order(lights, std::move(point_of));
  spot_source_ = space_order(lights, std::move(spot_of));
  for (std::size_t i : point_source_) write_position_and_attenuation(new_record(points, POINT_STRIDE), lights[i], origin);
  for (std::size_t i : spot_source_) {
    const Light& l = lights[i];
    float* r = new_record(spots, SPOT_STRIDE);
    write_position_and_attenuation(r, l, origin);
    const Vec3 D = unit(l.direction);
    for (int k = 0; k < 3; ++k) r[LS_DIR + k] = float(D[size_t(k)]);
    if (l.falloff == Falloff::Gltf) {
      // 1 - cos(x) as 2 sin^2(x / 2), for the outer angle (where a reaches 0) and the slope
      // s = 1 / max(1e-3, cos(inner) - cos(outer)), whose difference then has no cancellation.
      auto one_minus_cos = [](double deg) {
        const double h = std::sin(deg * std::numbers::pi / 360.0);
        return 2.0 * h * h;
      };
      const double t_outer = one_minus_cos(l.outer_cone_deg), t_inner = one_minus_cos(l.inner_cone_deg);
      r[LS_T_CUT] = float(t_outer);
      r[LS_SLOPE] = float(1.0 / std::max(1e-3, t_outer - t_inner));
    } else {
      // 1 - cos(cutoff) as 2 sin^2(cutoff / 2): no cancellation for narrow cones.
      const double half = l.cutoff_deg * std::numbers::pi / 360.0;
      r[LS_T_CUT] = float(2.0 * std::sin(half) * std::sin(half));
      r[LS_EXPONENT] = exponent_to_float(l.exponent);
    }
  }
  n_point_ = int(points.size() / POINT_STRIDE);
  n_directional_ = int(directionals.size() / DIRECTIONAL_STRIDE);
  n_spot_ = int(spots.size() / SPOT_STRIDE);
  write(point_lights_, points.data(), points.size() * sizeof(float), kMinLights * POINT_STRIDE * sizeof(float),
        "clCreateBuffer(point lights)");
  write(directional_lights_, directionals.data(), directionals.size() * sizeof(float),
        kMinLights * DIRECTIONAL_STRIDE * sizeof(float), "clCreateBuffer(directional lights)");
  write(spot_lights_, spots.data(), spots.size() * sizeof(float), kMinLights * SPOT_STRIDE * sizeof(float),
        "clCreateBuffer(spot lights)");
  if (&lights != &scene_.lights) scene_.lights = lights;
}

void DeviceScene::upload_materials(const std::vector<Material>& list, const std::vector<int>& case_of,
                                   const std::vector<std::string>& custom_models) {
  settle(materials_, "clEnqueueWriteBuffer(materials)");
  std::vector<float>& materials = material_staging_;
  materials.clear();
  for (size_t k = 0; k < list.size(); ++k) {
    const Material& m = list[k];
    float* r = new_record(materials, MAT_STRIDE);
    for (int c = 0; c < 3; ++c) {
      r[M_KA + c] = to_float_clamped(m.ka[size_t(c)]);
      r[M_KD + c] = to_float_clamped(m.kd[size_t(c)]);
      r[M_KS + c] = to_float_clamped(m.ks[size_t(c)]);
      r[M_F0 + c] = float(m.f0[size_t(c)]);
    }
    r[M_S] = exponent_to_float(m.shininess);
    // A custom model's id is SPEC_CUSTOM + its place among the variant's models (name order).
    int model = kernel_model_id(m);
    if (m.specular == SpecularModel::Custom)
      model = SPEC_CUSTOM + int(std::find(custom_models.begin(), custom_models.end(), m.model) - custom_models.begin());
    r[M_MODEL] = float(model);
    for (int j = 0; j < kMaxModelParams; ++j) r[M_PARAMS + j] = to_float_clamped(m.params[size_t(j)]);
    r[M_TEX0] = float(m.texture0);
    r[M_TEX1] = float(m.texture1);
    // The weight of the second slot: mix with two textures, 1 with texture1 alone, else 0.
    r[M_MIX] = float((m.texture0 >= 0 && m.texture1 >= 0) ? m.mix : (m.texture1 >= 0 ? 1.0 : 0.0));
    r[M_LIT] = m.lit ? 1.0f : 0.0f;
    const double m2 = m.roughness * m.roughness;
    r[M_INV_M2] = to_float_clamped(1.0 / m2);
    r[M_CT_NORM] = to_float_clamped(1.0 / (std::numbers::pi * m2));
    // The loop compiled for this material's constant shininess (0: the run-time one).
    r[M_CASE] = float(k < case_of.size() ? case_of[k] : 0);
    // SPEC s.3's roles; an unlit material applies none of them (it outputs T).
    const bool lm = m.lit && m.light_map.texture >= 0;
    r[M_LM_TEX] = lm ? float(m.light_map.texture) : -1.0f;
    r[M_LM_UV] = float(m.light_map.uv);
    r[M_LM_STRENGTH] = to_float_clamped(m.light_map.strength);
    const bool normal = m.lit && m.normal_map.texture >= 0, bump = m.lit && m.bump_map.texture >= 0;
    r[M_NM_TEX] = normal ? float(m.normal_map.texture) : bump ? float(m.bump_map.texture) : -1.0f;
    r[M_NM_KIND] = float(normal ? ROLE_NORMAL : bump ? ROLE_BUMP : 0);
    r[M_NM_SCALE] = float(std::clamp(normal ? m.normal_map.scale : m.bump_map.scale, -double(FLT_MAX), double(FLT_MAX)));
    r[M_NM_GREEN] = m.normal_map.green_down ? -1.0f : 1.0f;
  }
  write(materials_, materials.data(), materials.size() * sizeof(float), kMinMaterials * MAT_STRIDE * sizeof(float),
        "clCreateBuffer(materials)");
  if (&list != &scene_.materials) scene_.materials = list;
}

// All textures in one buffer of float4 texels; tex_info[k] = (width, height, offset, flags).
void DeviceScene::upload_textures(const std::vector<Texture>& textures, bool force) {
  scene_.textures.resize(textures.size());
  for (size_t k = 0; k < textures.size(); ++k) {
    Texture& mine = scene_.textures[k];
    const Texture& t = textures[k];
    // The texels are not kept here: a texture filled in code keeps a name for messages, so that
    // the held scene passes the checks of later changes (set_lights()).
    mine.path = t.path.empty() ? "<texels filled in code>" : t.path;
    mine.filter = t.filter;
    mine.wrap = t.wrap;
    mine.flip_y = t.flip_y;
    mine.color_space = t.color_space;
    mine.width = t.width;
    mine.height = t.height;  // texels not kept: texel_staging_ holds them as uploaded
  }
  if (!force) {
    bool same = textures.size() == info_staging_.size();
    size_t offset = 0;
    for (size_t k = 0; same && k < textures.size(); ++k) {
      const cl_int4 want = texture_info_of(textures[k], int(offset)), have = info_staging_[k];
      same = std::equal(std::begin(want.s), std::end(want.s), std::begin(have.s));
      offset += size_t(textures[k].width) * size_t(textures[k].height);
    }
    same = same && offset == texel_staging_.size();
    offset = 0;
    for (size_t k = 0; same && k < textures.size(); ++k) {
      const std::vector<double>& v = textures[k].texels;
      for (size_t i = 0; same && i < v.size(); i += 4, ++offset)
        for (int c = 0; c < 4; ++c) same = same && same_bits(float(v[i + size_t(c)]), texel_staging_[offset].s[c]);
    }
    if (same) return;
  }
  settle(texture_info_, "clEnqueueWriteBuffer(texture info)");
  settle(texels_, "clEnqueueWriteBuffer(texels)");
  info_staging_.clear();
  texel_staging_.clear();
  max_texel_ = 0;
  for (const Texture& t : textures) {
    for (size_t i = 0; i < t.texels.size(); i += 4)
      for (size_t c = 0; c < 3; ++c) max_texel_ = std::max(max_texel_, std::fabs(to_float_clamped(t.texels[i + c])));
    info_staging_.push_back(texture_info_of(t, int(texel_staging_.size())));
    for (size_t i = 0; i < t.texels.size(); i += 4)
      texel_staging_.push_back(cl_float4{{float(t.texels[i]), float(t.texels[i + 1]), float(t.texels[i + 2]),
                                          float(t.texels[i + 3])}});
  }
  write(texture_info_, info_staging_.data(), info_staging_.size() * sizeof(cl_int4), sizeof(cl_int4),
        "clCreateBuffer(texture info)");
  write(texels_, texel_staging_.data(), texel_staging_.size() * sizeof(cl_float4), sizeof(cl_float4),
        "clCreateBuffer(texels)");
  ++texture_uploads_;
}

}  // namespace clshade::detail
