// Renderer uploads checked through frames: positions far from the origin keep the low parts of
// their hi + lo float pairs.
#include "common.hpp"

namespace clshade::test {
namespace {

// Far from the origin the eye and the lights are sent as float pairs (hi + lo) and their low
// parts matter: lights at fractional positions 1e5 from the origin, moved a few times, agree.
// (GCC 12.2 once dropped the low parts of y and z in the renderer's upload.)
TEST(FrameLoop, FarFromOriginLowPartsKept) {
  Random r("FrameFar");
  const double o = 1e5;
  Scene s;
  Material m;
  m.kd = {0.6, 0.5, 0.4};
  m.ks = {0.5, 0.6, 0.7};
  m.shininess = 24.5;
  m.specular = SpecularModel::BlinnPhong;
  s.materials = {m};
  s.ambient = {0.05, 0.05, 0.05};
  s.eye = {o + 0.37, o + 1.29, o + 6.13};
  for (int i = 0; i < 3; ++i) {
    Light l;
    l.position = {o + r.uniform(-3, 3), o + r.uniform(-3, 3), o + r.uniform(1, 4)};
    l.attenuation = {1, 0.1, 0.02};
    s.lights.push_back(l);
  }
  GBuffer g = random_gbuffer(r, 33, 9, 1);
  for (size_t i = 0; i < g.pixels(); ++i) {
    g.px[i] = float(o + double(g.px[i]));
    g.py[i] = float(o + double(g.py[i]));
    g.pz[i] = float(o + double(g.pz[i]));
  }
  for (int f = 0; f < 4; ++f) {
    if (f) {
      for (Light& l : s.lights)
        for (double& c : l.position) c += r.uniform(-0.3, 0.3);
      for (double& c : s.eye) c += r.uniform(-0.3, 0.3);
    }
    expect_agreement(s, g, "1e5 from the origin, frame " + std::to_string(f));
  }
}

}  // namespace
}  // namespace clshade::test
