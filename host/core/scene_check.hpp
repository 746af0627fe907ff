#pragma once
// Shared by scene.cpp (core: validate_scene) and scene_io.cpp (io: reading and writing files):
// the range checks on a Scene and the key-path helpers their messages use. Not installed.
#include <cstddef>
#include <string>
#include <string_view>

#include "clshade/scene.hpp"

namespace clshade::detail {

// Shortest text that reads back as the same double.
std::string format_number(double x);
// "lights" + "position" -> "lights.position"; "lights" + 2 -> "lights[2]".
std::string child_key(const std::string& parent, std::string_view key);
std::string element_key(const std::string& parent, std::size_t i);

// The ranges and indices of SPEC s.1, s.3, s.4 (not the texels); throws InputError naming `file`.
void check_fields(const Scene& scene, const std::string& file);

}  // namespace clshade::detail
