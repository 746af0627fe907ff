// The lit frame in one run: clshade's specialised and general kernels, a float32 OpenMP
// peer (omp_shade.cpp) and the device's ceilings (copy bandwidth, FMA throughput), with a
// Markdown summary at the end.
//
// The frame: 1920x1080, ray-cast, spheres standing on a plane, about 20% background (the sky
// above the horizon), 4 materials (Phong 16 with the stone, Phong 128 with stone and logo mixed,
// Blinn-Phong 64 with the logo, Blinn-Phong 8 with the stone on the ground), the lecture's two
// textures (nearest, repeat), N point lights with attenuation [1, 0.1, 0.01] at fixed-seed
// random positions above the plane, N in {0, 1, 16, 128, 1024}.
//
// Times: clshade's from OpenCL profiling events (FrameResult::device_ms), the peer's from the
// wall clock around its parallel loop, the ceilings' from profiling events; each the median of
// the iterations, after one warm-up. Run: ./build/bench/bench_frame --benchmark_min_time=0.5
// (--roles: the frame with each texture role against it without, alternated; --quick shortens)
//
// Culling/FRAME/N/{off,culled}: light culling's frames of bench/cull_frames.hpp (960x540, three
// cameras, 4,096 and 16,384 ranged lights), culled against culling off in one run, with a table
// at the end (--benchmark_filter=Culling; the 1080p frame's older Culling/on|off/lights:N too).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "clshade/clshade.hpp"
#include "cull_frames.hpp"
#include "omp_shade.hpp"
#include "sample_rows.hpp"

namespace {

using namespace clshade;
using clshade::bench::every_kth_row;
namespace cull = clshade::bench::cull;

constexpr int kWidth = 1920, kHeight = 1080;
constexpr int kLightCounts[] = {0, 1, 16, 128, 1024};
constexpr double kBytesPerPixel = 10 * 4 + 4 + 16;  // 10 float planes + int material in, RGBA float out

// ---------------------------------------------------------------------------------------------
// The frame

Context& context() {
  static Context c;
  return c;
}

// The lecture's textures, decoded by clshade's loader (load_scene loads a scene's textures).
const std::vector<Texture>& lecture_textures() {
  static const std::vector<Texture> t = [] {
    std::vector<Texture> textures =
        load_scene(std::string(PROJECT_SOURCE_DIR) + "/examples/lecture/scene.json").textures;
    for (Texture& x : textures) {
      x.filter = Filter::Nearest;
      x.wrap = Wrap::Repeat;
      x.flip_y = true;
    }
    return textures;
  }();
  return t;
}

// The 4096 lights of the largest case (the sweep's); a case with N lights takes the first N.
const std::vector<Light>& all_lights() {
  static const std::vector<Light> lights = [] {
    std::mt19937 rng(20240606);
    std::uniform_real_distribution<double> xz(-7, 7), y(0.3, 4.0), ip(0.02, 0.1);
    std::vector<Light> out;
    for (int i = 0; i < 4096; ++i) {
      Light l;
      l.type = LightType::Point;
      const double px = xz(rng), py = y(rng), pz = xz(rng);
      l.position = {px, py, pz};
      l.intensity = {ip(rng), ip(rng), ip(rng)};
      l.attenuation = {1, 0.1, 0.01};
      out.push_back(l);
    }
    return out;
  }();
  return lights;
}

Material material(SpecularModel model, double shininess, int tex0, int tex1, Vec3 kd, Vec3 ks) {
  Material m = cull::material(model, shininess, kd, ks);
  m.texture0 = tex0;
  m.texture1 = tex1;
  m.mix = 0.5;
  return m;
}

Scene frame_scene(int n_lights) {
  Scene s;
  s.eye = {0, 3.0, 9.5};
  s.ambient = {0.08, 0.08, 0.08};
  s.background = {0.02, 0.02, 0.03};
  s.textures = lecture_textures();  // 0: stone 128 px, 1: WebGL logo 512 px
  s.materials = {
      material(SpecularModel::Phong, 16, 0, -1, {0.8, 0.8, 0.8}, {0.5, 0.5, 0.5}),
      material(SpecularModel::Phong, 128, 0, 1, {0.8, 0.8, 0.8}, {0.6, 0.6, 0.6}),
      material(SpecularModel::BlinnPhong, 64, 1, -1, {0.7, 0.7, 0.9}, {0.5, 0.5, 0.5}),
      material(SpecularModel::BlinnPhong, 8, 0, -1, {0.6, 0.6, 0.6}, {0.2, 0.2, 0.2}),
  };
  s.lights.assign(all_lights().begin(), all_lights().begin() + n_lights);

  Geometry g;
  g.width = kWidth;
  g.height = kHeight;
  // A level camera (no roll) tilted down by theta: the horizon lies tan(theta) / tan(fov / 2)
  // of the half-height above the centre, so the sky is (1 - that) / 2 of the image. 0.6 gives
  // 20%; the spheres' tops stay below the eye, so none of them reaches into the sky.
  g.camera.fov_deg = 50;
  const double tan_theta = 0.6 * std::tan(25.0 * 3.14159265358979323846 / 180.0);
  g.camera.target = {0, s.eye[1] - tan_theta * s.eye[2], 0};
  g.camera.up = {0, 1, 0};
  auto sphere = [](double x, double z, double r, int m) {
    Object o;
    o.type = ObjectType::Sphere;
    o.center = {x, r, z};
    o.radius = r;
    o.material = m;
    return o;
  };
  g.objects = {
      sphere(-3.4, 0.0, 0.9, 0),  sphere(-1.1, 1.3, 0.75, 1), sphere(1.3, -0.4, 1.1, 2), sphere(3.6, 0.9, 0.85, 0),
      sphere(-2.3, 3.2, 0.5, 2),  sphere(0.5, 3.4, 0.45, 1),  sphere(2.4, 3.0, 0.6, 3),  sphere(0.0, -4.0, 1.4, 1),
      sphere(-5.0, -3.0, 1.0, 2), sphere(5.2, -2.5, 1.0, 1),
  };
  Object plane;
  plane.type = ObjectType::Plane;
  plane.point = {0, 0, 0};
  plane.normal = {0, 1, 0};
  plane.u_axis = {1, 0, 0};
  plane.material = 3;
  g.objects.push_back(plane);
  s.geometry = g;
  return s;
}

const GBuffer& frame_gbuffer() {
  static const GBuffer g = raycast(frame_scene(0));
  return g;
}

double background_share() {
  const GBuffer& g = frame_gbuffer();
  std::size_t n = 0;
  for (std::size_t i = 0; i < g.pixels(); ++i) n += is_background(g, i);
  return double(n) / double(g.pixels());
}

// ---------------------------------------------------------------------------------------------
// Results, gathered for the summary: the median time of each run (the last run of a benchmark,
// the one Google Benchmark reports, overwrites earlier ones).

std::map<std::string, std::map<int, double>> g_ms;  // "specialised", "general", "openmp" -> N -> ms
std::map<int, double> g_max_rel, g_max_abs;         // OpenMP against clshade general, per N
std::map<int, Image> g_general_image;               // kept for the OpenMP run of the same N
double g_copy_gbs = 0, g_fma_gflops = 0;
std::string g_config[2];  // build options of the specialised and general kernels (N = 16)

// The share of the machine's cores this process had while a benchmark's loop ran: its CPU time
// (all threads: PoCL's workers, OpenMP's team) over wall time * cores. Well below 1 means
// another process took cores meanwhile, and the times are inflated.
std::map<std::string, std::map<int, double>> g_cpu_share;

class CpuMeter {
 public:
  CpuMeter() : wall0_(std::chrono::steady_clock::now()), cpu0_(cpu_s()) {}
  double share() const {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
    return (cpu_s() - cpu0_) / (wall * std::max(1u, std::thread::hardware_concurrency()));
  }

