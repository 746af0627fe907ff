// The float32 OpenMP peer of clshade's deferred pass (omp_shade.hpp). Built with -O3
// -march=native -fopenmp -ffp-contract=fast -fno-math-errno (bench/CMakeLists.txt): no
// fast-math; -fno-math-errno only lets std::sqrt vectorize (it changes no value).
// `-fopt-info-vec` (CLSHADE_OMP_VEC_REPORT=ON) reports which loops vectorized.
#include "omp_shade.hpp"

#include <omp.h>

#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace omp_peer {
namespace {

using clshade::GBuffer;
using clshade::Image;
using clshade::Scene;

// floor(u) for the texture wrap, vectorizable: GCC does not vectorize std::floor without
// -fno-trapping-math. Exact: truncation then a fix-up for negative non-integers; |u| >= 2^23
// is an integer already (NaN and infinity never come here: they are replaced by 0 first).
inline float floor_f(float u) {
  const float t = float(int32_t(u));
  const float f = t > u ? t - 1.0f : t;
  return std::fabs(u) < 8388608.0f ? f : u;
}

// log2(x) for finite x > 0: x = m 2^e with m in [sqrt(1/2), sqrt(2)), ln(m) = ln(1 + f) by
// Cephes' logf polynomial (relative error about 1e-7 over that range, no cancellation near
// x = 1 where highlights are decided). Subnormal x gives about -127 + log2(m'), which is only
// used to make x^s underflow to 0 for the shininesses of interest.
inline float log2_f(float x) {
  const int32_t bits = std::bit_cast<int32_t>(x);
  int32_t e = ((bits >> 23) & 0xff) - 127;
  float m = std::bit_cast<float>((bits & 0x007fffff) | 0x3f800000);  // [1, 2)
  const bool big = m > 1.41421356f;
  m = big ? 0.5f * m : m;
  e = big ? e + 1 : e;
  const float f = m - 1.0f;
  const float z = f * f;
  float y = 7.0376836292e-2f;
  y = y * f - 1.1514610310e-1f;
  y = y * f + 1.1676998740e-1f;
  y = y * f - 1.2420140846e-1f;
  y = y * f + 1.4249322787e-1f;
  y = y * f - 1.6668057665e-1f;
  y = y * f + 2.0000714765e-1f;
  y = y * f - 2.4999993993e-1f;
  y = y * f + 3.3333331174e-1f;
  y = y * f * z - 0.5f * z;
  const float ln_m = f + y;
  return ln_m * 1.44269504088896341f + float(e);
}

// 2^y for y <= about 0 (x^s with x <= 1), Cephes' exp2f polynomial on [-0.5, 0.5]; 0 below
// about 2^-126.5 (no subnormal results): k = trunc(y - 0.5), which rounds to nearest for
// y <= 0.5, is clamped at -127, whose scale 2^(k + 127) << 23 is the bit pattern of 0.
// Written without a select on y: GCC sinks the arithmetic of `c(y) ? 0 : r` into a branch that
// it then cannot if-convert (the float-to-int conversion), and the loop would not vectorize.
inline float exp2_f(float y) {
  const int32_t k = std::max(int32_t(y - 0.5f), int32_t(-127));
  const float f = std::max(y - float(k), -1.0f);  // stays small where k was clamped
  float p = 1.535336188319500e-4f;
  p = p * f + 1.339887440266574e-3f;
  p = p * f + 9.618437357674640e-3f;
  p = p * f + 5.550332471162809e-2f;
  p = p * f + 2.402264791363012e-1f;
  p = p * f + 6.931472028550421e-1f;
  p = p * f + 1.0f;
  return p * std::bit_cast<float>((k + 127) << 23);
}

// max(x, 0)^s with s >= 0 read at run time: SPEC's 0^0 = 1 and 0^s = 0 for s > 0. s = 0 gives
// exp2(0) = 1 by itself; x <= 0 (s > 0) multiplies by 0 (see exp2_f on selects).
inline float pow_f(float x, float s) {
  const bool pos = x > 0.0f;
  const float r = exp2_f(s * log2_f(pos ? x : 1.0f));
  return r * ((pos || s == 0.0f) ? 1.0f : 0.0f);
}

inline bool finite_f(float x) { return x - x == 0.0f; }  // false for NaN and infinity

// SPEC s.1: background where N is zero or P or N is not finite.
inline bool background(float px, float py, float pz, float nx, float ny, float nz) {
  const bool fin = finite_f(px) & finite_f(py) & finite_f(pz) & finite_f(nx) & finite_f(ny) & finite_f(nz);
  return (!fin) | ((nx == 0.0f) & (ny == 0.0f) & (nz == 0.0f));
}

}  // namespace

