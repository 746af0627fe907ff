#pragma once
// GoogleTest's view of the model harness (model_test.hpp), in its own library
// (clshade::testing, `find_package(clshade COMPONENTS testing)`), so that clshade::tools does not
// link GoogleTest:
//
//   TEST(MyModel, PassesTheHarness) { EXPECT_TRUE(clshade::testing::ModelPasses("scene.json")); }
//
// The failure message lists every failed case's line (case, variant, worst error over bound,
// pixel) and the seed; a passing run prints nothing. The random scenes' seed is
// CLSHADE_TEST_SEED where set, else options.seed, else fresh; it is printed either way.
#include <string>

#include <gtest/gtest.h>

#include "clshade/context.hpp"
#include "clshade/model_test.hpp"

namespace clshade::testing {

// The scene file's custom models through test_model() on its own frame (PoCL's CPU device, or
// CLSHADE_DEVICE).
::testing::AssertionResult ModelPasses(const std::string& scene_path, ModelTestOptions options = {});
// The same for a scene and frame in memory, on `context`.
::testing::AssertionResult ModelPasses(Context& context, const Scene& scene, const GBuffer* gbuffer,
                                       ModelTestOptions options = {});

}  // namespace clshade::testing
