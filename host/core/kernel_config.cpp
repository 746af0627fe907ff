#include "clshade/kernel_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <utility>

#include "clshade/context.hpp"
#include "clshade/error.hpp"
#include "custom_models.hpp"
#include "device_scene.hpp"

namespace clshade {
namespace layout {
#include "layout.h"  // the kernels' model ids (SPEC_)
}  // namespace layout
namespace {

using namespace layout;

int lanes_for(const Context& context) {
  if (const char* env = std::getenv("CLSHADE_LANES"); env && *env) {
    const int n = std::atoi(env);
    if (n == 1 || n == 2 || n == 4 || n == 8 || n == 16) return n;
    throw Error(std::string("CLSHADE_LANES=") + env + ": expected 1, 2, 4, 8 or 16");
  }
  // One pixel per work-item where the hardware already runs work-items side by side.
  if (!context.is_cpu()) return 1;
  // On a CPU the packet is the SIMD width: PoCL reports 16 floats for AVX-512, 8 for AVX2.
  const unsigned w = context.info().preferred_float_width;
  for (int n : {16, 8, 4, 2})
    if (w >= unsigned(n)) return n;
  return 1;
}

// The kernel's model id of a material (kernels/layout.h's SPEC_ ids): none where ks = 0, whose
// specular term adds nothing (ks * S with S finite), so such a material never pays for a
// specular model.
int model_id(const Material& m) {
  if (m.ks == Vec3{0, 0, 0}) return SPEC_NONE;
  switch (m.specular) {
    case SpecularModel::Phong: return SPEC_PHONG;
    case SpecularModel::BlinnPhong: return SPEC_BLINN_PHONG;
    case SpecularModel::CookTorrance: return SPEC_COOK_TORRANCE;
    default: return SPEC_NONE;
  }
}

const char* model_name(int id) {
  return id >= SPEC_CUSTOM          ? "custom"
         : id == SPEC_PHONG         ? "phong"
         : id == SPEC_BLINN_PHONG   ? "blinn-phong"
         : id == SPEC_COOK_TORRANCE ? "cook-torrance"
                                    : "none";
}

constexpr int kMaxCases = 8;  // kernels/shade.cl's switch has this many constant cases
// A CPU work-item's packets (kernels/entry.cl): enough that a group is one item whose arrays are
// plain locals, which is faster than groups of one-packet items; past that the count makes no
// difference on the AMD EPYC of docs/PERFORMANCE.md (packets_per_item).
constexpr int kCpuPacketsPerItem = 32;

}  // namespace

int kernel_model_id(const Material& m) { return model_id(m); }

int kernel_model_id(const Scene& scene, const Material& m) {
  if (m.specular != SpecularModel::Custom) return model_id(m);
  return SPEC_CUSTOM + int(detail::custom_model_index(scene, m.model));
}

// The light loop's 1/sqrt: CLSHADE_RSQRT where set, else the divider (the fastest of the three
// on the AMD EPYC of docs/PERFORMANCE.md, CLSHADE_RSQRT).
static KernelConfig::Rsqrt rsqrt_from_environment() {
  using R = KernelConfig::Rsqrt;
  const char* env = std::getenv("CLSHADE_RSQRT");
  if (!env || !*env) return R::Divider;
  const std::string v = env;
  if (v == "divider" || v == "hardware") return R::Divider;
  if (v == "newton") return R::Newton;
  if (v == "estimate") return R::Estimate;
  throw Error("CLSHADE_RSQRT=" + v + ": expected divider, newton or estimate");
}

std::string KernelConfig::build_options() const {
  std::ostringstream o;
  o << "-cl-std=CL1.2 -DLANES=" << lanes << " -DPACKETS_PER_ITEM=" << packets_per_item << " -DHAS_PHONG=" << phong
    << " -DHAS_BLINN_PHONG=" << blinn_phong
    << " -DHAS_COOK_TORRANCE=" << cook_torrance << " -DHAS_TEXTURES=" << textures
    << " -DHAS_TWO_TEXTURES=" << two_textures << " -DHAS_LINEAR=" << linear << " -DHAS_CLAMP=" << clamp
    << " -DHAS_MIRROR=" << mirror << " -DHAS_UNLIT=" << unlit << " -DHAS_POINT=" << point_lights
    << " -DHAS_DIRECTIONAL=" << directional_lights << " -DHAS_SPOT=" << spot_lights
    << " -DCONST_ATTENUATION=" << constant_attenuation << " -DHAS_RANGE=" << range << " -DONE_MATERIAL=" << one_material
    << " -DN_CASES=" << cases.size() << " -DRUNTIME_LOOPS=" << runtime_loops << " -DRSQRT_METHOD=" << int(rsqrt)
    << " -DPOW_MODE=" << (precision == Precision::PolyPow ? 1 : precision == Precision::SchlickPow ? 2 : 0)
    << " -DFAST_MATH=" << (precision == Precision::Fast)
    << " -DHALF_GBUFFER=" << (precision == Precision::HalfGBuffer || layout.interleaved_half)
    << " -DOCT_NORMALS=" << layout.octahedral_normals << " -DGSTRIDE=" << (layout.interleaved_half ? 4 : 1)
    << " -DPOSITION_FROM="
    << (layout.position == GBufferLayout::Position::Depth ? 1 : layout.position == GBufferLayout::Position::DepthNDC ? 2 : 0)
    << " -DFP64=" << (precision == Precision::Fp64);
  if (gltf) o << " -DHAS_GLTF=1";  // absent otherwise: the options of a scene without gltf lights stay as they were
  if (!custom_models.empty())
    o << " -DN_CUSTOM=" << custom_models.size() << " -DCUSTOM_HASH=" << detail::custom_models_hash(custom_source);
  // Named only where on (the kernel's default is off), so that a scene without roles has the
  // build options, and so the kernel, it had before the roles existed.
  if (light_map) o << " -DHAS_LIGHT_MAP=1";
  if (normal_map) o << " -DHAS_NORMAL_MAP=1";
  if (bump_map) o << " -DHAS_BUMP_MAP=1";
  if (precision == Precision::Fast) o << " -cl-fast-relaxed-math";
  for (size_t i = 0; i < cases.size(); ++i)
    o << " -DCASE" << i + 1 << "_MODEL=" << cases[i].model << " -DCASE" << i + 1 << "_S=" << cases[i].shininess;
  // Custom cases' parameters as exact float constants (hexadecimal), every case's where a scene
  // has custom models (shade.cl's CASE_LIGHTS reads them all).
  if (!custom_models.empty())
    for (size_t i = 0; i < cases.size(); ++i)
      for (int j = 0; j < kMaxModelParams; ++j) {
        char text[40];
        std::snprintf(text, sizeof text, "%af", double(cases[i].params[size_t(j)]));
        o << " -DCASE" << i + 1 << "_P" << j << "=" << text;
      }
  return o.str();
}

std::string KernelConfig::describe() const {
  std::ostringstream o;
  auto yes = [](bool b) { return b ? "yes" : "no"; };
  o << "variant            " << (variant == Variant::General ? "general" : "specialised") << "\n";
  o << "pixels per packet  " << lanes << "\n";
  o << "packets per item   " << packets_per_item << "\n";
  o << "precision          " << precision_name(precision) << "\n";
  if (precision == Precision::Fp64) {
    // shade_fp64.cl: none of the float kernel's choices below apply.
    o << "arithmetic         double (cl_khr_fp64), one pixel at a time, every light, no culling\n";
    return o.str();
  }
  o << "g-buffer layout    " << (layout.interleaved_half ? "interleaved half RGBA targets" : "float planes")
    << (layout.octahedral_normals ? ", octahedral normals" : "")
    << (layout.position == GBufferLayout::Position::Depth      ? ", position from depth and the scene's camera"
        : layout.position == GBufferLayout::Position::DepthNDC ? ", position from NDC depth and an inverse view-projection"
                                                               : "")
    << "\n";
  o << "light rsqrt        "
    << (precision == Precision::Fast  ? "native_rsqrt (fast)"
        : rsqrt == Rsqrt::Newton     ? "newton (FMA pipes)"
        : rsqrt == Rsqrt::Estimate   ? "estimate + Newton step (AVX-512; the divider without it)"
                                     : "divider (sqrt, division)")
    << "\n";
  o << "specular models    " << (phong ? "phong " : "") << (blinn_phong ? "blinn-phong " : "")
    << (cook_torrance ? "cook-torrance " : "");
  for (const std::string& name : custom_models) o << "custom:" << name << " ";
  o << (phong || blinn_phong || cook_torrance || !custom_models.empty() ? "" : "none") << "\n";
  o << "light types        " << (point_lights ? "point " : "") << (directional_lights ? "directional " : "")
    << (spot_lights ? "spot" : "") << (point_lights || directional_lights || spot_lights ? "" : "none") << "\n";
  o << "attenuation        " << (constant_attenuation ? "constant (c2 = c3 = 0)" : "per light") << "\n";
  o << "range window       " << (range ? "yes (some light has a range)" : "no") << "\n";
  if (gltf) o << "gltf falloff       yes (some light falls off as KHR_lights_punctual)\n";
  o << "materials          " << (one_material ? "one (no gathers)" : "several") << "\n";
  o << "textures           " << (textures ? (two_textures ? "two" : "one") : "none")
    << (textures ? std::string(", filters nearest") + (linear ? "+linear" : "") + ", wraps repeat" +
                       (clamp ? "+clamp" : "") + (mirror ? "+mirror" : "")
                 : "")
    << "\n";
  o << "unlit materials    " << yes(unlit) << "\n";
  o << "texture roles      " << (light_map ? "light-map " : "") << (normal_map ? "normal-map " : "")
    << (bump_map ? "bump-map " : "") << (light_map || tangents() ? "" : "none")
    << (tangents() ? "(tangent planes read)" : "") << "\n";
  o << "constant shininess ";
  if (cases.empty()) o << "none (read at run time)";
  for (size_t i = 0; i < cases.size(); ++i) o << (i ? ", " : "") << model_name(cases[i].model) << " " << cases[i].shininess;
  if (!cases.empty()) o << (runtime_loops ? "; other materials at run time" : "; no run-time loop");
  o << "\n";
  return o.str();
}

const char* precision_name(Precision p) {
  switch (p) {
    case Precision::Fast: return "fast";
    case Precision::PolyPow: return "poly-pow";
    case Precision::SchlickPow: return "schlick-pow";
    case Precision::HalfGBuffer: return "half-gbuffer";
    case Precision::Fp64: return "fp64";
    default: return "precise";
  }
}

bool parse_precision(const std::string& name, Precision* out) {
  for (Precision p : {Precision::Precise, Precision::Fast, Precision::PolyPow, Precision::SchlickPow,
                      Precision::HalfGBuffer, Precision::Fp64})
    if (name == precision_name(p)) {
      *out = p;
      return true;
    }
  return false;
}

bool precision_supported(const Context& context, Precision p, std::string* why) {
  if (p != Precision::Fp64 || context.limits().fp64) return true;
  if (why)
    *why = std::string("precision mode fp64 needs the OpenCL extension cl_khr_fp64 (double precision), which the "
                       "device \"") +
           context.info().platform + ": " + context.info().name +
           "\" lacks (CL_DEVICE_DOUBLE_FP_CONFIG is 0); the other modes compute in float32";
  return false;
}

KernelConfig kernel_config(const Scene& scene, const Context& context, Variant variant, Precision precision) {
  if (std::string why; !precision_supported(context, precision, &why)) throw Error(why);
  KernelConfig c;
  c.lanes = lanes_for(context);
  c.packets_per_item = context.is_cpu() ? kCpuPacketsPerItem : 1;
  c.rsqrt = rsqrt_from_environment();
  c.precision = precision;
  // The fp64 kernel reads every feature at run time: the general configuration, one build for
  // every scene.
  if (precision == Precision::Fp64) variant = Variant::General;
  c.variant = variant;
  // Every variant: a scene without gltf lights keeps the kernel it had before they existed.
  c.gltf = std::any_of(scene.lights.begin(), scene.lights.end(), [](const Light& l) {
    return l.falloff == Falloff::Gltf && l.type != LightType::Directional;
  });
  // The scene's custom models are in every variant: the general kernel has every built-in
  // feature and the scene's own models.
  for (const auto& entry : scene.models) c.custom_models.push_back(entry.first);
  if (c.custom_models.size() > size_t(MAX_CUSTOM_MODELS))
    throw InputError(scene.source, "models",
                     "expected at most " + std::to_string(MAX_CUSTOM_MODELS) + " custom models, got " +
                         std::to_string(c.custom_models.size()));
  c.custom_source = detail::custom_models_text(scene);
  if (variant == Variant::General) return c;  // every feature, shininess at run time

  c.phong = c.blinn_phong = c.cook_torrance = false;
  c.textures = c.two_textures = c.unlit = false;
  c.light_map = c.normal_map = c.bump_map = false;
  c.linear = c.clamp = c.mirror = false;
  c.point_lights = c.directional_lights = c.spot_lights = false;
  c.constant_attenuation = true;
  c.range = false;
  for (const Light& l : scene.lights) {
    if (l.type == LightType::Directional) {
      c.directional_lights = true;
      continue;
    }
    // A spot with cutoff 180 is shaded as a point light (renderer.cpp).
    (has_cone(l) ? c.spot_lights : c.point_lights) = true;
    c.constant_attenuation &= l.falloff == Falloff::Lecture && l.attenuation[1] == 0 && l.attenuation[2] == 0;
    c.range |= std::isfinite(l.range);
  }
  c.one_material = scene.materials.size() == 1;
  c.case_of.assign(scene.materials.size(), 0);
  c.runtime_loops = false;
  for (size_t k = 0; k < scene.materials.size(); ++k) {
    const Material& m = scene.materials[k];
    c.unlit |= !m.lit;
    const int model = m.lit ? kernel_model_id(scene, m) : int(SPEC_NONE);
    c.phong |= model == SPEC_PHONG;
    c.blinn_phong |= model == SPEC_BLINN_PHONG;
    c.cook_torrance |= model == SPEC_COOK_TORRANCE;
    // An unlit material applies no role (SPEC s.3): its maps are not sampled.
    c.light_map |= m.lit && m.light_map.texture >= 0;
    c.normal_map |= m.lit && m.normal_map.texture >= 0;
    c.bump_map |= m.lit && m.bump_map.texture >= 0;
    const int lm = m.lit ? m.light_map.texture : -1;
    const int nm = m.lit ? std::max(m.normal_map.texture, m.bump_map.texture) : -1;
    // The role textures' filters and wraps are compiled in as the colour textures' are (the bump
    // map's filter is not used: it always takes the bilinear footprint's derivatives).
    const bool bump = m.lit && m.bump_map.texture >= 0;
    const std::pair<int, bool> used[] = {{m.texture0, true}, {m.texture1, true}, {lm, true}, {nm, !bump}};
    for (const auto& [t, filtered] : used) {
      if (t < 0 || t >= int(scene.textures.size())) continue;
      const Texture& tex = scene.textures[size_t(t)];
      c.textures |= t == m.texture0 || t == m.texture1;
      c.linear |= tex.filter == Filter::Linear && filtered;
      c.clamp |= tex.wrap == Wrap::Clamp;
      c.mirror |= tex.wrap == Wrap::Mirror;
    }
    c.two_textures |= m.texture1 >= 0;  // tex1 alone is sampled in the second slot
    // An integer shininess up to the limit becomes a constant of its own loop (Phong and
    // Blinn-Phong; Cook-Torrance has no power). Materials sharing (model, shininess) share it.
    const double s = m.shininess;
    // A custom model's loop is a case of its own too (its shininess unused: 0), so that a scene
    // of custom materials compiles no run-time loop.
    const bool custom = model >= SPEC_CUSTOM;
    if (custom || ((model == SPEC_PHONG || model == SPEC_BLINN_PHONG) && s == std::floor(s) && s >= 0 &&
                   s <= kMaxConstantShininess)) {
      KernelConfig::ConstantCase cc{model, custom ? 0 : int(s), {}};
      if (custom)
        for (size_t j = 0; j < cc.params.size(); ++j) cc.params[j] = detail::to_float_clamped(m.params[j]);  // as the record holds it
      auto it = std::find(c.cases.begin(), c.cases.end(), cc);
      if (it == c.cases.end() && int(c.cases.size()) < kMaxCases) it = c.cases.insert(c.cases.end(), cc);
      if (it != c.cases.end()) c.case_of[k] = int(it - c.cases.begin()) + 1;
    }
    c.runtime_loops |= m.lit && c.case_of[k] == 0;
  }
  if (c.cases.empty()) c.runtime_loops = true;  // the kernel's switch needs a case to fall back on
  if (!c.point_lights && !c.spot_lights) c.constant_attenuation = false;  // nothing to say
  return c;
}

}  // namespace clshade