int OmpShader::threads() { return omp_get_max_threads(); }

OmpShader::OmpShader(const Scene& scene) {
  auto refuse = [](const std::string& what) { throw std::invalid_argument("OmpShader: " + what); };
  for (const clshade::Light& l : scene.lights) {
    if (l.type != clshade::LightType::Point) refuse("only point lights");
    lx_.push_back(float(l.position[0]));
    ly_.push_back(float(l.position[1]));
    lz_.push_back(float(l.position[2]));
    ir_.push_back(float(l.intensity[0]));
    ig_.push_back(float(l.intensity[1]));
    ib_.push_back(float(l.intensity[2]));
    c1_.push_back(float(l.attenuation[0]));
    c2_.push_back(float(l.attenuation[1]));
    c3_.push_back(float(l.attenuation[2]));
  }
  // Textures, as float, with a white 1x1 texture last for empty slots: sampling stays branch-free.
  const int white = int(scene.textures.size());
  for (const clshade::Texture& t : scene.textures) {
    if (t.filter != clshade::Filter::Nearest || t.wrap != clshade::Wrap::Repeat)
      refuse("only nearest filtering and repeat wrapping");
    tw_.push_back(float(t.width));
    th_.push_back(float(t.height));
    twi_.push_back(t.width);
    thi_.push_back(t.height);
    toff_.push_back(int32_t(texels_.size() / 4));
    tflip_.push_back(t.flip_y ? 1 : 0);
    for (double v : t.texels) texels_.push_back(float(v));
  }
  tw_.push_back(1);
  th_.push_back(1);
  twi_.push_back(1);
  thi_.push_back(1);
  toff_.push_back(int32_t(texels_.size() / 4));
  tflip_.push_back(0);
  texels_.insert(texels_.end(), {1.0f, 1.0f, 1.0f, 1.0f});

  for (const clshade::Material& m : scene.materials) {
    if (!m.lit) refuse("only lit materials");
    int model = 0;
    if (m.specular == clshade::SpecularModel::Phong)
      model = 1;
    else if (m.specular == clshade::SpecularModel::BlinnPhong)
      model = 2;
    else if (m.specular != clshade::SpecularModel::None)
      refuse("only Phong, Blinn-Phong or no specular");
    akr_.push_back(float(scene.ambient[0] * m.ka[0]));
    akg_.push_back(float(scene.ambient[1] * m.ka[1]));
    akb_.push_back(float(scene.ambient[2] * m.ka[2]));
    kdr_.push_back(float(m.kd[0]));
    kdg_.push_back(float(m.kd[1]));
    kdb_.push_back(float(m.kd[2]));
    ksr_.push_back(float(m.ks[0]));
    ksg_.push_back(float(m.ks[1]));
    ksb_.push_back(float(m.ks[2]));
    shin_.push_back(float(m.shininess));
    model_.push_back(model);
    const bool t0 = m.texture0 >= 0, t1 = m.texture1 >= 0;
    tex0_.push_back(t0 ? m.texture0 : white);
    tex1_.push_back(t1 ? m.texture1 : white);
    // T = (1 - w) A + w B: w = mix with both textures, 1 with texture1 alone, else 0 (B white).
    mix_.push_back(float(t0 && t1 ? m.mix : (t1 ? 1.0 : 0.0)));
  }
  if (scene.materials.empty()) refuse("no materials");
  n_materials_ = int(scene.materials.size());
  for (int k = 0; k < 3; ++k) {
    eye_[k] = float(scene.eye[size_t(k)]);
    background_[k] = float(scene.background[size_t(k)]);
  }
}

