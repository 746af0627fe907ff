#pragma once
// How a scene runs, kept apart from what it computes (SPEC's equations live in kernels/): the
// packet width and the features a scene uses, turned into the kernel's -D build options in one
// place (kernel_config.cpp). What is decided here is what a kernel variant depends on: a change
// of the scene that alters none of it (light positions, intensities and count, the eye, colours)
// needs no rebuild.
#include <array>
#include <string>
#include <vector>

#include "clshade/scene.hpp"

namespace clshade {

class Context;

// Specialised: the kernel holds only what the scene uses, and each material's integer shininess
// as a compile-time constant. General: one kernel for every scene on a device, shininess read at
// run time.
enum class Variant { Specialised, General };

// How exactly a kernel computes, a schedule choice apart from the scene's features (each mode's
// bound is in docs/MODEL.md and held by host/core/test_precision.cpp):
//  - Precise: the default; float32 within SPEC s.2's stated bound of the double reference.
//  - Fast: -cl-fast-relaxed-math and native_rsqrt (approximate reciprocals and square roots,
//    reassociation); SPEC's background and non-finite rules are kept (tested on the bits).
//  - PolyPow: the specular power by lower-degree log2 and exp2 polynomials.
//  - SchlickPow: the specular power by Schlick's rational approximation x / (s - s x + x).
// The two pow modes replace every specular power, the constant integer ones included.
//  - HalfGBuffer: the position, normal and uv planes read as half (vload_half): 20 of the 60
//    bytes per pixel instead of 40. Renderer::shade(GBuffer) rounds the float planes to half
//    on the host (float_to_half); a DeviceGBuffer's planes must then hold halves. Half keeps 11
//    bits: positions beyond 2048 from the origin have no fraction, 65520 and beyond become
//    infinite (background); unfit for large worlds.
//  - Fp64: SPEC s.1 in double (kernels/shade_fp64.cl, -DFP64=1), written as the reference
//    (host/tools/reference.cpp) computes it, one pixel at a time, the result rounded to float once;
//    for devices with cl_khr_fp64 (elsewhere kernel_config() and Renderer throw Error). It
//    measures what float32 costs in accuracy: its error against the reference is only what the
//    float inputs (G-buffer planes, the scene's parameters as the host's float arrays hold them)
//    and the final rounding leave: typically 1e-7 relative, up to some 5e-6 in highlights lit by
//    a directional light, whose direction is a float (precision_bound: 1e-5). Slow: scalar,
//    every light at every pixel (no culling, so no light cutoff), and no specialisation (one
//    kernel for every scene; the variant does not apply).
enum class Precision { Precise, Fast, PolyPow, SchlickPow, HalfGBuffer, Fp64 };
// "precise", "fast", "poly-pow", "schlick-pow", "half-gbuffer", "fp64"
const char* precision_name(Precision p);
// The mode of a name as precision_name() gives it; false for an unknown name.
bool parse_precision(const std::string& name, Precision* out);
// Whether `context`'s device can run mode `p` (every mode but fp64 runs everywhere; fp64 needs
// cl_khr_fp64, DeviceLimits::fp64). Where it cannot and `why` is given, *why says so, naming the
// device and the missing extension.
bool precision_supported(const Context& context, Precision p, std::string* why = nullptr);

// The largest integer shininess compiled as a constant: (1 - t)^s by repeated squaring costs
// about log2(s) multiplies, against some 25 operations for the run-time power; above this the
// run-time power is taken (docs/PERFORMANCE.md).
constexpr int kMaxConstantShininess = 4096;

// How the G-buffer's surface is stored, besides today's float planes (kernels/gbuffer.cl). A
// renderer's layout is fixed when it is made (Renderer(context, scene, config)); every G-buffer
// it shades is in that layout.
struct GBufferLayout {
  // Normals in two channels, octahedral encoding (octahedral_encode, gbuffer.hpp): the nx and ny
  // planes hold the pair, nz is not read (it may be empty or null). The encoding has no zero
  // normal: a background pixel has a non-finite position or pair (octahedral_encode gives NaN).
  bool octahedral_normals = false;
  // Three interleaved half-float RGBA targets, as a deferred renderer's render targets hold
  // them (DeviceGBuffer only): `px` the position target (x, y, z; a not read), `nx` the normal
  // target (x, y, z, or the octahedral pair in x, y), `u0` the uv target (u0, v0, u1, v1), each
  // width * height * 4 halves; the other planes are not read and may be null. Half keeps 11
  // bits, as the half-gbuffer precision mode: positions past 2048 from the origin have no
  // fraction (Precision::HalfGBuffer).
  bool interleaved_half = false;
  // Where P comes from (kernels/gbuffer.cl), with float planes (not with interleaved targets,
  // nor in the half-gbuffer and fp64 modes):
  //  - Planes: px, py, pz.
  //  - Depth: SPEC s.5's depth Z, the distance from the eye along the camera's forward axis, with
  //    the scene's top-level `camera`: P = E + Z r / (r . f), r the ray through the pixel's centre
  //    (camera.hpp), rebuilt in the kernel. A host GBuffer gives it in `depth`, a DeviceGBuffer
  //    in `px`; py and pz are not read. Background: a depth that is not finite or >= 1e10.
  //  - DepthNDC: the depth buffer's value d with an inverse view-projection matrix
  //    (Renderer::set_inverse_view_projection), the game engines' form: P is the matrix times
  //    (2 (x + 0.5) / W - 1, 1 - 2 (y + 0.5) / H, d, 1), divided by its w, evaluated in float
  //    pairs so that a w that nearly cancels far from the camera keeps float's accuracy. Same
  //    planes as Depth. Background: a d that is not finite (or a zero normal, as always).
  enum class Position { Planes, Depth, DepthNDC };
  Position position = Position::Planes;
  bool operator==(const GBufferLayout&) const = default;
};

constexpr int kMaxPacketsPerItem = 1024;  // KernelConfig::packets_per_item's largest

struct KernelConfig {
  int lanes = 16;  // pixels per packet, in OpenCL vector types: 1 (GPU), 2, 4, 8 or 16
  // Packets per work-item, one after the other (kernels/entry.cl): 32 on a CPU, in work-groups of
  // one item; 1 on a GPU. Any value from 1 gives the same image.
  int packets_per_item = 1;
  Variant variant = Variant::General;
  // How light directions take 1/sqrt (kernels/numerics.cl's RSQRT_METHOD): a square root and a
  // division on the divider (the default); Newton-Raphson on the FMA pipes; or the AVX-512
  // estimate and one Newton step (the divider where the target lacks AVX-512), for CPUs whose
  // divider is slow. CLSHADE_RSQRT=divider|newton|estimate sets it.
  enum class Rsqrt { Divider, Newton, Estimate };
  Rsqrt rsqrt = Rsqrt::Divider;
  Precision precision = Precision::Precise;
  GBufferLayout layout;  // kept through update() and set_lights(), like lanes