 private:
  static double cpu_s() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  }
  std::chrono::steady_clock::time_point wall0_;
  double cpu0_;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double pixel_lights(int n_lights) { return double(kWidth) * kHeight * std::max(n_lights, 1); }

void set_counters(benchmark::State& state, double ms, int n_lights) {
  const double pl = pixel_lights(n_lights);
  state.counters["ms"] = ms;
  state.counters["ns_per_pixel_light"] = ms * 1e6 / pl;
  state.counters["pixel_lights_per_s"] = pl / (ms * 1e-3);
  state.counters["GB_per_s"] = double(kWidth) * kHeight * kBytesPerPixel / (ms * 1e-3) / 1e9;
}

// ---------------------------------------------------------------------------------------------
// Light culling by range: the same geometry and materials, n point lights
// spread just above the visible surfaces, attenuation [1, 0.2, 0.05], range 1.5, intensities
// 1 / sqrt(n); the specialised kernel with culling on and off.

constexpr int kCullingCounts[] = {16, 256, 1024, 4096};
std::map<int, double> g_cull_ms[2];  // [on] -> N -> ms
std::map<int, double> g_tile_lights;  // N -> lights per surface tile, mean

Scene culling_scene(int n_lights) {
  Scene s = frame_scene(0);
  std::mt19937 rng(20261215);
  std::uniform_real_distribution<double> x(-7, 7), y(0.05, 1.2), z(-10, 6);
  const double ip = 1 / std::sqrt(double(n_lights));
  for (int i = 0; i < n_lights; ++i) {
    Light l;
    l.position = {x(rng), y(rng), z(rng)};
    l.intensity = {ip, ip, ip};
    l.attenuation = {1, 0.2, 0.05};
    l.range = 1.5;
    s.lights.push_back(l);
  }
  return s;
}

void BM_Culling(benchmark::State& state, int n_lights, bool on) {
  const Scene scene = culling_scene(n_lights);
  const GBuffer& g = frame_gbuffer();
  Renderer renderer(context(), scene, kernel_config(scene, context()));
  renderer.set_culling(on);
  Image image;
  renderer.shade(g, image);  // warm-up
  std::vector<double> times;
  for (auto _ : state) {
    renderer.shade(g, image);
    times.push_back(renderer.stats().frame.device_ms);  // with culling: from its first kernel to the shading's end
    state.SetIterationTime(times.back() * 1e-3);
  }
  g_cull_ms[on][n_lights] = median(times);
  set_counters(state, median(times), n_lights);
  state.SetLabel(on ? "culled" : "culling off");
  if (on) {
    const FrameStats& st = renderer.stats();
    state.counters["tile_lights_min"] = double(st.frame.cull.tile_lights_min);
    state.counters["tile_lights_mean"] = st.frame.cull.tile_lights_mean;
    state.counters["tile_lights_max"] = double(st.frame.cull.tile_lights_max);
    state.counters["culled_pct"] = 100 * st.frame.cull.culled_share;
    state.counters["pixel_lights_mean"] = st.frame.cull.pixel_lights_mean;
    state.counters["list_entries"] = double(st.frame.cull.list_entries);
    state.counters["list_bytes"] = double(st.frame.cull.list_bytes);
    state.counters["lists_ms"] = st.frame.cull.ms;
    g_tile_lights[n_lights] = st.frame.cull.tile_lights_mean;
  }
}

// ---------------------------------------------------------------------------------------------
// Light culling's frames (cull_frames.hpp, shared with bench_cull): 960x540, three cameras
// (horizon, above, edge), 4,096 lights of range 1.5 and 16,384 of range 0.75. Each frame's
// culling-off case runs first (one timed frame after a warm-up: 10-30 s at 16,384 lights), then
// its culled case (5 after a warm-up), which reports its speed-up over that off frame, the
// lights it shades per surface pixel against those that reach it and the packet floor (both
// counted on the host in double, outside timing), the list kernels' share, and whether its image
// equals the off frame's byte for byte.

struct CullFrameResult {
  double off_ms = 0;  // 0: the off case did not run
  Image off_image;
  bool culled = false;  // the culled case ran
  double ms = 0, cull_ms = 0, shade_ms = 0, shaded = 0, reach = 0, packet_floor = 0;
  std::size_t tile_max = 0, list_bytes = 0;
  int same = -1;  // the culled image against the off one: 1 equal, 0 not, -1 no off frame
};
std::map<std::pair<std::string, int>, CullFrameResult> g_cull_frames;  // (frame, lights)

const std::vector<cull::Frame>& cull_frames() {
  static const std::vector<cull::Frame> f = cull::frames();
  return f;
}

const GBuffer& cull_gbuffer(std::size_t frame) {
  static std::map<std::size_t, GBuffer> cache;
  auto it = cache.find(frame);
  if (it == cache.end()) it = cache.emplace(frame, raycast(cull_frames()[frame].scene)).first;
  return it->second;
}

void BM_CullFrame(benchmark::State& state, std::size_t frame, cull::Count count, bool on) {
  const cull::Frame& f = cull_frames()[frame];
  Scene scene = f.scene;
  scene.lights = cull::lights(f, count.lights, count.range);
  const GBuffer& g = cull_gbuffer(frame);
  Renderer renderer(context(), scene, kernel_config(scene, context()));
  renderer.set_culling(on);
  Image image;
  renderer.shade(g, image);  // warm-up (PoCL builds the work-group code at the first launch)
  std::vector<double> total, lists, shade;
  for (auto _ : state) {
    renderer.shade(g, image);
    const FrameStats& st = renderer.stats();
    total.push_back(st.frame.device_ms);  // culled: from the first list kernel to the shading's end
    lists.push_back(st.frame.cull.ms);
    shade.push_back(st.frame.shade_ms);
    state.SetIterationTime(total.back() * 1e-3);
  }
  CullFrameResult& r = g_cull_frames[{f.name, count.lights}];
  state.counters["ms"] = median(total);
  if (!on) {
    r.off_ms = median(total);
    r.off_image = std::move(image);
    state.SetLabel("culling off");
    return;
  }
  const FrameStats& st = renderer.stats();
  const cull::Reach reach = cull::reaching_per_pixel(g, scene.lights, count.range);
  r.culled = true;
  r.ms = median(total);
  r.cull_ms = median(lists);
  r.shade_ms = median(shade);
  r.shaded = st.frame.cull.pixel_lights_mean;
  r.reach = reach.pixel;
  r.packet_floor = reach.packet;
  r.tile_max = st.frame.cull.tile_lights_max;
  r.list_bytes = st.frame.cull.list_bytes;
  if (r.off_ms > 0) {
    r.same = image.rgba.size() == r.off_image.rgba.size() &&
             std::memcmp(image.rgba.data(), r.off_image.rgba.data(), image.rgba.size() * sizeof(float)) == 0;
    r.off_image = Image();
    state.counters["speedup"] = r.off_ms / r.ms;
    state.counters["same_image"] = r.same;
  }
  state.counters["pixel_lights_mean"] = r.shaded;
  state.counters["reach_per_pixel"] = r.reach;
  state.counters["shaded_over_reach"] = r.shaded / r.reach;
  state.counters["packet_floor"] = r.packet_floor;
  state.counters["cull_ms"] = r.cull_ms;
  state.counters["cull_share"] = r.cull_ms / (r.cull_ms + r.shade_ms);
  state.counters["tile_lights_max"] = double(r.tile_max);
  state.counters["list_bytes"] = double(r.list_bytes);
  state.SetLabel(r.same == 0 ? "culled: IMAGE DIFFERS from culling off" : "culled");
}

void register_cull_frames(bool quick) {
  for (std::size_t k = 0; k < cull_frames().size(); ++k)
    for (const cull::Count& c : cull::kCounts) {
      if (quick && c.lights > 4096) continue;
      for (bool on : {false, true}) {
        if (quick && !on) continue;
        auto* b = benchmark::RegisterBenchmark(
            ("Culling/" + cull_frames()[k].name + "/" + std::to_string(c.lights) + (on ? "/culled" : "/off")).c_str(),
            BM_CullFrame, k, c, on);
        b->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(quick || !on ? 1 : 5);
      }
    }
}

// --culling-accuracy: the accuracy check of the culled frame against the double
// reference, on every 8th row (the reference is scalar double code: the full 1080p frame at
// 4096 lights would take many minutes). Prints SPEC s.2's figures and the 8-bit sRGB steps.
std::string cpu_model();

int culling_accuracy() {
  const GBuffer& full = frame_gbuffer();
  constexpr int kEvery = 8;
  const GBuffer rows = every_kth_row(full, kEvery);
  std::printf("culled frame against the double reference, every %dth row of %dx%d (%d rows); CPU %s\n", kEvery,
              full.width, full.height, rows.height, cpu_model().c_str());
  std::printf("| lights | lights per tile (mean) | culled | max rel | 8-bit sRGB off by 1 | off by 2+ |\n");
  std::printf("| ---: | ---: | ---: | ---: | ---: | ---: |\n");
  int failed = 0;
  for (int n : kCullingCounts) {
    const Scene scene = culling_scene(n);
    Renderer renderer(context(), scene, kernel_config(scene, context()));
    Image image;
    renderer.shade(full, image);
    const FrameStats st = renderer.stats();
    const Image sampled = every_kth_row(image, kEvery);
    const ErrorStats e = compare_images(reference_shade(scene, rows), to_double(sampled));
    const size_t off2 = e.srgb8_steps_hist[1] + e.srgb8_steps_hist[2] + e.srgb8_steps_hist[3];
    std::printf("| %d | %.1f | %.1f%% | %.3g | %zu (%.2g) | %zu |\n", n, st.frame.cull.tile_lights_mean, 100 * st.frame.cull.culled_share,
                e.max_rel, e.srgb8_steps_hist[0], double(e.srgb8_steps_hist[0]) / double(e.pixels), off2);
    std::fflush(stdout);
    failed += off2 > 0 || double(e.srgb8_steps_hist[0]) > 1e-4 * double(e.pixels);
  }
  return failed ? 1 : 0;
}

// ---------------------------------------------------------------------------------------------
// clshade

void BM_Clshade(benchmark::State& state, Variant variant, int n_lights) {
  const Scene scene = frame_scene(n_lights);
  const GBuffer& g = frame_gbuffer();
  Renderer renderer(context(), scene, kernel_config(scene, context(), variant));
  Image image;
  renderer.shade(g, image);  // warm-up
  std::vector<double> times;
  const CpuMeter meter;
  for (auto _ : state) {
    renderer.shade(g, image);
    const double ms = renderer.stats().frame.device_ms;
    times.push_back(ms);
    state.SetIterationTime(ms * 1e-3);
  }
  const double cpu_share = meter.share();
  const double ms = median(times);
  const bool general = variant == Variant::General;
  g_ms[general ? "general" : "specialised"][n_lights] = ms;
  g_cpu_share[general ? "general" : "specialised"][n_lights] = cpu_share;
  state.counters["cpu_share"] = cpu_share;
  if (n_lights == 16) g_config[general] = renderer.stats().kernel.build_options;
  set_counters(state, ms, n_lights);
  state.counters["lanes"] = renderer.stats().kernel.lanes;
  state.SetLabel(general ? "general" : "specialised");
  if (general) g_general_image[n_lights] = std::move(image);
}

// ---------------------------------------------------------------------------------------------
// The OpenMP peer

void BM_OpenMP(benchmark::State& state, int n_lights) {
  const Scene scene = frame_scene(n_lights);
  const GBuffer& g = frame_gbuffer();
  const omp_peer::OmpShader shader(scene);
  Image image;
  shader.shade(g, image);  // warm-up
  std::vector<double> times;
  const CpuMeter meter;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    shader.shade(g, image);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    times.push_back(ms);
    state.SetIterationTime(ms * 1e-3);
  }
  const double cpu_share = meter.share();
  const double ms = median(times);
  g_ms["openmp"][n_lights] = ms;
  g_cpu_share["openmp"][n_lights] = cpu_share;
  state.counters["cpu_share"] = cpu_share;
  set_counters(state, ms, n_lights);
  state.counters["threads"] = omp_peer::OmpShader::threads();

