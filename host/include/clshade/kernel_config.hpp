#pragma once
// How a scene runs, kept apart from what it computes (SPEC's equations live in kernels/): the
// packet width, the precision mode and the features a scene uses, turned into the kernel's -D
// build options in one place.
#include <string>

#include "clshade/scene.hpp"

namespace clshade {

class Context;

struct KernelConfig {
  int lanes = 16;  // pixels per work-item, in OpenCL vector types: 1 (GPU), 2, 4, 8 or 16

  // Features the scene uses; a kernel leaves out what is false. Light types need no switch
  // (a type's loop is empty when the scene has none), nor do nearest filtering and repeat
  // wrapping (they are the base that the others select from).
  bool phong = true, blinn_phong = true, cook_torrance = true;  // used with a non-zero ks
  bool textures = true;       // any material samples a texture
  bool two_textures = true;   // any material samples texture1
  bool linear = true;         // any sampled texture filters bilinearly
  bool clamp = true, mirror = true;
  bool unlit = true;          // any material has lit = false

  std::string build_options() const;  // "-DLANES=16 -DHAS_PHONG=1 ..."
};

// The configuration for `scene` on `context`'s device: packet width from the device (its
// preferred float vector width on a CPU, 1 on a GPU; CLSHADE_LANES overrides), features from
// the scene.
KernelConfig kernel_config(const Scene& scene, const Context& context);

}  // namespace clshade
