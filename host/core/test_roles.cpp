// SPEC s.3's texture roles in the kernels against the double reference: light maps on either uv
// set with HDR texels, normal maps ("+y" and "-y", tangents with T.W = -1), bump maps with scales
// from 0 to 1e3, and the tangents that leave the map out (zero, parallel to the normal, not
// finite). Fresh random scenes, seed printed (common.hpp). One specialised variant holds all
// three roles, so the suite pays for few kernel builds.
#include <cfloat>
#include <cmath>
#include <cstring>

#include "common.hpp"

namespace clshade::test {
namespace {

// A height field or normal map texture in code (linear: raw values).
Texture map_texture(Random& r, int w, int h, bool normal) {
  Texture t = random_texture(r, w, h);
  t.color_space = ColorSpace::Raw;
  // Facing out, t.z = 2 c.z - 1 >= 0.5, as real maps are: the sum t.x T' + t.y B' + t.z n0 is
  // then at least 0.5 long, and its direction well conditioned (near a zero sum it is not:
  // docs/NUMERICS.md).
  if (normal)
    for (size_t k = 0; k < t.texels.size(); k += 4) t.texels[k + 2] = r.uniform(0.75, 1.0);
  // Float texels, as the kernel holds them: a bump map's derivative multiplies each texel's
  // rounding by W |scale| (62 x 1e3 x 6e-8 = 4e-3 of a normal's length at scale 1e3), an input's
  // error that no float kernel undoes (docs/NUMERICS.md); the bound is the kernel's own.
  for (double& v : t.texels) v = double(float(v));
  return t;
}

// A random scene whose materials take the roles: material 0 a light map on uv0, 1 a light map
// on uv1 and a normal map ("+y"), 2 a normal map "-y" with a scale, 3 a bump map of scale up to
// 1e3, 4 a bump map with a light map, 5 none (unlit with maps: SPEC applies none of them).
// Colours, texels, sizes, positions and scales are random; what the kernel variant depends on
// (models, integer shininess, filters and wraps, light types) is fixed, so that the tests share
// one specialised build.
Scene roles_scene(Random& r, int n_lights) {
  Scene s = random_scene(r, std::max(n_lights, 3), 6, 2);
  s.textures[0].filter = Filter::Linear, s.textures[0].wrap = Wrap::Repeat;
  s.textures[1].filter = Filter::Nearest, s.textures[1].wrap = Wrap::Mirror;
  // HDR light map (Quake 3's overbright lightmaps, baked irradiance above 1).
  Texture lm = random_texture(r, r.integer(2, 17), r.integer(2, 17));
  lm.filter = Filter::Linear, lm.wrap = Wrap::Clamp;
  for (double& v : lm.texels) v *= r.chance(0.3) ? 40.0 : 1.0;
  s.textures.push_back(lm);  // 2
  Texture nm = map_texture(r, r.integer(2, 33), r.integer(2, 33), true);
  nm.filter = Filter::Linear, nm.wrap = Wrap::Repeat;
  s.textures.push_back(nm);  // 3
  Texture hm = map_texture(r, r.integer(2, 65), r.integer(2, 65), false);
  hm.filter = Filter::Nearest, hm.wrap = Wrap::Clamp;
  s.textures.push_back(hm);  // 4
  const SpecularModel models[] = {SpecularModel::Phong, SpecularModel::BlinnPhong, SpecularModel::CookTorrance,
                                  SpecularModel::Phong, SpecularModel::None, SpecularModel::Phong};
  const double shininess[] = {16, 32, 1, 7.5, 1, 16};
  for (std::size_t k = 0; k < s.materials.size(); ++k) {
    Material& m = s.materials[k];
    m.lit = true;
    m.specular = models[k];
    m.shininess = shininess[k];
  }
  s.materials[0].texture0 = 0, s.materials[0].texture1 = 1;
  s.materials[0].light_map = {2, 0, r.uniform(0, 3)};
  s.materials[1].light_map = {2, 1, r.uniform(0, 3)};
  s.materials[1].normal_map = {3, 1, false};
  s.materials[2].normal_map = {3, r.uniform(-2, 2), true};
  const double scales[] = {0, 1e-3, 0.1, 1, 10, 1e3};
  s.materials[3].bump_map = {4, scales[r.integer(0, 5)] * (r.chance(0.5) ? 1 : -1)};
  s.materials[4].bump_map = {1, r.uniform(0, 0.2)};  // the mirror-wrapped texture
  s.materials[4].light_map = {2, r.integer(0, 1), 1};
  s.materials[5].lit = false;
  s.materials[5].normal_map = {3, 1, false};
  s.materials[5].light_map = {2, 1, 1};
  // One light of each type, the point light with a range and a distance term.
  s.lights[0].type = LightType::Point, s.lights[0].range = r.uniform(2, 8), s.lights[0].attenuation[1] = 0.2;
  s.lights[1].type = LightType::Directional, s.lights[1].direction = r.unit();
  s.lights[2].type = LightType::Spot, s.lights[2].cutoff_deg = r.uniform(20, 80);
  std::printf("[ roles    ] bump scale %g, light map %dx%d, normal map %dx%d, height map %dx%d, %zu lights\n",
              s.materials[3].bump_map.scale, s.textures[2].width, s.textures[2].height, s.textures[3].width,
              s.textures[3].height, s.textures[4].width, s.textures[4].height, s.lights.size());
  return s;
}

// Random tangents: mostly perpendicular-ish to N with either sign of T.W, some of any direction,
// and the degenerate ones SPEC leaves without a map: zero, parallel to N, not finite.
void add_random_tangents(Random& r, GBuffer& g) {
  g.add_tangents();
  for (size_t i = 0; i < g.pixels(); ++i) {
    const Vec3 t = r.unit();
    const double len = r.chance(0.1) ? std::pow(10.0, r.uniform(-20, 20)) : 1.0;
    g.tx[i] = float(t[0] * len), g.ty[i] = float(t[1] * len), g.tz[i] = float(t[2] * len);
    g.tw[i] = r.chance(0.5) ? -1.0f : 1.0f;
    if (r.chance(0.05)) {
      switch (r.integer(0, 3)) {
        case 0: g.tx[i] = g.ty[i] = g.tz[i] = 0; break;
        case 1: g.tx[i] = 2 * g.nx[i], g.ty[i] = 2 * g.ny[i], g.tz[i] = 2 * g.nz[i]; break;  // along N
        case 2: g.ty[i] = NAN; break;
        default: g.tz[i] = -INFINITY; break;
      }
    }
  }
}

TEST(Roles, RandomScenesAgreeWithTheReference) {
  Random r("Roles.Random");
  for (int round = 0; round < 3; ++round) {
    const Scene s = roles_scene(r, r.integer(0, 6));
    GBuffer g = random_gbuffer(r, 61, 37, int(s.materials.size()));
    add_random_tangents(r, g);
    expect_agreement(s, g, "roles, specialised, round " + std::to_string(round));
  }
}

TEST(Roles, GeneralVariantAndDeviceBuffersAgree) {
  Random r("Roles.General");
  const Scene s = roles_scene(r, 4);
  GBuffer g = random_gbuffer(r, 40, 24, int(s.materials.size()));
  add_random_tangents(r, g);
  const KernelConfig general = kernel_config(s, context(), Variant::General);
  const Judgement a = expect_agreement(s, g, "roles, general", &general);
  // The same frame from device buffers, bit for bit the host path's.
  Renderer renderer(context(), s);
  Image k(g.width, g.height);
  renderer.shade(g, k);
  const cl::Buffer out = poisoned_output(g.pixels());
  renderer.shade(upload_gbuffer(g), out);
  const std::vector<float> v = read_back(out, g.pixels());
  EXPECT_TRUE(v == k.rgba) << "device G-buffer with tangents differs from the host path";
  (void)a;
}

// Where the tangent is zero, parallel to N or not finite, the map is not applied: the pixel is
// bit for bit the one a material without the map (same colours) gives.
TEST(Roles, DegenerateTangentsLeaveTheNormalAsItIs) {
  Random r("Roles.Degenerate");
  Scene s = roles_scene(r, 3);
  // Material 0 now: material 1's colours without its maps (the light map moves off, too).
  s.materials[0] = s.materials[1];
  s.materials[0].normal_map = {};
  s.materials[0].light_map = {};
  s.materials[1].light_map = {};
  s.materials[2] = s.materials[0];
  s.materials[2].bump_map = {4, 5.0};
  GBuffer g = random_gbuffer(r, 32, 8, 1);
  g.add_tangents();
  for (size_t i = 0; i < g.pixels(); ++i) {
    // Pairs of pixels (2k, 2k + 1) at the same point: the first without a map, the second with one.
    if (i % 2) {
      g.px[i] = g.px[i - 1], g.py[i] = g.py[i - 1], g.pz[i] = g.pz[i - 1];
      g.nx[i] = g.nx[i - 1], g.ny[i] = g.ny[i - 1], g.nz[i] = g.nz[i - 1];
      g.u0[i] = g.u0[i - 1], g.v0[i] = g.v0[i - 1], g.u1[i] = g.u1[i - 1], g.v1[i] = g.v1[i - 1];
    }
    g.material[i] = i % 2 == 0 ? 0 : (i % 4 == 1 ? 1 : 2);
    const int kind = int(i / 2) % 5;
    const float n[3] = {g.nx[i], g.ny[i], g.nz[i]};
    const float t[5][3] = {{0, 0, 0}, {n[0], n[1], n[2]}, {-3 * n[0], -3 * n[1], -3 * n[2]}, {NAN, 0, 1}, {INFINITY, 1, 0}};
    g.tx[i] = t[kind][0], g.ty[i] = t[kind][1], g.tz[i] = t[kind][2];
  }
  Renderer renderer(context(), s);
  Image k(g.width, g.height);
  std::fill(k.rgba.begin(), k.rgba.end(), NAN);
  renderer.shade(g, k);
  size_t pairs = 0;
  for (size_t i = 1; i < g.pixels(); i += 2) {
    if (is_background(g, i)) continue;
    EXPECT_EQ(std::memcmp(&k.rgba[4 * i], &k.rgba[4 * (i - 1)], 16), 0)
        << "pixel " << i << ": tangent (" << g.tx[i] << ", " << g.ty[i] << ", " << g.tz[i] << ") applied its map";
    ++pairs;
  }
  EXPECT_GT(pairs, 100u);
  expect_within_bound(s, g, k, "degenerate tangents");
}

// A tangent 1e-4 of |T| off the normal's line is on the threshold; just above it the map applies
// (the tangent frame is formed without cancellation: the result is within the stated bound even
// for tangents 1.0001e-4 off N).
TEST(Roles, NearlyParallelTangentsKeepTheirAccuracy) {
  Random r("Roles.NearlyParallel");
  Scene s = roles_scene(r, 4);
  GBuffer g = random_gbuffer(r, 48, 16, int(s.materials.size()));
  g.add_tangents();
  for (size_t i = 0; i < g.pixels(); ++i) {
    // T = N + e P, P a unit vector perpendicular to N: |T - (T.n) n| / |T| ~ e.
    const Vec3 a = r.unit();
    const double N[3] = {g.nx[i], g.ny[i], g.nz[i]};
    const double nn = std::sqrt(N[0] * N[0] + N[1] * N[1] + N[2] * N[2]);
    if (!(nn > 0) || !std::isfinite(nn)) continue;
    const double n[3] = {N[0] / nn, N[1] / nn, N[2] / nn};
    const double d = a[0] * n[0] + a[1] * n[1] + a[2] * n[2];
    double p[3] = {a[0] - d * n[0], a[1] - d * n[1], a[2] - d * n[2]};
    const double pl = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    const double e = std::pow(10.0, r.uniform(-3.99, -1));
    for (double& c : p) c = c / pl * e;
    g.tx[i] = float(n[0] + p[0]), g.ty[i] = float(n[1] + p[1]), g.tz[i] = float(n[2] + p[2]);
    g.tw[i] = r.chance(0.5) ? 1.0f : -1.0f;
  }
  expect_agreement(s, g, "tangents 1e-4 to 1e-1 off the normal");
}

TEST(Roles, TangentsAreRequiredAndNamed) {
  Random r("Roles.Required");
  const Scene s = roles_scene(r, 1);
  GBuffer g = random_gbuffer(r, 8, 4, int(s.materials.size()));  // no tangent planes
  Renderer renderer(context(), s);
  Image k;
  try {
    renderer.shade(g, k);
    ADD_FAILURE() << "a G-buffer without tangents shaded a normal-mapped scene";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "T.X") << e.what();
  }
  try {
    validate_gbuffer(g, s, "g.exr");
    ADD_FAILURE() << "validate_gbuffer accepted a G-buffer without tangents";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "T.X") << e.what();
  }
  DeviceGBuffer d = upload_gbuffer(g);
  const cl::Buffer out = poisoned_output(g.pixels());
  try {
    renderer.shade(d, out);
    ADD_FAILURE() << "a device G-buffer without tangents shaded a normal-mapped scene";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "T.X") << e.what();
  }
  // A scene whose maps are all on unlit materials reads no tangent.
  Scene unlit = s;
  for (Material& m : unlit.materials) m.lit = false;
  Renderer plain(context(), unlit);
  EXPECT_NO_THROW(plain.shade(g, k));
}

