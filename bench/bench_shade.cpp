// Kernel time of the deferred pass: the lecture example, and 1920x1080 with 1, 16, 128 and 1024
// point lights (Phong, two textures mixed, the lecture's geometry ray-cast at full HD). The time
// is the kernel's, from OpenCL profiling events (manual time); the G-buffer and image stay in
// host memory used in place. Run: ./build/bench/bench_shade (see README, "Performance").
#include <benchmark/benchmark.h>

#include <random>

#include "clshade/clshade.hpp"

namespace {

using namespace clshade;

Context& context() {
  static Context c;
  return c;
}

const Scene& lecture() {
  static const Scene s = load_scene(std::string(CLSHADE_SOURCE_DIR) + "/examples/lecture/scene.json");
  return s;
}

void run(benchmark::State& state, const Scene& scene, const GBuffer& g) {
  Renderer renderer(context(), scene);
  Image image;
  renderer.shade(g, image);  // warm-up
  for (auto _ : state) {
    renderer.shade(g, image);
    state.SetIterationTime(renderer.stats().frame.device_ms * 1e-3);
  }
  const double pixel_lights = double(g.pixels()) * double(std::max<size_t>(scene.lights.size(), 1));
  state.counters["pixel_lights_per_s"] =
      benchmark::Counter(pixel_lights, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["lanes"] = renderer.stats().kernel.lanes;
  state.SetLabel(renderer.stats().kernel.device);
}

void BM_Lecture(benchmark::State& state) {
  static const GBuffer g = raycast(lecture());
  run(state, lecture(), g);
}
BENCHMARK(BM_Lecture)->UseManualTime()->Unit(benchmark::kMillisecond);

// The lecture scene at 1920x1080 with n point lights around it (fixed seed: the same lights in
// every run), Phong, the box's two textures mixed 0.5.
void BM_PointLights1080p(benchmark::State& state) {
  Scene s = lecture();
  s.geometry->width = 1920;
  s.geometry->height = 1080;
  static const GBuffer g = raycast(s);
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> pos(-4, 4), ip(0.05, 0.3);
  s.lights.clear();
  for (int i = 0; i < state.range(0); ++i) {
    Light l;
    l.position = {pos(rng), std::abs(pos(rng)), pos(rng)};
    l.intensity = {ip(rng), ip(rng), ip(rng)};
    l.attenuation = {1, 0.1, 0.01};
    s.lights.push_back(l);
  }
  run(state, s, g);
}
BENCHMARK(BM_PointLights1080p)->Arg(1)->Arg(16)->Arg(64)->Arg(128)->Arg(1024)->UseManualTime()->Unit(benchmark::kMillisecond);

// The cost of texturing alone: the lecture geometry at 1920x1080 without lights, every material
// with 0, 1 or 2 textures (nearest, the lecture's stone and logo).
void BM_Textures1080p(benchmark::State& state) {
  Scene s = lecture();
  s.geometry->width = 1920;
  s.geometry->height = 1080;
  static const GBuffer g = raycast(s);
  s.lights.clear();
  for (Material& m : s.materials) {
    m.texture0 = state.range(0) >= 1 ? 0 : -1;
    m.texture1 = state.range(0) >= 2 ? 1 : -1;
  }
  run(state, s, g);
}
BENCHMARK(BM_Textures1080p)->Arg(0)->Arg(1)->Arg(2)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
