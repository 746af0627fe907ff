// clshade selftest: the stability catalogue and random scenes against the double reference on a
// device (docs/NUMERICS.md), a line per case, variant and mode, or --table's Markdown.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "cli.hpp"
#include "clshade/context.hpp"
#include "clshade/error.hpp"
#include "clshade/kernel_config.hpp"
#include "clshade/stability.hpp"

namespace clshade::cli {
namespace {

std::string figure(double x) {
  char b[32];
  if (std::isinf(x)) return "inf";
  std::snprintf(b, sizeof b, "%.2g", x);
  return b;
}

// A Markdown table cell: its pipes escaped.
std::string md(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '|') o += '\\';
    o += c;
  }
  return o;
}

// --precision: one mode, or all.
std::vector<Precision> selftest_modes(const std::string& mode_arg) {
  std::vector<Precision> modes;
  if (mode_arg == "all") {
    modes = {Precision::Precise,    Precision::Fast,        Precision::PolyPow,
             Precision::SchlickPow, Precision::HalfGBuffer, Precision::Fp64};
  } else {
    Precision p = Precision::Precise;
    if (!parse_precision(mode_arg, &p))
      throw UsageError("selftest: --precision " + mode_arg +
                       ": expected precise, fast, poly-pow, schlick-pow, half-gbuffer, fp64 or all");
    modes = {p};
  }
  return modes;
}

// --variant: specialised, general or both.
std::vector<Variant> selftest_variants(const Args& a) {
  const std::string variant_arg = a.value("variant").value_or("both");
  std::vector<Variant> variants;
  if (variant_arg == "both") variants = {Variant::General, Variant::Specialised};
  else if (variant_arg == "general") variants = {Variant::General};
  else if (variant_arg == "specialised") variants = {Variant::Specialised};
  else throw UsageError("selftest: --variant " + variant_arg + ": expected specialised, general or both");
  return variants;
}

// --random N: how many random scenes.
int random_count(const Args& a) {
  int random = 3;
  if (auto v = a.value("random")) {
    char* end = nullptr;
    const long n = std::strtol(v->c_str(), &end, 10);
    if (end == v->c_str() || *end != '\0' || n < 0 || n > 1000)
      throw UsageError("selftest: --random " + *v + ": expected an integer from 0 to 1000");
    random = int(n);
  }
  return random;
}

// --seed S, else a fresh one.
std::uint64_t random_seed(const Args& a) {
  std::uint64_t seed = 0;
  if (auto v = a.value("seed")) {
    char* end = nullptr;
    seed = std::strtoull(v->c_str(), &end, 10);
    if (end == v->c_str() || *end != '\0' || (*v)[0] == '-')
      throw UsageError("selftest: --seed " + *v + ": expected a non-negative integer");
  } else {
    std::random_device rd;
    seed = (std::uint64_t(rd()) << 32) ^ rd();
  }
  return seed;
}

// The catalogue and the random scenes, or those of them --case names, in its order.
std::vector<StabilityCase> selftest_cases(const Args& a, std::uint64_t seed, int random) {
  std::vector<StabilityCase> cases = stability_catalogue();
  for (auto& c : random_stability_cases(seed, random)) cases.push_back(std::move(c));
  if (auto ids = a.value("case")) {
    std::vector<std::string> want;
    std::string cur;
    for (char ch : *ids + ",") {
      if (ch == ',') {
        if (!cur.empty()) want.push_back(cur);
        cur.clear();
      } else {
        cur += ch;
      }
    }
    std::vector<StabilityCase> chosen;
    for (const std::string& id : want) {
      auto it = std::find_if(cases.begin(), cases.end(), [&](const StabilityCase& c) { return c.id == id; });
      if (it == cases.end()) throw UsageError("selftest: --case " + id + ": no such case (see docs/NUMERICS.md)");
      chosen.push_back(*it);
    }
    cases = std::move(chosen);
  }
  return cases;
}

// fp64 runs only where the device has cl_khr_fp64: asked for by name, its absence is an error;
// within "all" it is left out, with a line (a comment under --table) that says why. Returns
// that line, or "".
std::string without_unsupported_fp64(const Context& context, std::vector<Precision>& modes,
                                     const std::string& mode_arg) {
  std::string skipped;
  if (std::string why; !precision_supported(context, Precision::Fp64, &why) &&
                       std::find(modes.begin(), modes.end(), Precision::Fp64) != modes.end()) {
    if (mode_arg != "all") throw Error(why);
    modes.erase(std::find(modes.begin(), modes.end(), Precision::Fp64));
    skipped = "fp64: skipped: " + why;
  }
  return skipped;
}