  // Does it compute the same thing? Against clshade's general image of the same frame.
  auto it = g_general_image.find(n_lights);
  if (it == g_general_image.end()) {
    Renderer renderer(context(), scene, kernel_config(scene, context(), Variant::General));
    it = g_general_image.emplace(n_lights, renderer.shade(g)).first;
  }
  const ErrorStats e = compare_images(to_double(it->second), to_double(image), 1e-3);
  g_max_rel[n_lights] = e.max_rel;
  g_max_abs[n_lights] = e.max_abs;
  state.counters["max_rel_vs_general"] = e.max_rel;
  g_general_image.erase(it);
  state.SetLabel(e.max_rel > 1e-3 ? "MISMATCH vs clshade general" : "matches clshade general");
}

// ---------------------------------------------------------------------------------------------
// Ceilings: small kernels on clshade's own context, device and (profiling) queue.

const char* kCeilingSource = R"CLC(
__kernel void copy16(__global const float* restrict in, __global float* restrict out) {
  const size_t i = get_global_id(0);
  vstore16(vload16(i, in), i, out);
}

// 8 independent chains of float16 fma per work-item: 2 * 16 * 8 flops per iteration.
__kernel void fma16(__global float16* restrict out, const float a, const float b, const int iters) {
  const float16 x = (float16)((float)get_global_id(0) * 1e-7f);
  float16 x0 = x, x1 = x + 0.1f, x2 = x + 0.2f, x3 = x + 0.3f, x4 = x + 0.4f, x5 = x + 0.5f, x6 = x + 0.6f,
          x7 = x + 0.7f;
  for (int i = 0; i < iters; ++i) {
    x0 = fma(x0, a, b); x1 = fma(x1, a, b); x2 = fma(x2, a, b); x3 = fma(x3, a, b);
    x4 = fma(x4, a, b); x5 = fma(x5, a, b); x6 = fma(x6, a, b); x7 = fma(x7, a, b);
  }
  out[get_global_id(0)] = ((x0 + x1) + (x2 + x3)) + ((x4 + x5) + (x6 + x7));
}
)CLC";