  // Features the scene uses; a kernel leaves out what is false. Nearest filtering and repeat
  // wrapping are the base that the others select from.
  bool phong = true, blinn_phong = true, cook_torrance = true;  // used with a non-zero ks
  bool textures = true;       // any material samples a texture
  bool two_textures = true;   // any material samples texture1
  bool linear = true;         // any sampled texture filters bilinearly
  bool clamp = true, mirror = true;
  bool unlit = true;          // any material has lit = false
  // SPEC s.3's roles that some lit material uses; the normal and bump maps read the G-buffer's
  // tangent planes. Off, a kernel's build options do not name them (a scene without roles
  // builds the kernel it built before they existed).
  bool light_map = true, normal_map = true, bump_map = true;
  bool tangents() const { return normal_map || bump_map; }
  bool point_lights = true, directional_lights = true, spot_lights = true;  // light types present
  bool constant_attenuation = false;  // every point and spot light has c2 = c3 = 0
  bool range = true;                  // some point or spot light has a range (SPEC s.1's window)
  // Some point or spot light has falloff "gltf" (SPEC s.1), in every variant: without one the
  // kernel is the lecture's alone.
  bool gltf = false;
  bool one_material = false;          // the scene has one material: no per-lane gathers
  // Specialised (model, shininess) pairs: material k of the scene takes loop `case_of[k]`
  // (0: the run-time loop), case i >= 1 being cases[i - 1]. Phong and Blinn-Phong only.
  struct ConstantCase {
    int model = 0;      // 1 Phong, 2 Blinn-Phong, SPEC_CUSTOM + k (kernels/layout.h's SPEC_ ids)
    int shininess = 0;  // 0 .. kMaxConstantShininess (0 for a custom model)
    std::array<float, kMaxModelParams> params{};  // a custom model's parameters, as the kernel reads them
    bool operator==(const ConstantCase&) const = default;
  };
  std::vector<ConstantCase> cases;
  std::vector<int> case_of;  // per material; empty in the general variant
  // Some lit material takes a run-time loop (case 0: Cook-Torrance, no specular term, a
  // shininess that is no integer up to the limit, a ninth pair); where none does, those loops are
  // compiled out (-DRUNTIME_LOOPS=0). Unlit materials run no light loop.
  bool runtime_loops = true;
  // The scene's custom shading models (docs/CUSTOM-MODELS.md), in name order: model k is the
  // kernel's SPEC_CUSTOM + k in both variants. Their text (custom_source) takes model.cl's
  // marker line in the program, and its hash is a build option (CUSTOM_HASH), so that an edit
  // of a model rebuilds and two models never share a program. Empty: the kernel of a scene
  // without custom models, its options and source unchanged.
  std::vector<std::string> custom_models;
  std::string custom_source;

  std::string build_options() const;  // "-DLANES=16 -DHAS_PHONG=1 ..."
  std::string describe() const;       // what was decided, one line per item, for --stats
};

// The configuration for `scene` on `context`'s device: packet width from the device (its
// preferred float vector width on a CPU, 1 on a GPU; CLSHADE_LANES overrides), features from
// the scene. The general variant keeps every feature and reads shininess at run time. The fp64
// mode takes the general configuration whatever `variant` (its kernel reads every feature at
// run time), and throws Error where the device lacks cl_khr_fp64 (precision_supported).
KernelConfig kernel_config(const Scene& scene, const Context& context, Variant variant = Variant::Specialised,
                           Precision precision = Precision::Precise);

// The specular model id the kernel shades material m with (kernels/brdf.cl's SPEC_ ids): 0 (none)
// where ks = 0, whose specular term adds nothing.
int kernel_model_id(const Material& m);
// The same within its scene: a custom model's id is SPEC_CUSTOM + its index among scene.models
// (name order), whatever ks (the model gives the light's whole colour).
int kernel_model_id(const Scene& scene, const Material& m);

}  // namespace clshade
