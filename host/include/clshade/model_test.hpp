#pragma once
// The harness of a user's shading model (docs/CUSTOM-MODELS.md, `clshade test-model`): the
// model's float kernel against its double build (the fp64 kernel compiled from the same source)
// on the scene, on fresh random scenes drawn from the parameter ranges its file declares, and on
// the stability catalogue's stiff geometries, each judged by the library's one judge
// (judge.hpp) under the stated bound, in both kernel variants of the precise mode.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "clshade/gbuffer.hpp"
#include "clshade/kernel_config.hpp"
#include "clshade/reference.hpp"
#include "clshade/scene.hpp"

namespace clshade {

class Context;

struct ModelTestOptions {
  int random = 4;          // fresh random scenes
  std::uint64_t seed = 0;  // their seed; 0: a fresh one (ModelTestReport::seed says which)
  bool stiff = true;       // the catalogue's stiff geometries
  bool scene = true;       // the scene itself (its geometry's or G-buffer's frame)
  std::vector<Variant> variants{Variant::Specialised, Variant::General};
  // Optional C++ twins, by model name: each case is judged against the twin too (as a second
  // reference that shares no code with the kernel).
  const std::map<std::string, ModelTwin>* twins = nullptr;
  // Where set, each case's line is printed as it is judged (stdout for the CLI).
  std::FILE* log = nullptr;
};

struct ModelCaseResult {
  std::string id;         // "scene", "random 2", "stiff 1", ...
  std::string name;       // what the case holds
  Variant variant = Variant::Specialised;
  std::string reference;  // "double build" or "twin"
  double worst_ratio = 0;  // the largest error / bound (infinite: a non-finite value)
  double worst_error = 0, worst_bound = 0;
  std::size_t worst_pixel = 0;  // x + y width
  int width = 1;
  int worst_channel = 0;
  std::size_t pixels = 0, checked = 0, skipped = 0, nonfinite = 0;
  bool pass = false;
  // "stiff 1  specialised  double build  worst 0.031 of bound at pixel (12, 0) G  pass"
  std::string line() const;
};

struct ModelTestReport {
  std::uint64_t seed = 0;
  std::vector<ModelCaseResult> cases;
  bool pass = true;
};

// Tests the custom models of `scene`'s materials (at least one material must be custom: an
// InputError otherwise). `gbuffer` is the scene's frame (scene_gbuffer()); null: the scene case
// is left out. Throws Error where the device lacks cl_khr_fp64 (the double build needs it).
ModelTestReport test_model(Context& context, const Scene& scene, const GBuffer* gbuffer,
                           const ModelTestOptions& options = {});

// A fresh seed (random_device), never 0.
std::uint64_t fresh_model_seed();

}  // namespace clshade