cl::Program& ceiling_program() {
  static cl::Program p = [] {
    cl_int err = CL_SUCCESS;
    cl::Program program(context().context(), std::string(kCeilingSource), false, &err);
    check(err, "clCreateProgramWithSource(ceilings)");
    err = program.build(std::vector<cl::Device>{context().device()}, "-cl-std=CL1.2");
    if (err != CL_SUCCESS) {
      std::string log;
      program.getBuildInfo(context().device(), CL_PROGRAM_BUILD_LOG, &log);
      throw BuildError(err, "-cl-std=CL1.2", log);
    }
    return program;
  }();
  return p;
}

double event_ms(const cl::Event& e) {
  cl_ulong t0 = 0, t1 = 0;
  check(e.getProfilingInfo(CL_PROFILING_COMMAND_START, &t0), "clGetEventProfilingInfo(START)");
  check(e.getProfilingInfo(CL_PROFILING_COMMAND_END, &t1), "clGetEventProfilingInfo(END)");
  return double(t1 - t0) * 1e-6;
}

double launch(cl::Kernel& kernel, std::size_t global) {
  cl::Event e;
  check(context().queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(global), cl::NullRange, nullptr, &e),
        "clEnqueueNDRangeKernel(ceiling)");
  check(e.wait(), "clWaitForEvents(ceiling)");
  return event_ms(e);
}

void BM_CopyCeiling(benchmark::State& state) {
  constexpr std::size_t kBytes = std::size_t(256) << 20;  // each way
  cl_int err = CL_SUCCESS;
  cl::Buffer in(context().context(), CL_MEM_READ_ONLY, kBytes, nullptr, &err);
  check(err, "clCreateBuffer(copy in)");
  cl::Buffer out(context().context(), CL_MEM_WRITE_ONLY, kBytes, nullptr, &err);
  check(err, "clCreateBuffer(copy out)");
  const cl_float one = 1.0f;
  check(context().queue().enqueueFillBuffer(in, one, 0, kBytes), "clEnqueueFillBuffer(copy in)");
  check(context().queue().enqueueFillBuffer(out, one, 0, kBytes), "clEnqueueFillBuffer(copy out)");
  check(context().queue().finish(), "clFinish");
  cl::Kernel kernel(ceiling_program(), "copy16", &err);
  check(err, "clCreateKernel(copy16)");
  kernel.setArg(0, in);
  kernel.setArg(1, out);
  const std::size_t items = kBytes / (16 * sizeof(float));
  launch(kernel, items);  // warm-up
  std::vector<double> times;
  const CpuMeter meter;
  for (auto _ : state) {
    const double ms = launch(kernel, items);
    times.push_back(ms);
    state.SetIterationTime(ms * 1e-3);
  }
  const double ms = median(times);
  g_copy_gbs = 2.0 * double(kBytes) / (ms * 1e-3) / 1e9;
  g_cpu_share["copy"][0] = meter.share();
  state.counters["cpu_share"] = g_cpu_share["copy"][0];
  state.counters["ms"] = ms;
  state.counters["GB_per_s"] = g_copy_gbs;
}

