// clshade test-model: a user's shading model against its double build (model_test.hpp).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cli.hpp"
#include "clshade/context.hpp"
#include "clshade/model_test.hpp"
#include "clshade/raycast.hpp"

namespace clshade::cli {

int cmd_test_model(int argc, char** argv) {
  const Args a = parse("test-model", argc, argv, {"device", "random", "seed", "variant", "gbuffer", "layer"}, {"no-stiff", "no-scene"}, 1);
  ModelTestOptions o;
  if (auto v = a.value("random")) {
    char* end = nullptr;
    const long n = std::strtol(v->c_str(), &end, 10);
    if (end == v->c_str() || *end != '\0' || n < 0 || n > 1000)
      throw UsageError("test-model: --random " + *v + ": expected an integer from 0 to 1000");
    o.random = int(n);
  }
  if (auto v = a.value("seed")) {
    char* end = nullptr;
    o.seed = std::strtoull(v->c_str(), &end, 10);
    if (end == v->c_str() || *end != '\0' || (*v)[0] == '-' || o.seed == 0)
      throw UsageError("test-model: --seed " + *v + ": expected a positive integer");
  }
  if (auto v = a.value("variant")) {
    if (*v == "specialised") o.variants = {Variant::Specialised};
    else if (*v == "general") o.variants = {Variant::General};
    else if (*v != "both") throw UsageError("test-model: --variant " + *v + ": expected specialised, general or both");
  }
  o.stiff = !a.flag("no-stiff");
  o.scene = !a.flag("no-scene");
  o.log = stdout;
  const Scene scene = quietly([&] { return load_scene(a.positional[0]); });
  const GBuffer g = quietly([&] { return gbuffer_for(scene, a); });
  if (o.seed == 0) o.seed = fresh_model_seed();
  Context context(a.value("device").value_or(""));
  std::printf("test-model %s on %s: %s; random scenes from seed %llu (--seed %llu repeats them)\n",
              a.positional[0].c_str(), context.info().platform.c_str(), context.info().name.c_str(),
              static_cast<unsigned long long>(o.seed), static_cast<unsigned long long>(o.seed));
  std::fflush(stdout);
  // Quiet on stderr while it builds (PoCL prints a failing build's diagnostics there itself):
  // the cases go to stdout, an error is one line.
  const ModelTestReport r = quietly([&] { return test_model(context, scene, &g, o); });
  std::size_t failed = 0;
  for (const ModelCaseResult& c : r.cases) failed += !c.pass;
  if (failed) {
    std::fprintf(stderr, "clshade: test-model: %zu of %zu cases failed (seed %llu)\n", failed, r.cases.size(),
                 static_cast<unsigned long long>(r.seed));
    return 1;
  }
  std::printf("all %zu cases passed\n", r.cases.size());
  return 0;
}

}  // namespace clshade::cli