// One light after another over the chunk's pixels: the pixel loop inside is the SIMD loop, the
// light's parameters are scalars broadcast to it. kPhong / kBlinn: the models present among the
// chunk's lit pixels (both: per-pixel select, and model 0 gets S = 0).
template <bool kPhong, bool kBlinn>
[[gnu::always_inline]] inline void OmpShader::light_loop(int n, const float* px, const float* py, const float* pz,
                                                         const float* nx, const float* ny, const float* nz,
                                                         const float* vx, const float* vy, const float* vz,
                                                         const float* s, const int32_t* model, float* dr, float* dg,
                                                         float* db, float* sr, float* sg, float* sb) const {
  const int n_lights = int(lx_.size());
  for (int l = 0; l < n_lights; ++l) {
    const float qx = lx_[size_t(l)], qy = ly_[size_t(l)], qz = lz_[size_t(l)];
    const float ir = ir_[size_t(l)], ig = ig_[size_t(l)], ib = ib_[size_t(l)];
    const float c1 = c1_[size_t(l)], c2 = c2_[size_t(l)], c3 = c3_[size_t(l)];
#pragma omp simd
    for (int i = 0; i < n; ++i) {
      const float dx = qx - px[i], dy = qy - py[i], dz = qz - pz[i];
      const float d2 = dx * dx + dy * dy + dz * dz;
      const bool away = d2 > 0.0f;  // a light at the point has L = n
      const float inv = 1.0f / std::sqrt(away ? d2 : 1.0f);
      const float d = d2 * inv;
      const float Lx = away ? dx * inv : nx[i];
      const float Ly = away ? dy * inv : ny[i];
      const float Lz = away ? dz * inv : nz[i];
      const float f = std::min(1.0f / (c1 + d * (c2 + d * c3)), 1.0f);
      const float nL = nx[i] * Lx + ny[i] * Ly + nz[i] * Lz;
      const float fd = f * std::max(nL, 0.0f);
      dr[i] += ir * fd;
      dg[i] += ig * fd;
      db[i] += ib * fd;

      bool ok = nL > 0.0f;  // SPEC: no highlight from a light behind the surface
      float x = 0.0f;
      float xp = 0.0f, xb = 0.0f;
      if constexpr (kPhong) {
        const float k = 2.0f * nL;  // R = 2 (n.L) n - L, x = R.V
        xp = (k * nx[i] - Lx) * vx[i] + (k * ny[i] - Ly) * vy[i] + (k * nz[i] - Lz) * vz[i];
      }
      if constexpr (kBlinn) {
        const float hx = Lx + vx[i], hy = Ly + vy[i], hz = Lz + vz[i];
        const float h2 = hx * hx + hy * hy + hz * hz;
        const bool h_ok = h2 > 0.0f;  // L + V = 0: no halfway vector, S = 0
        const float inv_h = 1.0f / std::sqrt(h_ok ? h2 : 1.0f);
        xb = (nx[i] * hx + ny[i] * hy + nz[i] * hz) * inv_h;
        if constexpr (!kPhong)
          ok = ok & h_ok;
        else
          ok = ok & ((model[i] != 2) | h_ok);
      }
      if constexpr (kPhong && kBlinn) {
        x = model[i] == 1 ? xp : xb;
        ok = ok & (model[i] != 0);
      } else if constexpr (kPhong) {
        x = xp;
      } else {
        x = xb;
      }
      const float p = pow_f(x, s[i]);  // computed everywhere: no branch in the SIMD loop
      const float S = ok ? p : 0.0f;
      const float fs = f * S;
      sr[i] += ir * fs;
      sg[i] += ig * fs;
      sb[i] += ib * fs;
    }
  }
}

namespace {

// SPEC s.3's nearest texel of a W x H texture (first texel `offset`) at (u, v), repeat wrap,
// flip_y when `flip` is 1.
inline void sample(const float* texels, float W, float H, int32_t Wi, int32_t Hi, int32_t offset, int32_t flip, float u,
                   float v, float& r, float& g, float& b) {
  // Non-finite coordinates sample as 0: by a mask, as `finite ? u : 0` before the float-to-int
  // conversions below keeps GCC from vectorizing the loop (see exp2_f).
  u = std::bit_cast<float>(std::bit_cast<int32_t>(u) & -int32_t(finite_f(u)));
  v = std::bit_cast<float>(std::bit_cast<int32_t>(v) & -int32_t(finite_f(v)));
  const float x = u - floor_f(u), y = v - floor_f(v);
  // floor(x W) for x W >= 0 is its truncation; then the min with W - 1, as SPEC writes it.
  const int32_t i = int32_t(std::min(float(int32_t(x * W)), W - 1.0f));
  const int32_t j = int32_t(std::min(float(int32_t(y * H)), H - 1.0f));
  const int32_t row = j + flip * (Hi - 1 - 2 * j);  // flip_y: H - 1 - j, branch-free
  const int32_t e = 4 * (offset + row * Wi + i);
  r = texels[e];
  g = texels[e + 1];
  b = texels[e + 2];
}

}  // namespace