void BM_FmaCeiling(benchmark::State& state) {
  constexpr int kIters = 4096, kChains = 8;
  constexpr std::size_t kItems = 4096;
  cl_int err = CL_SUCCESS;
  cl::Buffer out(context().context(), CL_MEM_WRITE_ONLY, kItems * 16 * sizeof(float), nullptr, &err);
  check(err, "clCreateBuffer(fma out)");
  cl::Kernel kernel(ceiling_program(), "fma16", &err);
  check(err, "clCreateKernel(fma16)");
  kernel.setArg(0, out);
  kernel.setArg(1, cl_float(0.999999f));
  kernel.setArg(2, cl_float(1e-6f));
  kernel.setArg(3, cl_int(kIters));
  launch(kernel, kItems);  // warm-up
  std::vector<double> times;
  const CpuMeter meter;
  for (auto _ : state) {
    const double ms = launch(kernel, kItems);
    times.push_back(ms);
    state.SetIterationTime(ms * 1e-3);
  }
  const double ms = median(times);
  const double flops = 2.0 * 16 * kChains * double(kIters) * double(kItems);
  g_fma_gflops = flops / (ms * 1e-3) / 1e9;
  g_cpu_share["fma"][0] = meter.share();
  state.counters["cpu_share"] = g_cpu_share["fma"][0];
  state.counters["ms"] = ms;
  state.counters["GFLOP_per_s"] = g_fma_gflops;
}

// ---------------------------------------------------------------------------------------------
// The sweep (--sweep): light counts at 1080p, 720p and 2160p, each specular model and
// light type, with the ceilings, the OpenMP peer and the double reference in the same run.
// Each result is also a share of the floor that bounds it: bytes (kBytesPerPixel at the copy
// ceiling) or the light loop's operations (kOpsPerPixelLight lane-operations at two per FMA
// slot, i.e. the FMA ceiling's flops as operations: the cores issue adds, logic and selects on
// other ports beside the FMAs), whichever is larger (docs/BENCHMARKS.md).

constexpr double kOpsPerPixelLight = 60;  // perf annotate, specialised Phong loop: docs/BENCHMARKS.md

struct SweepCase {
  std::string name;  // "frame", "phong", "blinn-phong", "cook-torrance", "directional", "spot"
  int width, height, lights;
};

// The frame scene at another size, or with one specular model for every material, or with its
// point lights turned into directional lights or spots aimed down.
Scene sweep_scene(const SweepCase& c) {
  Scene s = frame_scene(c.lights);
  s.geometry->width = c.width;
  s.geometry->height = c.height;
  const SpecularModel model = c.name == "phong"           ? SpecularModel::Phong
                              : c.name == "blinn-phong"   ? SpecularModel::BlinnPhong
                              : c.name == "cook-torrance" ? SpecularModel::CookTorrance
                                                          : SpecularModel::None;
  if (model != SpecularModel::None)
    for (Material& m : s.materials) m.specular = model;
  for (Light& l : s.lights) {
    if (c.name == "directional") {
      l.type = LightType::Directional;
      l.direction = {-l.position[0], -l.position[1] - 4, -l.position[2]};
      for (double& v : l.intensity) v *= 0.2;
    } else if (c.name == "spot") {
      l.type = LightType::Spot;
      l.direction = {0, -1, 0};
      l.cutoff_deg = 40;
      l.exponent = 4;
    }
  }
  return s;
}

const GBuffer& gbuffer_of(int width, int height) {
  static std::map<std::pair<int, int>, GBuffer> cache;
  auto it = cache.find({width, height});
  if (it == cache.end()) {
    SweepCase c{"frame", width, height, 0};
    it = cache.emplace(std::make_pair(width, height), raycast(sweep_scene(c))).first;
  }
  return it->second;
}

struct SweepResult {
  SweepCase c;
  double ms = 0, omp_ms = 0, ref_ms = 0, floor_ms = 0;
  std::string bound;
};
std::vector<SweepResult> g_sweep;
bool g_quick = false;

void BM_Sweep(benchmark::State& state, SweepCase c, int index, int total) {
  std::fprintf(stderr, "sweep %d/%d: %s %dx%d, %d lights\n", index, total, c.name.c_str(), c.width, c.height,
               c.lights);
  const Scene scene = sweep_scene(c);
  const GBuffer& g = gbuffer_of(c.width, c.height);
  Renderer renderer(context(), scene, kernel_config(scene, context()));
  Image image;
  renderer.shade(g, image);  // warm-up (PoCL builds the work-group code at the first launch)
  std::vector<double> times;
  for (auto _ : state) {
    renderer.shade(g, image);
    times.push_back(renderer.stats().frame.device_ms);
    state.SetIterationTime(times.back() * 1e-3);
  }
  SweepResult r;
  r.c = c;
  r.ms = median(times);
  const double pixels = double(c.width) * c.height, pl = pixels * std::max(c.lights, 1);
  state.counters["ms"] = r.ms;
  state.counters["pixel_lights_per_s"] = pl / (r.ms * 1e-3);
  state.counters["GB_per_s"] = pixels * kBytesPerPixel / (r.ms * 1e-3) / 1e9;
  if (g_copy_gbs > 0 && g_fma_gflops > 0) {
    const double bytes_ms = pixels * kBytesPerPixel / (g_copy_gbs * 1e9) * 1e3;
    const double ops_ms = pixels * c.lights * kOpsPerPixelLight / (g_fma_gflops * 1e9) * 1e3;
    r.floor_ms = std::max(bytes_ms, ops_ms);
    r.bound = bytes_ms >= ops_ms ? "bytes" : "operations";
    state.counters["roof_share"] = r.floor_ms / r.ms;
  }
  // The OpenMP peer on the frame case (its own loop; other cases use features it also has, but
  // one peer per light count is what the table compares), one timed run after a warm-up.
  if (c.name == "frame" && c.lights <= (g_quick ? 16 : 1024)) {
    const omp_peer::OmpShader shader(scene);
    Image peer;
    shader.shade(g, peer);
    const auto t0 = std::chrono::steady_clock::now();
    shader.shade(g, peer);
    r.omp_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    state.counters["openmp_ms"] = r.omp_ms;
  }
  // The double reference, one thread, on every k-th row (k grows with the light count so that
  // each takes about a second), scaled to the frame.
  if (c.name == "frame" && c.lights <= (g_quick ? 16 : 4096)) {
    const int every = std::clamp(c.lights / 8, 1, 256) * std::max(1, c.height / 270);
    const GBuffer rows = every_kth_row(g, every);
    const auto t0 = std::chrono::steady_clock::now();
    (void)reference_shade(scene, rows);
    r.ref_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() *
               double(g.height) / double(rows.height);
    state.counters["reference_ms"] = r.ref_ms;
  }
  g_sweep.push_back(r);
  state.SetLabel(c.name);
}

