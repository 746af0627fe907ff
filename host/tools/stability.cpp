// The stability catalogue's runner (stability.hpp): a case shaded on a device and judged
// against the double reference by its bound and the precision mode's; the denormal probe.
#include "clshade/stability.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "clshade/context.hpp"
#include "clshade/judge.hpp"
#include "clshade/opencl.hpp"
#include "clshade/reference.hpp"
#include "clshade/renderer.hpp"
#include "stability_build.hpp"

namespace clshade {

using catalogue::kAbs;
using catalogue::kRel;

PrecisionBound precision_bound(Precision p) {
  // host/core/test_precision.cpp argues each figure.
  switch (p) {
    case Precision::Fast: return {2e-4, 1e-5, 0, false};
    case Precision::PolyPow: return {kRel, kAbs, 1e-5, true};
    case Precision::SchlickPow: return {kRel, kAbs, 0.21, true};
    // The double kernel's error is its float inputs' (the directions of directional lights in
    // highlights, above all) and its final rounding.
    case Precision::Fp64: return {1e-5, 6e-8, 0, true};
    default: return {kRel, kAbs, 0, true};  // precise, and half-gbuffer against half-rounded inputs
  }
}

// Each light's intensity times its largest f_att: 1 under the lecture's falloff, 1e4 under glTF's
// (1 / max(d^2, 1e-4)), whose light a pixel 0.01 from it takes at that strength.
double specular_sum(const Scene& s) {
  double ks = 0, ip = 0;
  for (const Material& m : s.materials)
    for (double v : m.ks) ks = std::max(ks, v);
  for (const Light& l : s.lights)
    ip += std::max({l.intensity[0], l.intensity[1], l.intensity[2]}) *
          (l.falloff == Falloff::Gltf && l.type != LightType::Directional ? 1e4 : 1.0);
  return ks * ip;
}

StabilityResult run_stability_case(Context& context, const StabilityCase& c, Variant variant, Precision precision) {
  StabilityResult res;
  res.id = c.id;
  res.name = c.name;
  res.variant = variant;
  res.precision = precision;
  const GBuffer& g = c.gbuffer;
  res.pixels = g.pixels();
  Renderer renderer(context, c.scene, kernel_config(c.scene, context, variant, precision));
  Image k(g.width, g.height);
  std::fill(k.rgba.begin(), k.rgba.end(), NAN);  // every pixel must be written
  renderer.shade(g, k);

  std::vector<std::uint8_t> near;
  std::vector<double> sizes, jumps;
  ReferenceOptions opt;
  opt.near_discontinuity = &near;
  opt.term_size = &sizes;
  opt.jump = &jumps;
  const bool half = precision == Precision::HalfGBuffer;
  const ImageD ref = half ? reference_shade(c.scene, rounded_to_half(g), opt) : reference_shade(c.scene, g, opt);

  // The case's coefficients with what the mode adds to the stated ones.
  const PrecisionBound mb = precision_bound(precision);
  Bound bound;
  bound.relative = c.relative + (mb.relative - kStatedRelative);
  bound.absolute = c.absolute + (mb.absolute - kStatedAbsolute);
  bound.extra = mb.per_light * specular_sum(c.scene);
  bound.absolute_pixel = &c.absolute_pixel;
  JudgeInputs inputs;
  if (c.skip_near) inputs.near = &near;
  inputs.jumps = &jumps;
  inputs.sizes = &sizes;
  // A mode that does not promise finite results (fast) is judged on its finite pixels, and its
  // non-finite ones are counted.
  inputs.finite_required = mb.finite;
  if (std::getenv("CLSHADE_STABILITY_DEBUG")) inputs.log_over = stderr;
  const Judgement j = judge_image(ref, k, bound, inputs);
  res.max_abs = j.max_abs;
  res.max_rel = j.max_rel_own;
  res.worst_ratio = j.worst_ratio;
  res.worst_error = j.worst_error;
  res.worst_bound = j.worst_bound;
  res.checked = j.checked;
  res.skipped = j.skipped;
  res.nonfinite = j.nonfinite;
  res.alpha_wrong = j.alpha_wrong;
  res.pass = j.pass;
  if (precision == Precision::Fast && !c.fast_math_domain) {
    res.judged = false;
    res.pass = true;  // reported, not judged
  }
  return res;
}

std::string DenormalProbe::describe() const {
  std::string s = std::string("CL_FP_DENORM ") + (reported ? "reported" : "not reported") +
                  "; a denormal (1e-40f) is " + (kept_default ? "kept" : "flushed to 0") +
                  " by default and " + (kept_daz ? "kept" : "flushed to 0") + " with -cl-denorms-are-zero";
  return s;
}

DenormalProbe probe_denormals(Context& context) {
  DenormalProbe p;
  cl_device_fp_config fp = 0;
  check(context.device().getInfo(CL_DEVICE_SINGLE_FP_CONFIG, &fp), "clGetDeviceInfo(CL_DEVICE_SINGLE_FP_CONFIG)");
  p.reported = (fp & CL_FP_DENORM) != 0;
  static const char* source =
      "__kernel void probe(__global const float* in, __global float* out) {\n"
      "  const float x = in[0];\n"
      "  out[0] = x * in[1];\n"
      "  out[1] = x == 0.0f ? 1.0f : 0.0f;\n"
      "  out[2] = (x + x) * 0.5f;\n"
      "}\n";
  for (int daz = 0; daz < 2; ++daz) {
    cl_int err = CL_SUCCESS;
    cl::Program program(context.context(), std::string(source), false, &err);
    check(err, "clCreateProgramWithSource(denormal probe)");
    const int built = program.build(std::vector<cl::Device>{context.device()},
                                    daz ? "-cl-std=CL1.2 -cl-denorms-are-zero" : "-cl-std=CL1.2");
    check(built, "clBuildProgram(denormal probe)");
    cl::Kernel kernel(program, "probe", &err);
    check(err, "clCreateKernel(probe)");
    const float in[2] = {1e-40f, 1.0f};
    float out[3] = {-1, -1, -1};
    cl::Buffer bin(context.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof in, const_cast<float*>(in), &err);
    check(err, "clCreateBuffer(probe in)");
    cl::Buffer bout(context.context(), CL_MEM_WRITE_ONLY, sizeof out, nullptr, &err);
    check(err, "clCreateBuffer(probe out)");
    check(kernel.setArg(0, bin), "clSetKernelArg(probe, 0)");
    check(kernel.setArg(1, bout), "clSetKernelArg(probe, 1)");
    const cl::CommandQueue& q = context.queue();
    check(q.enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(1), cl::NullRange), "clEnqueueNDRangeKernel(probe)");
    check(q.enqueueReadBuffer(bout, CL_TRUE, 0, sizeof out, out), "clEnqueueReadBuffer(probe)");
    const bool kept = out[0] == in[0] && out[1] == 0.0f && out[2] == in[0];
    (daz ? p.kept_daz : p.kept_default) = kept;
  }
  return p;
}

}  // namespace clshade
