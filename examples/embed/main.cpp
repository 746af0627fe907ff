// clshade inside another program: the program makes its own G-buffer in memory (an analytic
// sphere over a plane, ray-cast per pixel below), builds the scene in code, shades a few frames
// with a moving light and eye through one Renderer (update() per frame: no rebuild, no new
// buffer), and writes the last frame as a PNG.
//
//   embed [OUT.png]     (default embed.png; the device: CLSHADE_DEVICE, else PoCL's CPU device)
#include <clshade/context.hpp>   // clshade::clshade (core)
#include <clshade/gbuffer.hpp>
#include <clshade/image.hpp>     // write_image: clshade::io
#include <clshade/renderer.hpp>
#include <clshade/scene.hpp>
#include <clshade/version.hpp>

#include <cmath>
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

}  // namespace

int main(int argc, char** argv) {
  const char* out = argc > 1 ? argv[1] : "embed.png";
  try {
    clshade::Context context;  // PoCL's CPU device, or CLSHADE_DEVICE
    std::printf("clshade %s on %s\n", CLSHADE_VERSION_STRING, context.info().name.c_str());

    // The scene in code: a grey floor, a red Blinn-Phong ball, one point light.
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
    light.intensity = {1.2, 1.2, 1.2};
    light.attenuation = {1, 0, 0.01};
    scene.lights = {light};

    // One renderer for every frame: its kernel is built (or taken from the cache) once. The
    // G-buffer and image are kept from frame to frame, so on a CPU device the buffers over them
    // are made once too.
    clshade::Renderer renderer(context, scene);
    clshade::GBuffer g(320, 240);
    clshade::Image image;
    const int frames = 4;
    for (int k = 0; k < frames; ++k) {
      // The light circles above the ball; the eye swings a quarter turn around it, looking down
      // enough that the floor fills the frame (background pixels would be transparent: A = 0).
      const double a = 2 * std::numbers::pi * k / frames, b = 0.5 * std::numbers::pi * k / frames;
      scene.lights[0].position = {3 * std::cos(a), 4, 3 * std::sin(a)};
      scene.eye = {6 * std::sin(b), 4.5, 6 * std::cos(b)};
      fill_gbuffer(g, scene.eye, {0, 0.5, 0});

      renderer.update(scene);  // new eye and light: uploaded, nothing rebuilt
      renderer.shade(g, image);
      const clshade::FrameStats& s = renderer.stats();
      std::printf("frame %d: %.3f ms on the device%s\n", k, s.frame.device_ms, s.lifetime.rebuilt ? " (rebuilt)" : "");
    }

    clshade::write_image(image, out);  // 8-bit sRGB PNG (clshade::io)
    std::printf("wrote %s\n", out);
  } catch (const clshade::Error& e) {
    std::fprintf(stderr, "embed: %s\n", e.what());
    return 1;
  }
  return 0;
}
