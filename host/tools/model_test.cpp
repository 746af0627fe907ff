// The harness of a user's shading model (model_test.hpp, docs/CUSTOM-MODELS.md).
//
// The reference of a custom model is the model itself compiled in double: the fp64 kernel built
// with the same source (kernels/model.cl), which reads the same float inputs as the float
// kernel, so their difference is the float kernel's arithmetic alone. The bound is the stated
// one (judge.hpp), |kernel - reference| <= 2e-5 |reference| + 1e-6 size per channel, with the
// catalogue's own coefficients on its stiff cases where they are larger. `size` is the pixel's
// terms without their cosines as the host reference gives them for any material (Ia ka T +
// sum of f_att Ip (kd T + ks)), plus the model's own value (the double build's |pixel|): the
// model's value takes the place of a built-in model's S (docs/DECISIONS.md).
#include "clshade/model_test.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "clshade/context.hpp"
#include "clshade/error.hpp"
#include "clshade/judge.hpp"
#include "clshade/reference.hpp"
#include "clshade/renderer.hpp"
#include "clshade/stability.hpp"
#include "stability_build.hpp"

namespace clshade {
namespace {

using catalogue::Rng;

struct Case {
  std::string id, name;
  Scene scene;
  GBuffer gbuffer;
  double relative = kStatedRelative, absolute = kStatedAbsolute;
  std::vector<double> absolute_pixel;
  bool skip_near = true;
};

std::vector<Material> custom_materials(const Scene& s) {
  std::vector<Material> out;
  for (const Material& m : s.materials)
    if (m.specular == SpecularModel::Custom) out.push_back(m);
  return out;
}

// The stiff cases get lights of zero intensity of every type (a point light with distance
// attenuation, a directional light, a spot), which add exactly 0 to a finite model: every stiff
// case then has the same specialised kernel, one build for all of them.
void add_silent_lights(Scene& s) {
  s.lights.push_back(catalogue::point({1, 2, 3}, {1, 0.1, 0.01}, {0, 0, 0}));
  s.lights.push_back(catalogue::directional({0.3, -1, -0.5}, {0, 0, 0}));
  Light spot = catalogue::point({0, 0, 4}, {1, 0.1, 0}, {0, 0, 0});
  spot.type = LightType::Spot;
  spot.direction = {0, 0, -1};
  spot.cutoff_deg = 40;
  s.lights.push_back(spot);
}

// A catalogue case with the scene's custom materials in place of its own (pixel k's material
// index i becomes i mod their count), the scene's models and textures.
Case from_catalogue(const StabilityCase& c, const Scene& user, const std::vector<Material>& customs) {
  Case k;
  k.id = "stiff " + c.id;
  k.name = c.name;
  k.scene = c.scene;
  k.scene.materials = customs;
  k.scene.models = user.models;
  k.scene.textures = user.textures;
  k.scene.source = user.source;
  add_silent_lights(k.scene);
  k.gbuffer = c.gbuffer;
  for (int& m : k.gbuffer.material)
    if (m >= 0) m = int(std::size_t(m) % customs.size());
  k.relative = c.relative;
  k.absolute = c.absolute;
  k.absolute_pixel = c.absolute_pixel;
  k.skip_near = c.skip_near;
  return k;
}

// L + V near zero: a back face seen from behind (n.V < 0) lit from the front (n.L > 0), the light
// almost straight opposite the eye, |L + V| from 0.3 down to 1e-3.
Case opposite_light(const Scene& user, const std::vector<Material>& customs) {
  Case k;
  k.id = "stiff L+V";
  k.name = "L + V near 0: a back face lit from the front, |L + V| = 0.3 .. 1e-3";
  Scene s = catalogue::base_scene({0, 0, 0});
  s.models = user.models;
  s.textures = user.textures;
  s.source = user.source;
  s.materials = customs;
  // The eye below the surface (z < 0), at 60 degrees from -n; lights above, mirrored through P
  // so that L = -V, then turned by e.
  const double a = 60 * std::acos(-1.0) / 180;
  s.eye = {4 * std::sin(a), 0, -4 * std::cos(a)};
  catalogue::Pixels px;
  for (double e : {0.3, 0.1, 3e-2, 1e-2, 3e-3, 1e-3})
    s.lights.push_back(catalogue::point({-5 * std::sin(a - e), 0.0, 5 * std::cos(a - e)}));
  add_silent_lights(s);
  for (std::size_t m = 0; m < customs.size(); ++m)
    for (Vec3 n : {Vec3{0, 0, 1}, Vec3{0.01, 0, 1}, Vec3{0, 0.02, 1}}) px.add({0, 0, 0}, n, int(m));
  k.scene = s;
  k.gbuffer = px.gbuffer();
  return k;
}

// A parameter drawn from its declared range (an integer one among its integers).
double draw(Rng& r, const ModelParam& p) {
  if (p.integer) {
    const double lo = std::ceil(p.lo), hi = std::floor(p.hi);
    if (hi < lo) return lo;
    return lo + std::floor(r.uniform(0, 1) * (hi - lo + 1 - 1e-9));
  }
  return r.uniform(p.lo, p.hi);
}

// A random scene of the catalogue with custom materials: its models, kd, ks, textures and
// lights as drawn, each parameter from its range.
Case random_case(const StabilityCase& c, const Scene& user, const std::vector<std::string>& models, Rng& r,
                 int number) {
  Case k;
  k.id = "random " + std::to_string(number);
  k.name = "random scene: " + std::to_string(c.scene.lights.size()) + " lights, " +
           std::to_string(c.scene.materials.size()) + " materials";
  k.scene = c.scene;
  k.scene.models = user.models;
  k.scene.source = user.source;
  for (Material& m : k.scene.materials) {
    m.specular = SpecularModel::Custom;
    m.model = models[std::size_t(r.integer(0, int(models.size()) - 1))];
    m.params = {};
    const std::vector<ModelParam>& declared = user.models.at(m.model).params;
    for (std::size_t j = 0; j < declared.size(); ++j) m.params[j] = draw(r, declared[j]);
  }
  k.gbuffer = c.gbuffer;
  return k;
}

Image shade(Context& context, const Scene& scene, const GBuffer& g, Variant variant, Precision precision) {
  Renderer renderer(context, scene, kernel_config(scene, context, variant, precision));
  Image out(g.width, g.height);
  std::fill(out.rgba.begin(), out.rgba.end(), NAN);  // every pixel must be written
  renderer.shade(g, out);
  return out;
}

ModelCaseResult judged(const Case& c, Variant variant, const char* reference, const ImageD& ref, const Image& k,
                       const std::vector<std::uint8_t>& near, const std::vector<double>& jumps,
                       const std::vector<double>& sizes) {
  Bound bound;
  bound.relative = c.relative;
  bound.absolute = c.absolute;
  bound.absolute_pixel = c.absolute_pixel.empty() ? nullptr : &c.absolute_pixel;
  JudgeInputs in;
  if (c.skip_near) in.near = &near;
  in.jumps = &jumps;
  in.sizes = &sizes;
  const Judgement j = judge_image(ref, k, bound, in);
  ModelCaseResult r;
  r.id = c.id;
  r.name = c.name;
  r.variant = variant;
  r.reference = reference;
  r.worst_ratio = j.worst_ratio;
  r.worst_error = j.worst_error;
  r.worst_bound = j.worst_bound;
  r.worst_pixel = j.worst_pixel;
  r.worst_channel = j.worst_channel;
  r.width = c.gbuffer.width;
  r.pixels = j.pixels;
  r.checked = j.checked;
  r.skipped = j.skipped;
  r.nonfinite = j.nonfinite;
  r.pass = j.pass;
  return r;
}

// A result for a double build that is not finite at a surface pixel: the model broke SPEC's
// rule (finite values for finite inputs) in double already.
ModelCaseResult nonfinite_reference(const Case& c, std::size_t pixel, int channel) {
  ModelCaseResult r;
  r.id = c.id;
  r.name = c.name;
  r.variant = Variant::General;
  r.reference = "double build (not finite)";
  r.worst_ratio = INFINITY;
  r.worst_pixel = pixel;
  r.worst_channel = channel;
  r.width = c.gbuffer.width;
  r.pixels = c.gbuffer.pixels();
  r.nonfinite = 1;
  r.pass = false;
  return r;
}

void run_case(Context& context, const Case& c, const ModelTestOptions& o, ModelTestReport& report) {
  auto emit = [&](const ModelCaseResult& r) {
    if (o.log) {
      std::fprintf(o.log, "%s\n", r.line().c_str());
      std::fflush(o.log);
    }
    report.pass &= r.pass;
    report.cases.push_back(r);
  };
  const GBuffer& g = c.gbuffer;
  const ImageD ref = to_double(shade(context, c.scene, g, Variant::General, Precision::Fp64));
  // The double build's own values: surface pixels (alpha 1) must be finite.
  for (std::size_t i = 0; i < g.pixels(); ++i)
    for (int ch = 0; ch < 3; ++ch)
      if (ref.rgba[4 * i + 3] == 1 && !std::isfinite(ref.rgba[4 * i + std::size_t(ch)])) {
        emit(nonfinite_reference(c, i, ch));
        return;
      }
  // Sizes and discontinuity flags from the host reference (the model's value left out), the
  // model's value added from the double build.
  // Sized here as reference_shade() sizes them, so that the loop below reads what it wrote.
  std::vector<std::uint8_t> near(g.pixels());
  std::vector<double> sizes(3 * g.pixels()), jumps(g.pixels());
  ReferenceOptions ro;
  ro.custom_sizes_only = true;
  ro.near_discontinuity = &near;
  ro.term_size = &sizes;
  ro.jump = &jumps;
  (void)reference_shade(c.scene, g, ro);
  for (std::size_t i = 0; i < g.pixels(); ++i) {
    double most = 0;
    for (int ch = 0; ch < 3; ++ch) {
      const double v = std::fabs(ref.rgba[4 * i + std::size_t(ch)]);
      sizes[3 * i + std::size_t(ch)] += v;
      most = std::max(most, v);
    }
    // A jump the host cannot weigh (the model's value at a terminator, a light at the point) is
    // at most the pixel's whole value.
    if (!std::isfinite(jumps[i])) jumps[i] = most;
  }
  for (Variant v : o.variants) emit(judged(c, v, "double build", ref, shade(context, c.scene, g, v, Precision::Precise), near, jumps, sizes));

  if (!o.twins) return;
  for (const auto& [name, model] : c.scene.models)
    if (!o.twins->count(name)) return;  // every model of the case needs its twin
  ReferenceOptions to;
  to.twins = o.twins;
  std::vector<std::uint8_t> tnear;
  std::vector<double> tsizes, tjumps;
  to.near_discontinuity = &tnear;
  to.term_size = &tsizes;
  to.jump = &tjumps;
  const ImageD twin = reference_shade(c.scene, g, to);
  emit(judged(c, o.variants.empty() ? Variant::General : o.variants.front(), "twin", twin,
              shade(context, c.scene, g, o.variants.empty() ? Variant::General : o.variants.front(), Precision::Precise),
              tnear, tjumps, tsizes));
}

}  // namespace

std::string ModelCaseResult::line() const {
  char text[512];
  const int w = std::max(1, width);
  const char* channel = worst_channel == 0 ? "R" : worst_channel == 1 ? "G" : "B";
  if (std::isinf(worst_ratio))
    std::snprintf(text, sizeof text, "%-12s %-11s %-13s non-finite value at pixel (%zu, %zu) %s  FAIL  %s", id.c_str(),
                  variant == Variant::General ? "general" : "specialised", reference.c_str(), worst_pixel % std::size_t(w),
                  worst_pixel / std::size_t(w), channel, name.c_str());
  else
    std::snprintf(text, sizeof text,
                  "%-12s %-11s %-13s worst %.3g of its bound (error %.3g, bound %.3g) at pixel (%zu, %zu) %s  %s  %s",
                  id.c_str(), variant == Variant::General ? "general" : "specialised", reference.c_str(), worst_ratio,
                  worst_error, worst_bound, worst_pixel % std::size_t(w), worst_pixel / std::size_t(w), channel,
                  pass ? "pass" : "FAIL", name.c_str());
  return text;
}

std::uint64_t fresh_model_seed() {
  std::random_device rd;
  for (;;) {
    const std::uint64_t s = (std::uint64_t(rd()) << 32) ^ rd();
    if (s != 0) return s;
  }
}

ModelTestReport test_model(Context& context, const Scene& scene, const GBuffer* gbuffer, const ModelTestOptions& o) {
  const std::vector<Material> customs = custom_materials(scene);
  if (customs.empty())
    throw InputError(scene.source, "materials",
                     "no material has \"specular\": \"custom\": test-model tests a scene's custom models");
  validate_scene(scene);
  if (std::string why; !precision_supported(context, Precision::Fp64, &why))
    throw Error("test-model compares the model with its double build: " + why);
  ModelTestReport report;
  report.seed = o.seed ? o.seed : fresh_model_seed();
  std::vector<std::string> models;
  for (const Material& m : customs)
    if (std::find(models.begin(), models.end(), m.model) == models.end()) models.push_back(m.model);

  if (o.scene && gbuffer) {
    Case c;
    c.id = "scene";
    c.name = "the scene's own frame, " + std::to_string(gbuffer->width) + "x" + std::to_string(gbuffer->height);
    c.scene = scene;
    c.gbuffer = *gbuffer;
    run_case(context, c, o, report);
  }
  if (o.random > 0) {
    Rng r(report.seed ^ 0x6d6f64656cull);
    const std::vector<StabilityCase> random = random_stability_cases(report.seed, o.random);
    for (std::size_t i = 0; i < random.size(); ++i)
      run_case(context, random_case(random[i], scene, models, r, int(i) + 1), o, report);
  }
  if (o.stiff) {
    // Grazing light, lights at the point and far away, normals of extreme length, positions far
    // from the origin, 10,000 lights, a grazing eye; and L + V near 0.
    for (const StabilityCase& c : stability_catalogue()) {
      const std::string& id = c.id;
      const bool wanted = id == "1" || id[0] == '3' || id == "4" || id[0] == '5' || id == "6b" || id == "6c" ||
                          id == "8b";
      if (wanted) run_case(context, from_catalogue(c, scene, customs), o, report);
    }
    run_case(context, opposite_light(scene, customs), o, report);
  }
  return report;
}

}  // namespace clshade