std::vector<SweepCase> sweep_cases(bool quick) {
  std::vector<SweepCase> out;
  if (quick) {  // CI: two kernel builds, a few seconds of shading
    for (int n : {0, 16}) out.push_back({"frame", 1280, 720, n});
    out.push_back({"spot", 640, 360, 16});
    return out;
  }
  for (int n : {0, 1, 4, 16, 64, 256, 1024, 4096}) out.push_back({"frame", 1920, 1080, n});
  for (int n : {0, 16, 256}) {
    out.push_back({"frame", 1280, 720, n});
    out.push_back({"frame", 3840, 2160, n});
  }
  for (const char* name : {"phong", "blinn-phong", "cook-torrance", "directional", "spot"})
    for (int n : {16, 256}) out.push_back({name, 1920, 1080, n});
  return out;
}

std::string cpu_model();
std::string fmt(const char* f, double v);

void print_sweep() {
  std::printf("\n## bench_frame --sweep%s\n\n- CPU: %s; ceilings in the same run: copy %.1f GB/s, FMA %.0f GFLOP/s\n",
              g_quick ? " --quick" : "", cpu_model().c_str(), g_copy_gbs, g_fma_gflops);
  std::printf("- floor: the larger of %g bytes per pixel at the copy ceiling and %g lane-operations per pixel-light "
              "at two per FMA slot; the reference is one thread on a sample of rows, scaled\n\n",
              kBytesPerPixel, kOpsPerPixelLight);
  std::printf("| case | size | lights | ms | ns per pixel-light | bound | share of floor | vs OpenMP | vs reference |\n");
  std::printf("| --- | --- | ---: | ---: | ---: | --- | ---: | ---: | ---: |\n");
  for (const SweepResult& r : g_sweep) {
    const double pl = double(r.c.width) * r.c.height * std::max(r.c.lights, 1);
    std::printf("| %s | %dx%d | %d | %.2f | %.3f | %s | %s | %s | %s |\n", r.c.name.c_str(), r.c.width, r.c.height,
                r.c.lights, r.ms, r.ms * 1e6 / pl, r.bound.c_str(),
                r.floor_ms > 0 ? fmt("%.0f%%", 100 * r.floor_ms / r.ms).c_str() : "n/a",
                r.omp_ms > 0 ? fmt("%.2fx", r.omp_ms / r.ms).c_str() : "",
                r.ref_ms > 0 ? fmt("%.0fx", r.ref_ms / r.ms).c_str() : "");
  }
}

// ---------------------------------------------------------------------------------------------
// Summary

std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(" \t", colon + 1));
    }
  }
  return "unknown";
}

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  double a = 0, b = 0, c = 0;
  f >> a >> b >> c;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f %.2f %.2f", a, b, c);
  return buf;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// The value, or "n/a" where that run was filtered out.
std::string cell(const std::string& impl, int n, double scale, const char* f) {
  auto a = g_ms.find(impl);
  if (a == g_ms.end() || !a->second.count(n)) return "n/a";
  return fmt(f, a->second.at(n) * scale);
}
std::string ratio(const std::string& num, const std::string& den, int n) {
  if (!g_ms.count(num) || !g_ms.count(den) || !g_ms[num].count(n) || !g_ms[den].count(n)) return "n/a";
  return fmt("%.2f", g_ms[num][n] / g_ms[den][n]);
}

// "0.99/0.98/1.00": the CPU share of the specialised, general and OpenMP runs of n lights.
std::string shares(int n) {
  std::string out;
  for (const char* impl : {"specialised", "general", "openmp"}) {
    if (!out.empty()) out += "/";
    out += g_cpu_share.count(impl) && g_cpu_share[impl].count(n) ? fmt("%.2f", g_cpu_share[impl][n]) : "n/a";
  }
  return out;
}