// kUniform: every pixel of the chunk has material m0 (a valid index): the material's and its
// textures' parameters are scalars read once before the SIMD loops and broadcast, not gathered
// per pixel; only the texels are gathered. Background pixels in such a chunk take m0 too: their
// result is replaced by the background.
//
// kFull: the chunk has kChunk pixels, a constant: the SIMD loops then need no masked remainder,
// and GCC writes the interleaved RGBA with permutes instead of element by element.
template <bool kUniform, bool kFull>
void OmpShader::shade_chunk(const GBuffer& g, int base, int n_pixels, int32_t m0, float* out) const {
  const int n = kFull ? kChunk : n_pixels;
  alignas(64) float Px[kChunk], Py[kChunk], Pz[kChunk], Nx[kChunk], Ny[kChunk], Nz[kChunk];
  alignas(64) float Vx[kChunk], Vy[kChunk], Vz[kChunk], S[kChunk], Tr[kChunk], Tg[kChunk], Tb[kChunk];
  alignas(64) float Dr[kChunk], Dg[kChunk], Db[kChunk], Sr[kChunk], Sg[kChunk], Sb[kChunk];
  alignas(64) int32_t M[kChunk], Model[kChunk], Bg[kChunk];
  alignas(64) float Or[kChunk], Og[kChunk], Ob[kChunk], Oa[kChunk];

  const float* px = g.px.data() + base;
  const float* py = g.py.data() + base;
  const float* pz = g.pz.data() + base;
  const float* nx = g.nx.data() + base;
  const float* ny = g.ny.data() + base;
  const float* nz = g.nz.data() + base;
  const float* u0 = g.u0.data() + base;
  const float* v0 = g.v0.data() + base;
  // Empty u1 and v1 mean uv1 = uv0 (SPEC s.5), as the renderer reads them.
  const bool own_uv1 = g.has_uv1();
  const float* u1 = (own_uv1 ? g.u1.data() : g.u0.data()) + base;
  const float* v1 = (own_uv1 ? g.v1.data() : g.v0.data()) + base;
  const int32_t* mat = g.material.data() + base;
  const float ex = eye_[0], ey = eye_[1], ez = eye_[2];
  const int n_materials = n_materials_;
  const float* texels = texels_.data();
  // Tables, as local pointers, and their values for m0 (used where kUniform).
  const float *shin = shin_.data(), *mix = mix_.data(), *tw = tw_.data(), *th = th_.data();
  const int32_t *model = model_.data(), *tex0 = tex0_.data(), *tex1 = tex1_.data();
  const int32_t *twi = twi_.data(), *thi = thi_.data(), *toff = toff_.data(), *tflip = tflip_.data();
  const size_t mu = size_t(kUniform ? m0 : 0);
  const float u_shin = shin[mu], u_mix = mix[mu];
  const int32_t u_model = model[mu];
  const size_t ut0 = size_t(tex0[mu]), ut1 = size_t(tex1[mu]);
  const float u_w0 = tw[ut0], u_h0 = th[ut0], u_w1 = tw[ut1], u_h1 = th[ut1];
  const int32_t u_wi0 = twi[ut0], u_hi0 = thi[ut0], u_off0 = toff[ut0], u_flip0 = tflip[ut0];
  const int32_t u_wi1 = twi[ut1], u_hi1 = thi[ut1], u_off1 = toff[ut1], u_flip1 = tflip[ut1];

  // Pass 1: the surface at each pixel, T, zeroed sums; which models the chunk's lit pixels use.
  int any_phong = 0, any_blinn = 0, any_none = 0, any_surface = 0;
#pragma omp simd reduction(| : any_phong, any_blinn, any_none, any_surface)
  for (int i = 0; i < n; ++i) {
    float X = px[i], Y = py[i], Z = pz[i], A = nx[i], B = ny[i], C = nz[i];
    // SPEC s.1: background where N is zero or P or N is not finite.
    const bool bg = background(X, Y, Z, A, B, C);
    X = bg ? 0.0f : X;
    Y = bg ? 0.0f : Y;
    Z = bg ? 0.0f : Z;
    A = bg ? 0.0f : A;
    B = bg ? 0.0f : B;
    C = bg ? 1.0f : C;
    const float inv_n = 1.0f / std::sqrt(A * A + B * B + C * C);
    A *= inv_n;
    B *= inv_n;
    C *= inv_n;
    float vx = ex - X, vy = ey - Y, vz = ez - Z;
    const float v2 = vx * vx + vy * vy + vz * vz;
    const bool eye_away = v2 > 0.0f;  // an eye at the point has V = n
    const float inv_v = 1.0f / std::sqrt(eye_away ? v2 : 1.0f);
    vx = eye_away ? vx * inv_v : A;
    vy = eye_away ? vy * inv_v : B;
    vz = eye_away ? vz * inv_v : C;
    Px[i] = X, Py[i] = Y, Pz[i] = Z;
    Nx[i] = A, Ny[i] = B, Nz[i] = C;
    Vx[i] = vx, Vy[i] = vy, Vz[i] = vz;
    Bg[i] = bg;

    int32_t m = mat[i];
    m = (bg | (m < 0) | (m >= n_materials)) ? 0 : m;
    M[i] = m;
    const int32_t md = kUniform ? u_model : model[m];
    S[i] = kUniform ? u_shin : shin[m];
    Model[i] = md;
    any_surface |= !bg;
    any_phong |= (!bg) & (md == 1);
    any_blinn |= (!bg) & (md == 2);
    any_none |= (!bg) & (md == 0);

    // T: SPEC s.3, both slots sampled (the white texture where a slot is empty).
    const int32_t t0 = tex0[m], t1 = tex1[m];
    float ar, ag, ab, br, bg_, bb;
    if constexpr (kUniform) {
      sample(texels, u_w0, u_h0, u_wi0, u_hi0, u_off0, u_flip0, u0[i], v0[i], ar, ag, ab);
      sample(texels, u_w1, u_h1, u_wi1, u_hi1, u_off1, u_flip1, u1[i], v1[i], br, bg_, bb);
    } else {
      sample(texels, tw[t0], th[t0], twi[t0], thi[t0], toff[t0], tflip[t0], u0[i], v0[i], ar, ag, ab);
      sample(texels, tw[t1], th[t1], twi[t1], thi[t1], toff[t1], tflip[t1], u1[i], v1[i], br, bg_, bb);
    }
    const float w = kUniform ? u_mix : mix[m];
    Tr[i] = (1.0f - w) * ar + w * br;
    Tg[i] = (1.0f - w) * ag + w * bg_;
    Tb[i] = (1.0f - w) * ab + w * bb;
    Dr[i] = Dg[i] = Db[i] = 0.0f;
    Sr[i] = Sg[i] = Sb[i] = 0.0f;
  }

  // Pass 2: the lights, with the loop body for the models present.
  if (any_surface) {
    if (!any_blinn && !any_none)
      light_loop<true, false>(n, Px, Py, Pz, Nx, Ny, Nz, Vx, Vy, Vz, S, Model, Dr, Dg, Db, Sr, Sg, Sb);
    else if (!any_phong && !any_none)
      light_loop<false, true>(n, Px, Py, Pz, Nx, Ny, Nz, Vx, Vy, Vz, S, Model, Dr, Dg, Db, Sr, Sg, Sb);
    else
      light_loop<true, true>(n, Px, Py, Pz, Nx, Ny, Nz, Vx, Vy, Vz, S, Model, Dr, Dg, Db, Sr, Sg, Sb);
  }

  // Pass 3: I = Ia ka T + kd T diffuse + ks specular; background pixels get the background.
  const float bgr = background_[0], bgg = background_[1], bgb = background_[2];
  const float *akr = akr_.data(), *akg = akg_.data(), *akb = akb_.data();
  const float *kdr = kdr_.data(), *kdg = kdg_.data(), *kdb = kdb_.data();
  const float *ksr = ksr_.data(), *ksg = ksg_.data(), *ksb = ksb_.data();
  const float u_akr = akr[mu], u_akg = akg[mu], u_akb = akb[mu], u_kdr = kdr[mu], u_kdg = kdg[mu], u_kdb = kdb[mu],
              u_ksr = ksr[mu], u_ksg = ksg[mu], u_ksb = ksb[mu];
  float* o = out + 4 * size_t(base);
#pragma omp simd
  for (int i = 0; i < n; ++i) {
    const size_t m = size_t(M[i]);
    const float r = (kUniform ? u_akr : akr[m]) * Tr[i] + (kUniform ? u_kdr : kdr[m]) * Tr[i] * Dr[i] +
                    (kUniform ? u_ksr : ksr[m]) * Sr[i];
    const float gg = (kUniform ? u_akg : akg[m]) * Tg[i] + (kUniform ? u_kdg : kdg[m]) * Tg[i] * Dg[i] +
                     (kUniform ? u_ksg : ksg[m]) * Sg[i];
    const float b = (kUniform ? u_akb : akb[m]) * Tb[i] + (kUniform ? u_kdb : kdb[m]) * Tb[i] * Db[i] +
                    (kUniform ? u_ksb : ksb[m]) * Sb[i];
    const bool bg = Bg[i] != 0;
    Or[i] = bg ? bgr : r;
    Og[i] = bg ? bgg : gg;
    Ob[i] = bg ? bgb : b;
    Oa[i] = bg ? 0.0f : 1.0f;
  }
  // Interleaved RGBA, in a loop of its own: with the selects above in the same loop GCC stores
  // element by element; alone, with permutes.
#pragma omp simd
  for (int i = 0; i < n; ++i) {
    o[4 * i + 0] = Or[i];
    o[4 * i + 1] = Og[i];
    o[4 * i + 2] = Ob[i];
    o[4 * i + 3] = Oa[i];
  }
}

