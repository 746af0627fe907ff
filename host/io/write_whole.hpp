#pragma once
// Files written whole or not at all (SPEC s.6): to a fresh temporary name beside the target,
// then renamed over it; on any failure the temporary is removed and nothing is left.
#include <OpenImageIO/imageio.h>

#include <functional>
#include <string>

namespace clshade::detail {

// `write(tmp)` writes the content to the temporary path and returns "" or what went wrong.
// Throws Error("cannot write PATH: ...") naming the target, never the temporary.
void write_whole(const std::string& path, const std::function<std::string(const std::string& tmp)>& write);

// An image through OpenImageIO's writer `format` ("openexr", "png", ...): the temporary name's
// extension says nothing, so the writer is named.
void write_image_whole(const std::string& path, const char* format, const OIIO::ImageSpec& spec, const void* data);

}  // namespace clshade::detail
