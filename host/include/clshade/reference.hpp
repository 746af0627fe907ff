#pragma once
// The scalar reference: SPEC section 1 in double precision, written for clarity, sharing no code
// with the kernels. Tests and benchmarks use it as the oracle.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "clshade/gbuffer.hpp"
#include "clshade/image.hpp"
#include "clshade/scene.hpp"

namespace clshade {

// One light's inputs of a custom model (SPEC s.1, docs/CUSTOM-MODELS.md), in double: unit n, L
// and V, n.L (> 0 where the model is called) and n.V, kd T, ks, the material's parameters.
struct ModelInputs {
  Vec3 n, L, V;
  double nL = 0, nV = 0;
  Vec3 kdT, ks;
  std::array<double, kMaxModelParams> p{};
};
// A C++ double twin of a custom model: the light's colour per unit of f_att Ip, written apart
// from the model's OpenCL source, as an independent reference.
using ModelTwin = std::function<Vec3(const ModelInputs&)>;

struct ReferenceOptions {
  // Custom models this reference evaluates, by model name. A lit custom material whose model
  // has no twin here is an InputError (its reference is the model's double build: the fp64
  // kernel, clshade test-model), unless `custom_sizes_only`: then its pixels are NaN, and only
  // their term sizes (below, without the model's value) and discontinuity flags are given.
  const std::map<std::string, ModelTwin>* twins = nullptr;
  bool custom_sizes_only = false;

  // When set, each pixel gets 1 where its value is discontinuous in its inputs within a small
  // margin (a light at the terminator with a specular term, a spot cone's edge, L + V near 0):
  // there float32 and double may legitimately pick different sides. Tests skip those pixels.
  std::vector<uint8_t>* near_discontinuity = nullptr;
  double margin = 1e-4;
  // When set, each pixel gets 3 values (R, G, B): the sum of its terms' sizes without their
  // cosines, Ia ka T + sum over lights of a Ip (kd T + ks (1 + S)) (a the light's attenuation,
  // window and cone; S at most 1 for Phong and Blinn-Phong, Cook-Torrance's own), the highlights
  // of Blinn-Phong and Cook-Torrance weighted up by their halfway vector's conditioning where L
  // and V nearly oppose (reference.cpp, halfway_sensitivity): what a float evaluation's absolute
  // error is relative to, pixel by pixel (the stated bound, judge.hpp).
  std::vector<double>* term_size = nullptr;
  // When set, each pixel gets the largest change its value could make across the
  // discontinuities within `margin` (0 where there are none): with near_discontinuity's flag,
  // a test can skip only the pixels whose jump could pass its bound.
  std::vector<double>* jump = nullptr;
};

// Shades every pixel of the G-buffer. Where the G-buffer has a depth plane and the scene a
// top-level camera (SPEC s.5), P is rebuilt from the depth in double (px, py, pz are not read),
// so that the float positions positions_from_depth() gives the kernels are checked too. A
// depth-only G-buffer without a scene camera is an InputError naming `camera`.
ImageD reference_shade(const Scene& scene, const GBuffer& gbuffer, const ReferenceOptions& options = {});

// One texture's colour (RGBA) at (u, v) by SPEC s.3, in double except the nearest filter's texel
// index (float32, as SPEC s.2 asks). Exposed for the texture tests.
std::array<double, 4> reference_sample(const Texture& texture, float u, float v);

}  // namespace clshade