void print_summary(double bg_share, const std::string& load_before) {
  const DeviceInfo& d = context().info();
  std::printf("\n## bench_frame summary\n\n");
  std::printf("- CPU: %s (%u cores online); OpenMP threads: %d\n", cpu_model().c_str(),
              std::thread::hardware_concurrency(), omp_peer::OmpShader::threads());
  std::printf("- Load average (1, 5, 15 min) before the run: %s, after: %s (other processes share the cores)\n",
              load_before.c_str(), load_average().c_str());
  std::printf("- Device: %s: %s (%u compute units, preferred float width %u)\n", d.platform.c_str(), d.name.c_str(),
              d.compute_units, d.preferred_float_width);
  std::printf("- Frame: %dx%d, background %.1f%% of pixels, 4 materials, 2 textures (nearest, repeat)\n", kWidth,
              kHeight, 100 * bg_share);
  for (int k = 0; k < 2; ++k)
    if (!g_config[k].empty()) std::printf("- %s kernel: `%s`\n", k ? "General" : "Specialised", g_config[k].c_str());
  auto share_of = [](const char* k) {
    return g_cpu_share.count(k) ? fmt("%.2f", g_cpu_share[k][0]) : std::string("n/a");
  };
  std::printf(
      "- Ceilings (median of 5): copy float16, 256 MiB each way: %s GB/s (CPU share %s); FMA float16, 8 chains: %s "
      "GFLOP/s (CPU share %s)\n",
      g_copy_gbs > 0 ? fmt("%.1f", g_copy_gbs).c_str() : "n/a", share_of("copy").c_str(),
      g_fma_gflops > 0 ? fmt("%.1f", g_fma_gflops).c_str() : "n/a", share_of("fma").c_str());
  if (!g_ms.empty()) {  // the frame's cases ran (not a --benchmark_filter=Culling run)
    std::printf(
        "\nns per pixel-light (kernel time / (pixels * lights)); ratios are OpenMP time / clshade time "
        "(> 1: clshade is faster). CPU share: this process's CPU time over wall time * cores while the "
        "run's loop ran; well below 1: other processes took cores and that time is inflated.\n\n");
    std::printf(
        "| lights | specialised | general | OpenMP | OpenMP/specialised | OpenMP/general "
        "| OpenMP vs general: max rel, max abs | CPU share s/g/o |\n");
    std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (int n : {1, 16, 128, 1024}) {
      const double scale = 1e6 / pixel_lights(n);
      std::printf("| %d | %s | %s | %s | %s | %s | %s | %s |\n", n, cell("specialised", n, scale, "%.3f").c_str(),
                  cell("general", n, scale, "%.3f").c_str(), cell("openmp", n, scale, "%.3f").c_str(),
                  ratio("openmp", "specialised", n).c_str(), ratio("openmp", "general", n).c_str(),
                  g_max_rel.count(n) ? (fmt("%.1e", g_max_rel[n]) + ", " + fmt("%.1e", g_max_abs[n])).c_str() : "n/a",
                  shares(n).c_str());
    }
    const double bytes = double(kWidth) * kHeight * kBytesPerPixel;
    const double floor_ms = g_copy_gbs > 0 ? bytes / (g_copy_gbs * 1e9) * 1e3 : 0;
    std::printf(
        "\nNo lights (N = 0): the frame is texturing and memory traffic, %.0f B per pixel (%.1f MB); "
        "bandwidth floor at the copy ceiling: %s ms. Share = floor / time:\n\n",
        kBytesPerPixel, bytes / 1e6, floor_ms > 0 ? fmt("%.2f", floor_ms).c_str() : "n/a");
    std::printf(
        "| N = 0 | ms | share of the bandwidth floor | OpenMP vs general max rel | CPU share |\n"
        "|---|---:|---:|---:|---:|\n");
    for (const char* impl : {"specialised", "general", "openmp"}) {
      std::string share = "n/a";
      if (floor_ms > 0 && g_ms.count(impl) && g_ms[impl].count(0)) share = fmt("%.0f%%", 100 * floor_ms / g_ms[impl][0]);
      const bool has_share = g_cpu_share.count(impl) && g_cpu_share[impl].count(0);
      std::printf("| %s | %s | %s | %s | %s |\n", impl, cell(impl, 0, 1, "%.2f").c_str(), share.c_str(),
                  std::string(impl) == "openmp" && g_max_rel.count(0) ? fmt("%.2e", g_max_rel[0]).c_str() : "",
                  has_share ? fmt("%.2f", g_cpu_share[impl][0]).c_str() : "n/a");
    }
  }
  std::printf("\n");
  if (!g_cull_ms[0].empty() || !g_cull_ms[1].empty()) {
    std::printf(
        "Light culling by range (16 x 16 tiles; lights with range 1.5 just above the surfaces, the "
        "specialised kernel; culled time includes the culling kernels):\n\n"
        "| lights | lights per tile (mean) | culled ms | culling off ms | speed-up |\n|---:|---:|---:|---:|---:|\n");
    for (int n : kCullingCounts) {
      const bool a = g_cull_ms[1].count(n), b = g_cull_ms[0].count(n);
      std::printf("| %d | %s | %s | %s | %s |\n", n, a ? fmt("%.1f", g_tile_lights[n]).c_str() : "n/a",
                  a ? fmt("%.1f", g_cull_ms[1][n]).c_str() : "n/a", b ? fmt("%.1f", g_cull_ms[0][n]).c_str() : "n/a",
                  a && b ? fmt("%.1fx", g_cull_ms[0][n] / g_cull_ms[1][n]).c_str() : "n/a");
    }
    std::printf("\n");
  }
}

