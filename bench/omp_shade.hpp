#pragma once
// A plain C++ float32 OpenMP peer of clshade's deferred pass, for bench_frame: what a careful,
// performance-aware user would write by hand for the frame the benchmark shades. It reads
// clshade's structure-of-arrays G-buffer and writes an interleaved RGBA float image, with
// SPEC s.1's model restricted to what that frame uses: point lights, Phong, Blinn-Phong or no
// specular, lit materials, up to two textures with the nearest filter and repeat wrapping.
// Anything else in the scene is refused (std::invalid_argument) rather than shaded wrongly.
//
// How it runs (omp_shade.cpp): `#pragma omp parallel for` over chunks of kChunk consecutive
// pixels, `#pragma omp simd` over the pixels of a chunk (material parameters broadcast where the
// chunk has one material, gathered per pixel elsewhere); per chunk, one pass sets up the surface
// (n, V, T, shininess) into small arrays that stay in L1, then the light loop runs over lights
// with the pixel loop inside it, then one pass writes the image. float32 throughout, 1/sqrt,
// and a polynomial exp2(s log2 x) for max(cos, 0)^s with s read at run time.
#include <cstdint>
#include <vector>

#include "clshade/gbuffer.hpp"
#include "clshade/image.hpp"
#include "clshade/scene.hpp"

namespace omp_peer {

class OmpShader {
 public:
  static constexpr int kChunk = 256;  // pixels per chunk: its 27 scratch arrays take 27 KiB (L1)

  explicit OmpShader(const clshade::Scene& scene);

  // Shades `g` into `out` (resized if its size differs). Material indices out of range shade
  // as material 0, as clshade's kernel does.
  void shade(const clshade::GBuffer& g, clshade::Image& out) const;

  static int threads();  // OpenMP's thread count for a parallel region

 private:
  template <bool kPhong, bool kBlinn>
  void light_loop(int n, const float* px, const float* py, const float* pz, const float* nx, const float* ny,
                  const float* nz, const float* vx, const float* vy, const float* vz, const float* s,
                  const int32_t* model, float* dr, float* dg, float* db, float* sr, float* sg, float* sb) const;
  template <bool kUniform, bool kFull>
  void shade_chunk(const clshade::GBuffer& g, int base, int n_pixels, int32_t m0, float* out) const;

  // Point lights, structure of arrays.
  std::vector<float> lx_, ly_, lz_, ir_, ig_, ib_, c1_, c2_, c3_;
  // Materials: Ia * ka, kd, ks, shininess, model (0 none, 1 Phong, 2 Blinn-Phong), textures
  // (index of the white 1x1 texture where a slot is empty) and the weight of the second slot.
  std::vector<float> akr_, akg_, akb_, kdr_, kdg_, kdb_, ksr_, ksg_, ksb_, shin_, mix_;
  std::vector<int32_t> model_, tex0_, tex1_;
  // Textures: float RGBA texels of all of them in one array (the white texel last); per texture
  // its width and height (as float and int), first texel and flip_y.
  std::vector<float> texels_, tw_, th_;
  std::vector<int32_t> twi_, thi_, toff_, tflip_;
  float eye_[3] = {0, 0, 0}, background_[3] = {0, 0, 0};
  int n_materials_ = 0;
};

}  // namespace omp_peer
