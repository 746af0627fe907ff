// clshade::testing: the model harness as a GoogleTest assertion (clshade/testing.hpp).
#include "clshade/testing.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

#include "clshade/raycast.hpp"

namespace clshade::testing {

::testing::AssertionResult ModelPasses(Context& context, const Scene& scene, const GBuffer* gbuffer,
                                       ModelTestOptions options) {
  if (const char* env = std::getenv("CLSHADE_TEST_SEED"); env && *env) options.seed = std::strtoull(env, nullptr, 10);
  if (options.seed == 0) options.seed = fresh_model_seed();
  std::printf("clshade::testing: model harness on %s, seed %llu (CLSHADE_TEST_SEED=%llu repeats it)\n",
              scene.source.c_str(), static_cast<unsigned long long>(options.seed),
              static_cast<unsigned long long>(options.seed));
  const ModelTestReport r = test_model(context, scene, gbuffer, options);
  if (r.pass) return ::testing::AssertionSuccess() << r.cases.size() << " cases passed";
  ::testing::AssertionResult failure = ::testing::AssertionFailure();
  failure << "the model harness failed on " << scene.source << " (seed " << r.seed << "):\n";
  for (const ModelCaseResult& c : r.cases)
    if (!c.pass) failure << "  " << c.line() << "\n";
  return failure;
}

::testing::AssertionResult ModelPasses(const std::string& scene_path, ModelTestOptions options) {
  const Scene scene = load_scene(scene_path);
  const GBuffer g = scene_gbuffer(scene);
  Context context;
  return ModelPasses(context, scene, &g, std::move(options));
}

}  // namespace clshade::testing