// The culling frames' table; returns how many culled images differed from their off frames.
int print_cull_frames(const std::string& load_before) {
  if (g_cull_frames.empty()) return 0;
  std::printf("\n## bench_frame culling frames\n\n");
  std::printf("- CPU: %s (%u cores online); device %s\n", cpu_model().c_str(), std::thread::hardware_concurrency(),
              context().info().name.c_str());
  std::printf("- Load average (1, 5, 15 min) before the run: %s, after: %s\n", load_before.c_str(),
              load_average().c_str());
  std::printf(
      "- %dx%d, ray-cast (bench/cull_frames.hpp); culled: median of the timed frames, culling off: one frame; "
      "reach and packet floor: lights per surface pixel whose range reaches it, and reaching some pixel of its "
      "16-pixel packet (host, double); cull share: cull ms / (cull ms + shade ms)\n\n",
      cull::kWidth, cull::kHeight);
  std::printf(
      "| frame | lights, range | reach per pixel | packet floor | shaded per pixel | shaded / reach | tile lights max "
      "| list bytes | culled ms | cull ms | cull share | culling off ms | speed-up | same image |\n"
      "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
  int differ = 0;
  for (const cull::Frame& f : cull_frames())
    for (const cull::Count& c : cull::kCounts) {
      const auto it = g_cull_frames.find({f.name, c.lights});
      if (it == g_cull_frames.end()) continue;
      const CullFrameResult& r = it->second;
      const std::string off = r.off_ms > 0 ? fmt("%.0f", r.off_ms) : "n/a";
      if (!r.culled) {
        std::printf("| %s | %d, %.2f | | | | | | | | | | %s | | |\n", f.name.c_str(), c.lights, c.range, off.c_str());
        continue;
      }
      differ += r.same == 0;
      std::printf("| %s | %d, %.2f | %.1f | %.1f (%.2fx) | %.1f | %.2f | %zu | %zu | %.1f | %.1f | %.2f | %s | %s | %s |\n",
                  f.name.c_str(), c.lights, c.range, r.reach, r.packet_floor, r.packet_floor / r.reach, r.shaded,
                  r.shaded / r.reach, r.tile_max, r.list_bytes, r.ms, r.cull_ms, r.cull_ms / (r.cull_ms + r.shade_ms),
                  off.c_str(), r.off_ms > 0 ? fmt("%.1fx", r.off_ms / r.ms).c_str() : "n/a",
                  r.same < 0 ? "n/a" : r.same ? "yes" : "NO");
    }
  std::printf("\n");
  return differ;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// --roles: the frame with each of SPEC s.3's texture roles against the same frame without it,
// the two renderers' frames alternated (A B A B ...) so that a change of the machine's load
// touches both alike; the median of each.

// The frame scene with `role` on its materials: "light_map" (the floor, a baked stone texture
// at uv1), "normal_map" and "bump_map" (every material, a code texture of raw values), "all".
Scene roles_scene(const std::string& role, int n_lights) {
  Scene s = frame_scene(n_lights);
  const int n = 128;
  Texture normal, height;
  for (Texture* t : {&normal, &height}) {
    t->path = "code";
    t->width = t->height = n;
    t->color_space = ColorSpace::Raw;
    t->filter = Filter::Linear;
    t->texels.resize(std::size_t(n) * n * 4);
  }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double a = std::sin(i * 0.3) * std::cos(j * 0.2);
      double* c = &normal.texels[(std::size_t(j) * n + std::size_t(i)) * 4];
      c[0] = 0.5 + 0.3 * a, c[1] = 0.5 - 0.2 * a, c[2] = 0.9, c[3] = 1;
      double* h = &height.texels[(std::size_t(j) * n + std::size_t(i)) * 4];
      h[0] = h[1] = h[2] = 0.5 + 0.5 * a, h[3] = 1;
    }
  const int normal_index = int(s.textures.size()), height_index = normal_index + 1;
  s.textures.push_back(normal);
  s.textures.push_back(height);
  const bool all = role == "all";
  for (std::size_t k = 0; k < s.materials.size(); ++k) {
    Material& m = s.materials[k];
    if ((role == "light_map" || all) && k == 3) m.light_map = {0, 1, 0.5};
    if (role == "normal_map" || (all && k < 2)) m.normal_map = {normal_index, 1, false};
    if (role == "bump_map" || (all && k >= 2)) m.bump_map = {height_index, 0.01};
  }
  return s;
}

int roles_table() {
  const GBuffer& g = frame_gbuffer();  // the ray-caster's, with its tangents
  const int frames = g_quick ? 5 : 21;
  std::printf("\n## bench_frame --roles\n\n- CPU: %s; frame %dx%d; %d frames of each, alternated with the frame "
              "without the role; median device ms\n\n",
              cpu_model().c_str(), kWidth, kHeight, frames);
  std::printf("| role | lights | without (ms) | with (ms) | with / without |\n| --- | ---: | ---: | ---: | ---: |\n");
  for (int lights : {0, 16})
    for (const char* role : {"light_map", "normal_map", "bump_map", "all"}) {
      const Scene base = roles_scene("none", lights), with = roles_scene(role, lights);
      Renderer a(context(), base, kernel_config(base, context()));
      Renderer b(context(), with, kernel_config(with, context()));
      Image ia, ib;
      a.shade(g, ia);  // warm-up (first launches)
      b.shade(g, ib);
      std::vector<double> ta, tb;
      for (int f = 0; f < frames; ++f) {
        a.shade(g, ia);
        ta.push_back(a.stats().frame.device_ms);
        b.shade(g, ib);
        tb.push_back(b.stats().frame.device_ms);
      }
      const double ma = median(ta), mb = median(tb);
      std::printf("| %s | %d | %.2f | %.2f | %.3f |\n", role, lights, ma, mb, mb / ma);
    }
  return 0;
}

int main(int argc, char** argv) {
  // Our own flags, taken out before Google Benchmark reads the rest.
  bool sweep = false, roles = false;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--culling-accuracy") return culling_accuracy();
    if (arg == "--roles") {
      roles = true;
    } else if (arg == "--sweep") {
      sweep = true;
    } else if (arg == "--quick") {
      sweep = g_quick = true;
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  if (roles) return roles_table();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;

  const std::string load_before = load_average();
  const double bg = background_share();
  std::printf("frame: %dx%d, background pixels: %.1f%%\n", kWidth, kHeight, 100 * bg);

  benchmark::RegisterBenchmark("Ceiling/copy_float16", BM_CopyCeiling)
      ->Iterations(g_quick ? 2 : 5)
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("Ceiling/fma_float16", BM_FmaCeiling)
      ->Iterations(g_quick ? 2 : 5)
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond);
  if (sweep) {
    const std::vector<SweepCase> cases = sweep_cases(g_quick);
    for (size_t i = 0; i < cases.size(); ++i) {
      const SweepCase& c = cases[i];
      auto* b = benchmark::RegisterBenchmark(("Sweep/" + c.name + "/" + std::to_string(c.width) + "x" +
                                              std::to_string(c.height) + "/lights:" + std::to_string(c.lights))
                                                 .c_str(),
                                             BM_Sweep, c, int(i + 1), int(cases.size()));
      b->UseManualTime()->Unit(benchmark::kMillisecond);
      const double pl = double(c.width) * c.height * std::max(c.lights, 1);
      b->Iterations(g_quick ? 1 : pl > 5e8 ? 2 : pl > 5e7 ? 3 : 7);
    }
    if (g_quick) register_cull_frames(true);  // CI: the culled frames at 4,096 lights, one frame each
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    if (!g_sweep.empty()) print_sweep();
    return print_cull_frames(load_before) ? 1 : 0;
  }
  // The many-light cases first: each is a few long iterations, the most exposed to another
  // process taking a core for a while; the short cases have many iterations and a median.
  for (int k = int(std::size(kLightCounts)) - 1; k >= 0; --k) {
    const int n = kLightCounts[k];
    auto limit = [n](benchmark::internal::Benchmark* b) {
      b->UseManualTime()->Unit(benchmark::kMillisecond);
      if (n >= 128) b->Iterations(3);  // 0.25-0.5 s (128 lights) and 2-4 s (1024) a frame
    };
    const std::string lights = "/lights:" + std::to_string(n);
    limit(benchmark::RegisterBenchmark(("Frame/clshade_specialised" + lights).c_str(), BM_Clshade, Variant::Specialised,
                                       n));
    limit(benchmark::RegisterBenchmark(("Frame/clshade_general" + lights).c_str(), BM_Clshade, Variant::General, n));
    limit(benchmark::RegisterBenchmark(("Frame/openmp" + lights).c_str(), BM_OpenMP, n));
  }
  for (int n : kCullingCounts)
    for (bool on : {true, false}) {
      auto* b = benchmark::RegisterBenchmark(
          ("Culling/" + std::string(on ? "on" : "off") + "/lights:" + std::to_string(n)).c_str(), BM_Culling, n, on);
      b->UseManualTime()->Unit(benchmark::kMillisecond);
      if (n >= 1024) b->Iterations(on ? 5 : 2);
    }
  register_cull_frames(false);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (!g_ms.empty() || g_copy_gbs > 0 || g_fma_gflops > 0 || !g_cull_ms[0].empty() || !g_cull_ms[1].empty())
    print_summary(bg, load_before);  // not for --benchmark_list_tests
  return print_cull_frames(load_before) ? 1 : 0;  // a culled image that differs from culling off fails the run
}