void OmpShader::shade(const GBuffer& g, Image& out) const {
  if (out.width != g.width || out.height != g.height || out.rgba.size() != g.pixels() * 4)
    out = Image(g.width, g.height);
  const int n_pixels = int(g.pixels());
  const int n_chunks = (n_pixels + kChunk - 1) / kChunk;
  float* rgba = out.rgba.data();
  // Chunks handed out as threads get free: the sky is cheap and the ground dear, and a thread
  // that shares its core with another process falls behind (PoCL balances dynamically too).
#pragma omp parallel for schedule(dynamic, 2)
  for (int c = 0; c < n_chunks; ++c) {
    const int base = c * kChunk;
    const int n = std::min(kChunk, n_pixels - base);
    // One material over the chunk's surface pixels (background pixels do not count)?
    const int32_t* mat = g.material.data() + base;
    const float *px = g.px.data() + base, *py = g.py.data() + base, *pz = g.pz.data() + base;
    const float *nx = g.nx.data() + base, *ny = g.ny.data() + base, *nz = g.nz.data() + base;
    int32_t lo = INT32_MAX, hi = INT32_MIN;
#pragma omp simd reduction(min : lo) reduction(max : hi)
    for (int i = 0; i < n; ++i) {
      const bool bg = background(px[i], py[i], pz[i], nx[i], ny[i], nz[i]);
      lo = std::min(lo, bg ? INT32_MAX : mat[i]);
      hi = std::max(hi, bg ? INT32_MIN : mat[i]);
    }
    const int32_t m0 = lo > hi ? 0 : lo;  // lo > hi: all background
    const bool uniform = (lo > hi || lo == hi) && m0 >= 0 && m0 < n_materials_;
    if (n == kChunk)
      uniform ? shade_chunk<true, true>(g, base, n, m0, rgba) : shade_chunk<false, true>(g, base, n, 0, rgba);
    else
      uniform ? shade_chunk<true, false>(g, base, n, m0, rgba) : shade_chunk<false, false>(g, base, n, 0, rgba);
  }
}

}  // namespace omp_peer
