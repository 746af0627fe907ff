// The G-buffer input layouts besides float planes (GBufferLayout, kernel_config.hpp): octahedral
// normals in two channels, and three interleaved half RGBA targets. Each against the double
// reference on the G-buffer it encodes (decoded in double), with the stated bound
// (common.hpp); the interleaved targets also bit for bit against the half-gbuffer mode's half
// planes, which hold the same values.
#include <algorithm>
#include <cmath>

#include "common.hpp"

namespace clshade::test {
namespace {

KernelConfig config_for(const Scene& s, bool octahedral, bool interleaved) {
  KernelConfig c = kernel_config(s, context());
  c.layout.octahedral_normals = octahedral;
  c.layout.interleaved_half = interleaved;
  return c;
}

// One half RGBA target from three planes (a fourth of zeros where `d` is null).
std::vector<std::uint16_t> target(const std::vector<float>& a, const std::vector<float>& b, const std::vector<float>& c,
                                  const std::vector<float>* d) {
  std::vector<std::uint16_t> t(a.size() * 4);
  for (size_t i = 0; i < a.size(); ++i) {
    t[4 * i] = float_to_half(a[i]);
    t[4 * i + 1] = float_to_half(b[i]);
    t[4 * i + 2] = float_to_half(c[i]);
    t[4 * i + 3] = d ? float_to_half((*d)[i]) : 0;
  }
  return t;
}

cl::Buffer device_copy(const std::vector<std::uint16_t>& v) {
  cl_int err = CL_SUCCESS;
  cl::Buffer b(context().context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, v.size() * 2,
               const_cast<std::uint16_t*>(v.data()), &err);
  EXPECT_EQ(err, CL_SUCCESS);
  return b;
}

TEST(Layouts, OctahedralRoundTrip) {
  Random r("Layouts.OctahedralRoundTrip");
  for (int i = 0; i < 10000; ++i) {
    const Vec3 n = r.unit();
    const double len = r.uniform(0.01, 100);
    const std::array<float, 2> e = octahedral_encode(n[0] * len, n[1] * len, n[2] * len);
    // The upper half inside the diamond |u| + |v| <= 1, the lower half folded into the square's corners.
    ASSERT_TRUE(std::abs(e[0]) <= 1 && std::abs(e[1]) <= 1) << e[0] << " " << e[1];
    ASSERT_EQ(std::abs(e[0]) + std::abs(e[1]) <= 1.0f + 1e-6f, n[2] >= 0 || std::abs(n[2]) < 1e-6) << "normal " << i;
    const std::array<double, 3> d = octahedral_decode(e[0], e[1]);
    const double l = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    // The pair's float rounding (2^-24 relative) turns the direction by a few 1e-8.
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(d[size_t(c)] / l, n[size_t(c)], 2e-7) << "normal " << i;
  }
  for (const Vec3& n : {Vec3{0, 0, 0}, Vec3{NAN, 0, 1}, Vec3{INFINITY, 0, 0}}) {
    const std::array<float, 2> e = octahedral_encode(n[0], n[1], n[2]);
    EXPECT_TRUE(std::isnan(e[0]) && std::isnan(e[1])) << "a background normal encodes as NaN";
  }
}

// Octahedral normals, host and device G-buffers (nz empty and null): within the bound of the
// reference on the decoded normals, and the background counted as the planar G-buffer's.
TEST(Layouts, OctahedralNormalsAgainstTheReference) {
  Random r("Layouts.OctahedralNormalsAgainstTheReference");
  const Scene s = random_scene(r, 12);
  const GBuffer planar = random_gbuffer(r, 45, 31, 4);
  const GBuffer encoded = with_octahedral_normals(planar);
  const GBuffer decoded = with_decoded_normals(encoded);
  ASSERT_TRUE(encoded.nz.empty());
  Renderer renderer(context(), s, config_for(s, true, false));
  Image k(planar.width, planar.height);
  std::fill(k.rgba.begin(), k.rgba.end(), NAN);
  renderer.shade(encoded, k);
  expect_within_bound(s, decoded, k, "octahedral, host planes");
  size_t bg = 0;
  for (size_t i = 0; i < planar.pixels(); ++i) bg += is_background(planar, i);
  EXPECT_EQ(renderer.stats().frame.background_pixels, bg);

  GBuffer pair = encoded;
  pair.nz = pair.nx;  // upload_gbuffer wants every plane; the device G-buffer then drops nz
  DeviceGBuffer e = upload_gbuffer(pair);
  e.nz = cl::Buffer();
  const cl::Buffer out = poisoned_output(planar.pixels());
  renderer.shade(e, out);
  const std::vector<float> v = read_back(out, planar.pixels());
  EXPECT_TRUE(v == k.rgba) << "device G-buffer with octahedral normals differs from the host path";
}

// Interleaved half RGBA targets (position, normal, uvs), as device buffers: the same image bit
// for bit as the half-gbuffer mode's ten half planes (same values, same arithmetic), and within
// the bound of the reference on the half-rounded G-buffer. With octahedral normals in the normal
// target too.
TEST(Layouts, InterleavedHalfTargets) {
  Random r("Layouts.InterleavedHalfTargets");
  const Scene s = random_scene(r, 9);
  const GBuffer g = random_gbuffer(r, 41, 27, 4);
  const GBuffer h = rounded_to_half(g);

  KernelConfig planes = kernel_config(s, context(), Variant::Specialised, Precision::HalfGBuffer);
  Renderer half_planes(context(), s, planes);
  Image expected;
  half_planes.shade(g, expected);

  Renderer interleaved(context(), s, config_for(s, false, true));
  DeviceGBuffer d;
  d.width = g.width;
  d.height = g.height;
  d.px = device_copy(target(g.px, g.py, g.pz, nullptr));
  d.nx = device_copy(target(g.nx, g.ny, g.nz, nullptr));
  d.u0 = device_copy(target(g.u0, g.v0, g.u1, &g.v1));
  d.material = upload_gbuffer(g).material;
  const cl::Buffer out = poisoned_output(g.pixels());
  interleaved.shade(d, out);
  Image k(g.width, g.height);
  k.rgba = read_back(out, g.pixels());
  EXPECT_TRUE(k.rgba == expected.rgba) << "interleaved targets differ from the half planes";
  expect_within_bound(s, h, k, "interleaved half targets");

  // Octahedral normals in the normal target's x and y.
  const GBuffer oct = with_octahedral_normals(g);
  GBuffer oct_half = h;
  for (size_t i = 0; i < g.pixels(); ++i) {
    oct_half.nx[i] = half_to_float(float_to_half(oct.nx[i]));
    oct_half.ny[i] = half_to_float(float_to_half(oct.ny[i]));
  }
  oct_half.nz.clear();
  Renderer both(context(), s, config_for(s, true, true));
  d.nx = device_copy(target(oct.nx, oct.ny, oct.nx, nullptr));
  both.shade(d, out);
  k.rgba = read_back(out, g.pixels());
  expect_within_bound(s, with_decoded_normals(oct_half), k, "interleaved half targets, octahedral normals");

  // A host G-buffer cannot be in this layout: refused before anything runs.
  Image none;
  EXPECT_THROW(interleaved.shade(g, none), InputError);
  EXPECT_TRUE(none.rgba.empty());
}


// --- Position from depth ---------------------------------------------------------------------

// Random normals, uvs and materials (common.hpp's G-buffer), with depths along the camera's axis
// from 0.5 to `far` (log-uniform) in place of positions, and some background depths.
GBuffer depth_gbuffer(Random& r, int w, int h, double far) {
  GBuffer g = random_gbuffer(r, w, h, 4);
  g.depth.resize(g.pixels());
  for (size_t i = 0; i < g.pixels(); ++i) {
    g.depth[i] = float(0.5 * std::pow(far / 0.5, r.uniform(0, 1)));
    if (!std::isfinite(g.px[i]) || !std::isfinite(g.pz[i])) g.depth[i] = r.chance(0.5) ? INFINITY : 1e10f;
  }
  g.px.clear();
  g.py.clear();
  g.pz.clear();
  return g;
}

KernelConfig depth_config(const Scene& s, GBufferLayout::Position position) {
  KernelConfig c = kernel_config(s, context());
  c.layout.position = position;
  return c;
}

// SPEC s.5's depth with the scene's camera, P rebuilt in the kernel: against the reference, which
// rebuilds P from the same depth in double; host and device G-buffers; culled and unculled bit
// for bit (the culling boxes rebuild the same positions); a camera far from the origin.
TEST(Layouts, DepthWithTheSceneCamera) {
  Random r("Layouts.DepthWithTheSceneCamera");
  for (const double offset : {0.0, 1e4}) {
    Scene s = random_scene(r, 10);
    for (Light& l : s.lights)
      if (l.type != LightType::Directional) l.range = r.uniform(3, 30);  // culled
    s.eye = {offset + 0.3, -0.2, offset + 6};
    Camera cam;
    cam.target = {offset, 0, offset};
    cam.up = {0, 1, 0};
    cam.fov_deg = 50;
    s.camera = cam;
    s.gbuffer = "in-memory";  // a scene's camera belongs with a G-buffer (scene_check)
    for (Light& l : s.lights)
      for (int k : {0, 2}) l.position[size_t(k)] += offset;
    const GBuffer g = depth_gbuffer(r, 43, 29, 40);
    Renderer renderer(context(), s, depth_config(s, GBufferLayout::Position::Depth));
    Image k(g.width, g.height);
    std::fill(k.rgba.begin(), k.rgba.end(), NAN);
    renderer.shade(g, k);
    const std::string what = "depth and camera, eye " + std::to_string(offset) + " from the origin";
    expect_within_bound(s, g, k, what);
    size_t bg = 0;
    for (size_t i = 0; i < g.pixels(); ++i) bg += is_background(g, i);
    EXPECT_EQ(renderer.stats().frame.background_pixels, bg) << what;
    EXPECT_TRUE(renderer.stats().frame.cull.culled) << what;

    renderer.set_culling(false);
    Image unculled;
    renderer.shade(g, unculled);
    EXPECT_TRUE(unculled.rgba == k.rgba) << what << ": culled and unculled differ";

    GBuffer planes = g;
    planes.px = g.depth;  // upload_gbuffer wants every plane: px carries the depth
    planes.py = planes.pz = g.depth;
    DeviceGBuffer d = upload_gbuffer(planes);
    d.py = d.pz = cl::Buffer();
    renderer.set_culling(true);
    const cl::Buffer out = poisoned_output(g.pixels());
    renderer.shade(d, out);
    EXPECT_TRUE(read_back(out, g.pixels()) == k.rgba) << what << ": the device G-buffer differs";
  }
}

// 4 x 4 inverse by Gauss-Jordan with partial pivoting, in double.
std::array<double, 16> inverse4(std::array<double, 16> a) {
  std::array<double, 16> inv{};
  for (int i = 0; i < 4; ++i) inv[size_t(5 * i)] = 1;
  for (int c = 0; c < 4; ++c) {
    int p = c;
    for (int r = c + 1; r < 4; ++r)
      if (std::abs(a[size_t(4 * r + c)]) > std::abs(a[size_t(4 * p + c)])) p = r;
    for (int k = 0; k < 4; ++k) {
      std::swap(a[size_t(4 * c + k)], a[size_t(4 * p + k)]);
      std::swap(inv[size_t(4 * c + k)], inv[size_t(4 * p + k)]);
    }
    const double d = a[size_t(5 * c)];
    for (int k = 0; k < 4; ++k) a[size_t(4 * c + k)] /= d, inv[size_t(4 * c + k)] /= d;
    for (int r = 0; r < 4; ++r) {
      if (r == c) continue;
      const double f = a[size_t(4 * r + c)];
      for (int k = 0; k < 4; ++k) a[size_t(4 * r + k)] -= f * a[size_t(4 * c + k)], inv[size_t(4 * r + k)] -= f * inv[size_t(4 * c + k)];
    }
  }
  return inv;
}

// The game-engine form: a depth buffer's d (0 at the near plane, 1 at the far one) with the
// inverse of a right-handed look-at times perspective matrix, near 0.1 and far 1000. Depths go
// out to 900, where w = 1 / z_view nearly cancels in the matrix's last row: the kernel's float
// pairs hold P to float's accuracy there. The reference takes P rebuilt from the same float d in
// double and rounded to float once, as positions_from_depth() does for the camera form.
TEST(Layouts, DepthWithAnInverseViewProjection) {
  Random r("Layouts.DepthWithAnInverseViewProjection");
  for (const double offset : {0.0, 1e5}) {
  Scene s = random_scene(r, 8);
  for (Light& l : s.lights)
    for (double& c : l.position) c += offset;
  const int W = 47, H = 31;
  const double n = 0.1, f = 1000, t = std::tan(25 * 3.14159265358979 / 180), aspect = double(W) / H;
  const Vec3 eye{offset + 0.4, offset + 0.3, offset + 8}, fwd{-0.05, -0.04, -1};
  const double fl = std::sqrt(fwd[0] * fwd[0] + fwd[1] * fwd[1] + fwd[2] * fwd[2]);
  const Vec3 F{fwd[0] / fl, fwd[1] / fl, fwd[2] / fl};
  Vec3 R{-F[2], 0, F[0]};  // F x (0, 1, 0)
  const double rl = std::sqrt(R[0] * R[0] + R[2] * R[2]);
  R = {R[0] / rl, 0, R[2] / rl};
  const Vec3 U{R[1] * F[2] - R[2] * F[1], R[2] * F[0] - R[0] * F[2], R[0] * F[1] - R[1] * F[0]};
  auto dot3 = [](const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  const std::array<double, 16> view = {R[0], R[1], R[2], -dot3(R, eye), U[0], U[1], U[2], -dot3(U, eye),
                                       -F[0], -F[1], -F[2], dot3(F, eye), 0, 0, 0, 1};
  const std::array<double, 16> proj = {1 / (aspect * t), 0, 0, 0, 0, 1 / t, 0, 0,
                                       0, 0, f / (n - f), n * f / (n - f), 0, 0, -1, 0};
  std::array<double, 16> vp{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) vp[size_t(4 * i + j)] += proj[size_t(4 * i + k)] * view[size_t(4 * k + j)];
  const std::array<double, 16> inv = inverse4(vp);

  GBuffer g = random_gbuffer(r, W, H, 4);  // its normals, uvs and materials
  GBuffer meaning = g;
  g.depth.resize(g.pixels());
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + size_t(x);
      const double z_view = 0.5 * std::pow(900 / 0.5, r.uniform(0, 1));
      float d = float((f / (n - f) * -z_view + n * f / (n - f)) / z_view);
      if (!std::isfinite(g.px[i]) || !std::isfinite(g.pz[i])) d = NAN;
      g.depth[i] = d;
      const double v[4] = {2 * (x + 0.5) / W - 1, 1 - 2 * (y + 0.5) / H, double(d), 1};
      double p[4] = {0, 0, 0, 0};
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) p[a] += inv[size_t(4 * a + b)] * v[b];
      // The reference takes the scene moved back to the origin (the model is invariant under
      // translation), so that its float positions keep their fraction.
      meaning.px[i] = float(p[0] / p[3] - offset);
      meaning.py[i] = float(p[1] / p[3] - offset);
      meaning.pz[i] = float(p[2] / p[3] - offset);
    }
  g.px = g.py = g.pz = g.depth;  // only px is read: it holds d
  Scene scene = s;
  scene.eye = eye;
  Renderer renderer(context(), scene, depth_config(scene, GBufferLayout::Position::DepthNDC));
  Scene moved = scene;
  for (double& c : moved.eye) c -= offset;
  for (Light& l : moved.lights)
    for (double& c : l.position) c -= offset;
  Image k(W, H);
  EXPECT_THROW(renderer.shade(g, k), InputError);  // the matrix is not set yet
  renderer.set_inverse_view_projection(inv);
  std::fill(k.rgba.begin(), k.rgba.end(), NAN);
  renderer.shade(g, k);
  expect_within_bound(moved, meaning, k,
                      "NDC depth and an inverse view-projection, out to 900, eye " + std::to_string(offset) + " from the origin");
  }
}

}  // namespace
}  // namespace clshade::test