// The interleaved half targets carry no tangent: a lit material with a normal or bump map is
// refused (docs/DECISIONS.md); octahedral normals carry the tangent as float planes beside them.
TEST(Roles, LayoutsCarryOrRefuseTheTangent) {
  Random r("Roles.Layouts");
  Scene s = roles_scene(r, 3);
  KernelConfig c = kernel_config(s, context());
  c.layout.interleaved_half = true;
  try {
    Renderer renderer(context(), s, c);
    ADD_FAILURE() << "interleaved targets accepted a normal map";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "materials[1].normal_map") << e.what();
  }
  GBuffer g = random_gbuffer(r, 40, 16, int(s.materials.size()));
  add_random_tangents(r, g);
  KernelConfig oct = kernel_config(s, context());
  oct.layout.octahedral_normals = true;
  Renderer renderer(context(), s, oct);
  Image k(g.width, g.height);
  std::fill(k.rgba.begin(), k.rgba.end(), NAN);
  renderer.shade(with_octahedral_normals(g), k);
  expect_within_bound(s, with_decoded_normals(with_octahedral_normals(g)), k, "roles, octahedral normals");
}

// The fp64 mode shades the roles as the reference does.
TEST(Roles, Fp64ModeAgrees) {
  if (!precision_supported(context(), Precision::Fp64)) GTEST_SKIP() << "no cl_khr_fp64";
  Random r("Roles.Fp64");
  const Scene s = roles_scene(r, 3);
  GBuffer g = random_gbuffer(r, 24, 16, int(s.materials.size()));
  add_random_tangents(r, g);
  const KernelConfig c = kernel_config(s, context(), Variant::General, Precision::Fp64);
  expect_agreement(s, g, "roles, fp64", &c);
}

// Without roles the build options are those of a kernel without them: no role switch named.
TEST(Roles, SceneWithoutRolesNamesNoRoleSwitch) {
  Random r("Roles.None");
  const Scene s = random_scene(r, 3);
  const std::string o = kernel_config(s, context()).build_options();
  for (const char* sw : {"LIGHT_MAP", "NORMAL_MAP", "BUMP_MAP"}) EXPECT_EQ(o.find(sw), std::string::npos) << o;
  Random r2("Roles.Some");
  const std::string w = kernel_config(roles_scene(r2, 1), context()).build_options();
  for (const char* sw : {"-DHAS_LIGHT_MAP=1", "-DHAS_NORMAL_MAP=1", "-DHAS_BUMP_MAP=1"})
    EXPECT_NE(w.find(sw), std::string::npos) << w;
}

}  // namespace
}  // namespace clshade::test
