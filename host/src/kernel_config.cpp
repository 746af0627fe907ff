#include "clshade/kernel_config.hpp"

#include <cstdlib>
#include <sstream>

#include "clshade/context.hpp"
#include "clshade/error.hpp"

namespace clshade {
namespace {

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

}  // namespace

std::string KernelConfig::describe() const { return build_options(); }

std::string KernelConfig::build_options() const {
  std::ostringstream o;
  o << "-cl-std=CL1.2 -DLANES=" << lanes << " -DHAS_PHONG=" << phong << " -DHAS_BLINN_PHONG=" << blinn_phong
    << " -DHAS_COOK_TORRANCE=" << cook_torrance << " -DHAS_TEXTURES=" << textures
    << " -DHAS_TWO_TEXTURES=" << two_textures << " -DHAS_LINEAR=" << linear << " -DHAS_CLAMP=" << clamp
    << " -DHAS_MIRROR=" << mirror << " -DHAS_UNLIT=" << unlit;
  return o.str();
}

KernelConfig kernel_config(const Scene& scene, const Context& context, Variant variant) {
  KernelConfig c;
  c.lanes = lanes_for(context);
  c.variant = variant;
  if (variant == Variant::General) return c;
  c.phong = c.blinn_phong = c.cook_torrance = false;
  c.textures = c.two_textures = c.unlit = false;
  c.linear = c.clamp = c.mirror = false;
  for (const auto& m : scene.materials) {
    c.unlit |= !m.lit;
    if (m.lit && m.ks != Vec3{0, 0, 0}) {  // ks = 0 makes any specular model add nothing
      c.phong |= m.specular == SpecularModel::Phong;
      c.blinn_phong |= m.specular == SpecularModel::BlinnPhong;
      c.cook_torrance |= m.specular == SpecularModel::CookTorrance;
    }
    for (int t : {m.texture0, m.texture1}) {
      if (t < 0 || t >= int(scene.textures.size())) continue;
      const Texture& tex = scene.textures[size_t(t)];
      c.textures = true;
      c.linear |= tex.filter == Filter::Linear;
      c.clamp |= tex.wrap == Wrap::Clamp;
      c.mirror |= tex.wrap == Wrap::Mirror;
    }
    c.two_textures |= m.texture1 >= 0;  // tex1 alone is sampled in the second slot
  }
  return c;
}

}  // namespace clshade
