// clshade devices: the OpenCL platforms and devices, and which one clshade picks by default.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "clshade/context.hpp"
#include "clshade/error.hpp"

namespace clshade::cli {

using json = nlohmann::json;

int cmd_devices(int argc, char** argv) {
  const Args a = parse("devices", argc, argv, {}, {"json"}, 0);
  const auto devices = list_devices();
  int chosen = -1;
  try {
    chosen = Context().info().index;
  } catch (const Error&) {
  }
  if (a.flag("json")) {
    json list = json::array();
    for (const auto& d : devices)
      list.push_back({{"platform", d.platform},
                      {"name", d.name},
                      {"type", d.type},
                      {"version", d.version},
                      {"compute_units", d.compute_units},
                      {"preferred_float_width", d.preferred_float_width},
                      {"default", d.index == chosen}});
    std::cout << list.dump() << "\n";
  } else {
    for (const auto& d : devices)
      std::printf("%s %s: %s (%s, %u compute units, %s)\n", d.index == chosen ? "*" : " ",
                  d.platform.c_str(), d.name.c_str(), d.type.c_str(), d.compute_units, d.version.c_str());
  }
  return 0;
}

}  // namespace clshade::cli