// The device, the denormals and the seed; under --table the table's head instead.
void print_head(const Context& context, const DenormalProbe& probe, const std::vector<Precision>& modes, bool table,
                int random, std::uint64_t seed) {
  if (!table) {
    std::printf("device %s (%s)\n", context.info().name.c_str(), context.info().platform.c_str());
    std::printf("denormals: %s\n", probe.describe().c_str());
    std::printf("random scenes: %d, --seed %llu\n", random, static_cast<unsigned long long>(seed));
  } else {
    std::printf("| case | what | condition number | bound |");
    for (Precision p : modes) std::printf(" %s |", precision_name(p));
    std::printf("\n| --- | --- | --- | --- |");
    for (size_t i = 0; i < modes.size(); ++i) std::printf(" --- |");
    std::printf("\n");
  }
}

// One case in each mode and variant: a line per run, or under --table the case's row. Counts
// the runs and the failed ones.
void run_case(Context& context, const StabilityCase& c, const std::vector<Precision>& modes,
              const std::vector<Variant>& variants, bool table, size_t& failed, size_t& run) {
  std::string row;
  for (Precision p : modes) {
    double max_rel = 0, worst = 0;
    bool pass = true, judged = true;
    size_t nonfinite = 0;
    // The fp64 kernel is one for every scene (kernel_config: the general configuration).
    const std::vector<Variant> one{Variant::General};
    for (Variant v : p == Precision::Fp64 ? one : variants) {
      const StabilityResult r = run_stability_case(context, c, v, p);
      ++run;
      failed += !r.pass;
      judged = judged && r.judged;
      pass = pass && r.pass;
      max_rel = std::max(max_rel, r.max_rel);
      worst = std::max(worst, r.worst_ratio);
      nonfinite += r.nonfinite;
      if (!table) {
        std::printf("%-4s %-4s %-11s %-12s error %-8s bound %-8s (%s of it), max rel %s, %zu of %zu pixels checked%s%s\n",
                    !r.judged ? "n/a " : r.pass ? "pass" : "FAIL", c.id.c_str(), v == Variant::General ? "general" : "specialised",
                    precision_name(p), figure(r.worst_error).c_str(), figure(r.worst_bound).c_str(),
                    figure(r.worst_ratio).c_str(), figure(r.max_rel).c_str(), r.checked, r.pixels,
                    r.nonfinite ? (", " + std::to_string(r.nonfinite) + " non-finite").c_str() : "",
                    r.alpha_wrong ? (", " + std::to_string(r.alpha_wrong) + " alpha wrong").c_str() : "");
        std::fflush(stdout);
      }
    }
    char cell[96];
    std::snprintf(cell, sizeof cell, " %s (%s)%s%s |", figure(max_rel).c_str(), figure(worst).c_str(),
                  nonfinite ? (", " + std::to_string(nonfinite) + " non-finite").c_str() : "",
                  !judged ? " n/a" : pass ? "" : " FAIL");
    row += cell;
  }
  if (table) {
    char bound[160];
    std::snprintf(bound, sizeof bound, "%.2g \\|I\\| + %.2g size%s", c.relative, c.absolute,
                  c.absolute_pixel.empty() ? "" : " + per pixel");
    std::printf("| %s | %s | %s | %s |%s\n", c.id.c_str(), md(c.name).c_str(), md(c.condition).c_str(), bound,
                row.c_str());
    std::fflush(stdout);
  }
}

// --table's end: the formulations' table and the denormals.
void print_formulations(const DenormalProbe& probe) {
  std::printf("\n| formulation | replaces | inputs | error before | error after |\n| --- | --- | --- | --- | --- |\n");
  for (const FormulationFigure& f : formulation_figures())
    std::printf("| %s | `%s` | %s | %s | %s |\n", md(f.name).c_str(), md(f.naive).c_str(), md(f.inputs).c_str(),
                figure(f.before).c_str(), figure(f.after).c_str());
  std::printf("\ndenormals: %s\n", probe.describe().c_str());
}

}  // namespace

int cmd_selftest(int argc, char** argv) {
  const Args a = parse("selftest", argc, argv, {"device", "precision", "variant", "case", "random", "seed"},
                       {"table"}, 0);
  const bool table = a.flag("table");
  const std::string mode_arg = a.value("precision").value_or(table ? "all" : "precise");
  std::vector<Precision> modes = selftest_modes(mode_arg);
  const std::vector<Variant> variants = selftest_variants(a);
  const int random = random_count(a);
  const std::uint64_t seed = random_seed(a);
  const std::vector<StabilityCase> cases = selftest_cases(a, seed, random);

  Context context(a.value("device").value_or(""));
  const std::string skipped = without_unsupported_fp64(context, modes, mode_arg);
  const DenormalProbe probe = probe_denormals(context);
  if (!skipped.empty()) std::printf(table ? "<!-- %s -->\n" : "%s\n", skipped.c_str());
  print_head(context, probe, modes, table, random, seed);
  size_t failed = 0, run = 0;
  for (const StabilityCase& c : cases) run_case(context, c, modes, variants, table, failed, run);
  if (table) print_formulations(probe);
  if (failed) {
    std::fprintf(stderr, "clshade: selftest: %zu of %zu runs failed\n", failed, run);
    return 1;
  }
  if (!table) std::printf("all %zu runs passed\n", run);
  return 0;
}

}  // namespace clshade::cli
