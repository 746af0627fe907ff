// clshade inside another program: the program makes its own G-buffers in memory (an analytic
// sphere over a plane, ray-cast per pixel below), builds the scene in code (64 ranged point
// lights circling the ball), and shades a 1280x720 animation through one Renderer, twice: frame
// by frame with shade(), then with two frames in flight through enqueue() and collect(), the
// program ray-casting the next G-buffer while the device shades the last one. It prints each
// frame's device time (shading and culling apart) and writes the last frame as a PNG.
//
//   embed [OUT.png] [FRAMES]   (default embed.png, 30 frames; the device: CLSHADE_DEVICE, else
//                              PoCL's CPU device)
#include <clshade/context.hpp>   // clshade::clshade (core)
#include <clshade/gbuffer.hpp>
#include <clshade/image.hpp>     // write_image: clshade::io
#include <clshade/renderer.hpp>
#include <clshade/scene.hpp>
#include <clshade/version.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <limits>
#include <numbers>

namespace {

using clshade::Vec3;

Vec3 add(Vec3 a, Vec3 b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec3 sub(Vec3 a, Vec3 b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 scale(Vec3 a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot(Vec3 a, Vec3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(Vec3 a, Vec3 b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
Vec3 normalize(Vec3 a) { return scale(a, 1 / std::sqrt(dot(a, a))); }

constexpr Vec3 kCenter{0, 1, 0};  // the sphere (material 1), radius 1, resting on y = 0 (material 0)
constexpr int kFloor = 0, kBall = 1;

// What a pinhole camera at `eye` looking at `target` (60 degree vertical field of view) sees, one
// ray per pixel. A pixel that hits nothing keeps a zero normal: background.
void fill_gbuffer(clshade::GBuffer& g, Vec3 eye, Vec3 target) {
  const Vec3 forward = normalize(sub(target, eye));
  const Vec3 right = normalize(cross(forward, {0, 1, 0}));
  const Vec3 up = cross(right, forward);
  const double half = std::tan(30 * std::numbers::pi / 180), aspect = double(g.width) / g.height;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const double sx = (2 * (x + 0.5) / g.width - 1) * half * aspect, sy = (1 - 2 * (y + 0.5) / g.height) * half;
      const Vec3 d = normalize(add(forward, add(scale(right, sx), scale(up, sy))));
      double t = std::numeric_limits<double>::infinity();
      int material = -1;
      const Vec3 oc = sub(eye, kCenter);  // sphere: |eye + t d - center|^2 = 1
      const double b = dot(oc, d), disc = b * b - (dot(oc, oc) - 1);
      if (disc >= 0 && -b - std::sqrt(disc) > 0) t = -b - std::sqrt(disc), material = kBall;
      if (d[1] < 0 && -eye[1] / d[1] < t) t = -eye[1] / d[1], material = kFloor;  // plane y = 0
      const Vec3 p = add(eye, scale(d, t));
      const Vec3 n = material == kBall ? sub(p, kCenter) : Vec3{0, 1, 0};
      const std::size_t i = std::size_t(y) * std::size_t(g.width) + std::size_t(x);
      const bool hit = material >= 0;
      g.px[i] = hit ? float(p[0]) : 0, g.py[i] = hit ? float(p[1]) : 0, g.pz[i] = hit ? float(p[2]) : 0;
      g.nx[i] = hit ? float(n[0]) : 0, g.ny[i] = hit ? float(n[1]) : 0, g.nz[i] = hit ? float(n[2]) : 0;
      g.material[i] = hit ? material : 0;  // no textures: the uv planes stay 0
    }
}

// The animation's frame k of n: the lights circle the ball, the eye swings a quarter turn around
// it, looking down enough that the floor fills the frame.
void animate(clshade::Scene& scene, int k, int n) {
  const double t = double(k) / n;
  for (std::size_t i = 0; i < scene.lights.size(); ++i) {
    const double a = 2 * std::numbers::pi * (t + double(i) / double(scene.lights.size()));
    const double r = 1.5 + 2.5 * double(i % 8) / 8;
    scene.lights[i].position = {r * std::cos(a), 0.3 + 0.2 * double(i % 5), r * std::sin(a)};
  }
  const double b = 0.5 * std::numbers::pi * t;
  scene.eye = {6 * std::sin(b), 4.5, 6 * std::cos(b)};
}

void print_frame(const char* how, const clshade::FrameResult& f) {
  std::printf("%s frame %2zu: %.3f ms on the device (shading %.3f, culling %.3f)\n", how, f.number, f.device_ms,
              f.shade_ms, f.cull.ms);
}

}  // namespace

int main(int argc, char** argv) {
  const char* out = argc > 1 ? argv[1] : "embed.png";
  const int frames = argc > 2 ? std::max(2, std::atoi(argv[2])) : 30;
  try {
    clshade::Context context;  // PoCL's CPU device, or CLSHADE_DEVICE
    std::printf("clshade %s on %s\n", CLSHADE_VERSION_STRING, context.info().name.c_str());

    // The scene in code: a grey floor, a red Blinn-Phong ball, 64 point lights of range 2.5.
    clshade::Scene scene;
    scene.ambient = {0.05, 0.05, 0.05};
    scene.background = {0.1, 0.1, 0.15};
    clshade::Material floor, ball;
    floor.kd = {0.6, 0.6, 0.6};
    ball.kd = {0.8, 0.15, 0.1};
    ball.ks = {0.6, 0.6, 0.6};
    ball.shininess = 40;
    ball.specular = clshade::SpecularModel::BlinnPhong;
    scene.materials = {floor, ball};  // indices kFloor, kBall
    clshade::Light light;             // a point light by default
    light.intensity = {0.15, 0.15, 0.15};
    light.attenuation = {1, 0, 0.2};
    light.range = 2.5;  // culled per tile: a pixel takes only the lights that reach it
    scene.lights.assign(64, light);
    animate(scene, 0, frames);

    // One renderer for every frame: its kernel is built (or taken from the cache) once, and the
    // frames change only its frame state (update(): no rebuild). G-buffers and images are kept
    // from frame to frame, so on a CPU device the buffers over them are made once too.
    clshade::Renderer renderer(context, scene);
    clshade::GBuffer g(1280, 720);
    clshade::Image image;
    for (int k = 0; k < frames; ++k) {
      animate(scene, k, frames);
      fill_gbuffer(g, scene.eye, {0, 0.5, 0});
      renderer.update(scene);
      renderer.shade(g, image);
      print_frame("shade()  ", renderer.stats().frame);
    }

    // Two frames in flight: the program fills one G-buffer while the device shades the other.
    // A frame's G-buffer and image stay untouched until collect() has returned it.
    clshade::GBuffer gs[2] = {clshade::GBuffer(1280, 720), clshade::GBuffer(1280, 720)};
    clshade::Image images[2];
    for (int k = 0; k < frames; ++k) {
      if (renderer.outstanding() == 2)
        for (const clshade::FrameResult& f : renderer.collect()) print_frame("enqueue()", f);
      animate(scene, k, frames);
      fill_gbuffer(gs[k % 2], scene.eye, {0, 0.5, 0});
      renderer.update(scene);  // frames in flight keep the scene they were enqueued with
      renderer.enqueue(gs[k % 2], images[k % 2]);
    }
    for (const clshade::FrameResult& f : renderer.collect()) print_frame("enqueue()", f);
    if (images[(frames - 1) % 2].rgba != image.rgba) {
      std::fprintf(stderr, "embed: the last frame differs between shade() and enqueue()\n");
      return 1;
    }

    clshade::write_image(image, out);  // 8-bit sRGB PNG (clshade::io)
    std::printf("wrote %s\n", out);
  } catch (const clshade::Error& e) {
    std::fprintf(stderr, "embed: %s\n", e.what());
    return 1;
  }
  return 0;
}
