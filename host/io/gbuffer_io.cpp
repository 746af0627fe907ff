// G-buffer EXR reading and writing (SPEC section 5) and its checks against a scene.
#include <OpenImageIO/imageio.h>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "clshade/error.hpp"
#include "clshade/gbuffer.hpp"
#include "clshade/scene.hpp"
#include "image_rows.hpp"
#include "input_file.hpp"
#include "write_whole.hpp"

namespace clshade {

namespace {

// The planes in file channel order, with the names write_gbuffer gives them: fourteen float
// planes, the material index, and SPEC s.5's depth.
constexpr int kSlots = 16;  // P.X P.Y P.Z N.X N.Y N.Z uv0.U uv0.V uv1.U uv1.V T.X T.Y T.Z T.W mat Z
const char* const kSlotNames[kSlots] = {"P.X",   "P.Y",   "P.Z", "N.X", "N.Y", "N.Z", "uv0.U", "uv0.V",
                                         "uv1.U", "uv1.V", "T.X", "T.Y", "T.Z", "T.W", "mat",   "Z"};
enum Slot { PX, PY, PZ, NX, NY, NZ, U0, V0, U1, V1, TX, TY, TZ, TW, MAT, DEPTH };

// The largest G-buffer read: each side, and the pixel count.
constexpr int kMaxSide = 65536;
constexpr std::size_t kMaxPixels = std::size_t(1) << 30;

// The slots that mean one thing together (SPEC s.5's "channel of the same meaning"): a layer
// that has any of a group's channels takes the whole group from itself, never half of it from
// the unprefixed channels.
struct Group {
  int first, count;
};
constexpr Group kGroups[] = {{PX, 3}, {NX, 3}, {U0, 2}, {U1, 2}, {TX, 3}, {TW, 1}, {MAT, 1}, {DEPTH, 1}};

std::vector<float>* slot_plane(GBuffer& g, int slot) {
  if (slot == DEPTH) return &g.depth;
  std::vector<float>* planes[14] = {&g.px, &g.py, &g.pz, &g.nx, &g.ny, &g.nz, &g.u0, &g.v0,
                                    &g.u1, &g.v1, &g.tx, &g.ty, &g.tz, &g.tw};
  return planes[slot];
}
const std::vector<float>* slot_plane(const GBuffer& g, int slot) {
  return slot_plane(const_cast<GBuffer&>(g), slot);
}

// A channel name split as SPEC s.5 says: the last two dot-separated parts name the pass and
// its component, everything before is the (Blender view) layer, which may itself hold dots.
struct ChannelName {
  std::string layer, pass, component;
};

ChannelName split_channel(const std::string& name) {
  ChannelName c;
  std::size_t last = name.rfind('.');
  if (last == std::string::npos) {
    c.pass = name;  // "mat": one part
    return c;
  }
  c.component = name.substr(last + 1);
  std::size_t before = last == 0 ? std::string::npos : name.rfind('.', last - 1);
  if (before == std::string::npos) {
    c.pass = name.substr(0, last);
  } else {
    c.layer = name.substr(0, before);
    c.pass = name.substr(before + 1, last - before - 1);
  }
  // "<layer>.mat": the material channel has a single part of its own.
  if (c.component == "mat") {
    c.layer = name.substr(0, last);
    c.pass = "mat";
    c.component.clear();
  }
  return c;
}

// Where a channel goes, as (slot, priority): our own names win over Blender's in one layer
// (priority 0 before 1). Returns slot -1 for channels we ignore (Blender's UV.A among them).
std::pair<int, int> classify(const ChannelName& c) {
  static const std::map<std::pair<std::string, std::string>, std::pair<int, int>> table = {
      {{"P", "X"}, {PX, 0}},         {{"P", "Y"}, {PY, 0}},        {{"P", "Z"}, {PZ, 0}},
      {{"N", "X"}, {NX, 0}},         {{"N", "Y"}, {NY, 0}},        {{"N", "Z"}, {NZ, 0}},
      {{"uv0", "U"}, {U0, 0}},       {{"uv0", "V"}, {V0, 0}},      {{"uv1", "U"}, {U1, 0}},
      {{"uv1", "V"}, {V1, 0}},       {{"mat", ""}, {MAT, 0}},      {{"Z", ""}, {DEPTH, 0}},
      {{"T", "X"}, {TX, 0}},         {{"T", "Y"}, {TY, 0}},        {{"T", "Z"}, {TZ, 0}},
      {{"T", "W"}, {TW, 0}},
      {{"Position", "X"}, {PX, 1}},  {{"Position", "Y"}, {PY, 1}}, {{"Position", "Z"}, {PZ, 1}},
      {{"Normal", "X"}, {NX, 1}},    {{"Normal", "Y"}, {NY, 1}},   {{"Normal", "Z"}, {NZ, 1}},
      {{"UV", "U"}, {U0, 1}},        {{"UV", "V"}, {V0, 1}},       {{"IndexMA", "X"}, {MAT, 1}},
      {{"Depth", "Z"}, {DEPTH, 1}},
  };
  auto it = table.find({c.pass, c.component});
  return it == table.end() ? std::pair<int, int>{-1, 0} : it->second;
}

// The channels one layer provides: file channel index per slot (-1: absent), with the names
// they had, for messages.
struct LayerChannels {
  int channel[kSlots] = {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1};
  int priority[kSlots] = {};
  std::string name[kSlots];
  bool blender = false;  // has Blender pass names: name missing channels the Blender way

  bool has_group(const Group& gr) const {
    for (int s = gr.first; s < gr.first + gr.count; ++s)
      if (channel[s] >= 0) return true;
    return false;
  }
  bool has_position_or_depth() const { return has_group(kGroups[0]) || channel[DEPTH] >= 0; }
};

// SPEC s.5: channels without a layer prefix belong to every layer, and where the layer has its
// own channel of the same meaning, the layer's wins. Meaning is per group (kGroups): a layer with
// its own Position takes no plain P.Y, one with its own IndexMA.X no plain mat (docs/DECISIONS.md
// gives the two readings of SPEC there), one with its own UV (uv0) still takes a plain uv1.
LayerChannels with_shared(const LayerChannels& own, const LayerChannels* shared) {
  LayerChannels lc = own;
  if (!shared) return lc;
  for (const Group& gr : kGroups) {
    if (own.has_group(gr) || !shared->has_group(gr)) continue;
    for (int s = gr.first; s < gr.first + gr.count; ++s) {
      lc.channel[s] = shared->channel[s];
      lc.priority[s] = shared->priority[s];
      lc.name[s] = shared->name[s];
    }
  }
  return lc;
}

std::string join(const std::set<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "\"" : ", \"") + n + "\"";
  return s;
}

// The name a missing channel is reported under: its group's present sibling with the missing
// component ("ViewLayer.001.Normal.X" -> "...Normal.Y"), else the layer's own naming style.
std::string expected_name(const std::string& layer, const LayerChannels& lc, int slot) {
  static const char* const blender[kSlots] = {"Position.X", "Position.Y", "Position.Z", "Normal.X", "Normal.Y",
                                               "Normal.Z",   "UV.U",       "UV.V",       "uv1.U",    "uv1.V",
                                               "T.X",        "T.Y",        "T.Z",        "T.W",      "IndexMA.X",
                                               "Depth.Z"};
  for (const Group& gr : kGroups) {
    if (slot < gr.first || slot >= gr.first + gr.count || gr.count == 1) continue;
    for (int s = gr.first; s < gr.first + gr.count; ++s) {
      if (lc.channel[s] < 0) continue;
      const std::string& sibling = lc.name[s];
      const std::string base = kSlotNames[slot];
      return sibling.substr(0, sibling.rfind('.') + 1) + base.substr(base.rfind('.') + 1);
    }
  }
  std::string base = lc.blender ? blender[slot] : kSlotNames[slot];
  return layer.empty() ? base : layer + "." + base;
}

// Picks the layer SPEC s.5 reads: the one named, or the only one that provides a position or a
// depth, with the unprefixed channels (layer "") shared by every named layer. A file without
// named layers is read as its plain channels. Returns the chosen layer's channels, shared ones in.
LayerChannels choose_layer(const std::map<std::string, LayerChannels>& layers, const std::string& path,
                           const std::string& wanted, std::string& chosen) {
  const auto shared_it = layers.find("");
  const LayerChannels* shared = shared_it == layers.end() ? nullptr : &shared_it->second;
  std::set<std::string> named, with_position;
  for (const auto& [name, lc] : layers) {
    if (name.empty()) continue;
    named.insert(name);
    if (with_shared(lc, shared).has_position_or_depth()) with_position.insert(name);
  }
  if (!wanted.empty()) {
    auto it = layers.find(wanted);
    if (it == layers.end())
      throw InputError(path, "layer",
                       "no view layer \"" + wanted + "\" in the file" +
                           (named.empty() ? std::string(" (it has no G-buffer channels with a layer prefix)")
                                          : "; its layers: " + join(named)));
    chosen = wanted;
    return with_shared(it->second, shared);
  }
  if (with_position.size() > 1)
    throw InputError(path, "layer",
                     "the file has several view layers with a position or depth pass (" + join(with_position) +
                         "); choose one (--layer NAME)");
  if (with_position.size() == 1) {
    chosen = *with_position.begin();
    return with_shared(layers.at(chosen), shared);
  }
  chosen.clear();
  if (named.empty() && shared && shared->has_position_or_depth()) return *shared;
  throw InputError(path, "P.X", "missing channel (the position, or a depth channel Z, is required)");
}

// Converts the file's float material value to an index; background pixels get 0 whatever
// the file holds there (Blender leaves garbage, and NaN, where nothing was hit).
void fill_material(GBuffer& g, const std::vector<float>& values, const std::string& path,
                   const std::string& channel) {
  for (std::size_t i = 0; i < g.pixels(); ++i) {
    if (is_background(g, i)) {
      g.material[i] = 0;
      continue;
    }
    double v = values[i];
    double r = std::isfinite(v) ? std::round(v) : v;  // std::round: halves away from zero
    if (!std::isfinite(r) || r < double(std::numeric_limits<int32_t>::min()) ||
        r > double(std::numeric_limits<int32_t>::max())) {
      int x = int(i % std::size_t(g.width)), y = int(i / std::size_t(g.width));
      throw InputError(path, channel,
                       "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") has material value " +
                           std::to_string(v) + ", which is not a finite 32-bit integer");
    }
    g.material[i] = int32_t(r);
  }
}

// Every plane holds width * height values; px, py, pz may instead be empty where depth stands
// for them (SPEC s.5), and depth is empty or whole.
void check_planes(const GBuffer& g, const std::string& name) {
  if (g.width < 0 || g.height < 0)
    throw InputError(name, "size", "negative size " + std::to_string(g.width) + "x" + std::to_string(g.height));
  std::size_t n = g.pixels();
  const bool depth_only = g.px.empty() && g.py.empty() && g.pz.empty() && g.depth.size() == n && n > 0;
  for (int s = 0; s < MAT; ++s) {
    if (s <= PZ && depth_only) continue;
    if ((s == U1 || s == V1) && !g.has_uv1()) continue;  // both empty: uv1 = uv0
    if (s >= TX && !g.has_tangents()) continue;          // all four empty: no tangent
    if (slot_plane(g, s)->size() != n)
      throw InputError(name, kSlotNames[s],
                       "plane has " + std::to_string(slot_plane(g, s)->size()) + " values; expected " +
                           std::to_string(n) + " (" + std::to_string(g.width) + "x" + std::to_string(g.height) +
                           ")");
  }
  if (g.material.size() != n)
    throw InputError(name, "mat",
                     "plane has " + std::to_string(g.material.size()) + " values; expected " + std::to_string(n));
  if (!g.depth.empty() && g.depth.size() != n)
    throw InputError(name, "Z",
                     "depth plane has " + std::to_string(g.depth.size()) + " values; expected " + std::to_string(n) +
                         " (or none)");
}

}  // namespace

namespace {

// The channels that come in groups: a coordinate pair whole or absent, and (SPEC s.5) the tangent
// T.X T.Y T.Z together (T.W alone, without them, means nothing and is left unread); some but not
// all of a group is an error naming the first missing one.
void check_pairs_and_tangent(LayerChannels& lc, const std::string& chosen, const std::string& path) {
  // A coordinate pair is one thing: half of it is more likely a broken file than "absent".
  for (int s : {U0, U1}) {
    if ((lc.channel[s] < 0) != (lc.channel[s + 1] < 0)) {
      int missing = lc.channel[s] < 0 ? s : s + 1;
      throw InputError(path, expected_name(chosen, lc, missing),
                       "missing channel (its pair " + lc.name[missing == s ? s + 1 : s] + " is present)");
    }
  }
  if (lc.has_group(kGroups[4])) {
    for (int s = TX; s <= TZ; ++s)
      if (lc.channel[s] < 0) {
        std::string present;
        for (int t = TX; t <= TZ; ++t)
          if (lc.channel[t] >= 0) present += (present.empty() ? "" : ", ") + lc.name[t];
        throw InputError(path, expected_name(chosen, lc, s),
                         "missing channel (the tangent is T.X T.Y T.Z together; the file has " + present + ")");
      }
  } else {
    lc.channel[TW] = -1;
  }
}

}  // namespace

GBuffer read_gbuffer(const std::string& path, const std::string& layer) {
  using namespace OIIO;
  // An EXR's magic number and header take more than 8 bytes; 64 GiB is 16 float planes of a
  // 32768 x 32768 frame.
  detail::check_input_file(path, "G-buffer", 8, 65536 * detail::kMiB);
  // SPEC s.5: a G-buffer is an EXR. Only OpenEXR's reader is given the file: ImageInput::open()
  // would hand a file it refuses to every other reader OpenImageIO has (LibRaw, FFmpeg, DICOM...).
  if (!detail::has_exr_magic(path))
    throw InputError(path, "", "not an OpenEXR file (it does not start with 76 2f 31 01); a G-buffer is an EXR");
  detail::check_image_structure(path, "G-buffer");
  auto in = ImageInput::create("openexr");
  ImageSpec opened;
  if (!in) throw InputError(path, "", "cannot read the G-buffer: " + OIIO::geterror());
  if (!in->open(path, opened)) throw InputError(path, "", "cannot read the G-buffer: " + in->geterror());
  const ImageSpec& spec = in->spec();
  if (spec.deep) throw InputError(path, "", "deep images are not G-buffers");
  if (spec.depth > 1) throw InputError(path, "", "volume images are not G-buffers");
  // The 64 GiB above is 16 float planes of 2^30 pixels; a side of more than 65536 is surely a
  // broken header (and would make one row of the bands below large).
  if (spec.width < 1 || spec.height < 1 || spec.width > kMaxSide || spec.height > kMaxSide ||
      std::size_t(spec.width) * std::size_t(spec.height) > kMaxPixels)
    throw InputError(path, "size",
                     "the data window is " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                         "; expected 1 to " + std::to_string(kMaxSide) + " pixels each way and at most 2^30 pixels");

  // Sort the channels into layers and slots.
  std::map<std::string, LayerChannels> layers;
  for (int c = 0; c < spec.nchannels; ++c) {
    const std::string& name = spec.channelnames[c];
    ChannelName cn = split_channel(name);
    auto [slot, priority] = classify(cn);
    if (slot < 0) continue;
    LayerChannels& lc = layers[cn.layer];
    if (priority == 1) lc.blender = true;
    if (lc.channel[slot] >= 0 && lc.priority[slot] <= priority) continue;  // e.g. mat beats IndexMA.X
    lc.channel[slot] = c;
    lc.priority[slot] = priority;
    lc.name[slot] = name;
  }
  std::string chosen;
  LayerChannels lc = choose_layer(layers, path, layer, chosen);
  // SPEC s.5: P when the file has it, else depth (positions_from_depth() rebuilds P).
  const bool from_depth = !lc.has_group(kGroups[0]) && lc.channel[DEPTH] >= 0;
  if (from_depth) {
    for (int s = PX; s <= PZ; ++s) lc.channel[s] = -1;
  } else {
    lc.channel[DEPTH] = -1;  // a file with both uses P
    for (int s = PX; s <= PZ; ++s)
      if (lc.channel[s] < 0)
        throw InputError(path, expected_name(chosen, lc, s),
                         s == PX && !lc.has_group(kGroups[0])
                             ? "missing channel (the position, or a depth channel Z, is required)"
                             : "missing channel (required)");
  }
  for (int s = NX; s <= NZ; ++s)
    if (lc.channel[s] < 0) throw InputError(path, expected_name(chosen, lc, s), "missing channel (required)");
  check_pairs_and_tangent(lc, chosen, path);

  // Read only the span of channels we use, as float whatever the file stores (half or float), in
  // bands of rows (image_rows.hpp): the planes grow with what the file really holds.
  int chbegin = spec.nchannels, chend = 0;
  for (int s = 0; s < kSlots; ++s)
    if (lc.channel[s] >= 0) chbegin = std::min(chbegin, lc.channel[s]), chend = std::max(chend, lc.channel[s] + 1);
  const int span = chend - chbegin;
  GBuffer g;
  g.width = spec.width;
  g.height = spec.height;
  const std::size_t width = std::size_t(spec.width), total = g.pixels();
  std::vector<float> mat;  // the material channel as stored; fill_material() converts it
  auto plane_of = [&](int s) { return s == MAT ? &mat : slot_plane(g, s); };
  const int band = detail::band_rows(spec, width * std::size_t(span) * sizeof(float));
  std::vector<float> data;
  for (int y0 = 0; y0 < spec.height; y0 += band) {
    const int y1 = std::min(spec.height, y0 + band);
    const std::size_t n = std::size_t(y1 - y0) * width;
    data.resize(n * std::size_t(span));
    if (!detail::read_rows(*in, y0, y1, chbegin, chend, TypeDesc::FLOAT, data.data()))
      throw InputError(path, "",
                       "cannot read the pixels (rows " + std::to_string(y0) + " to " + std::to_string(y1 - 1) +
                           "): " + in->geterror());
    for (int s = 0; s < kSlots; ++s) {
      if (lc.channel[s] < 0) continue;
      std::vector<float>& plane = *plane_of(s);
      const std::size_t done = plane.size();
      // Grown by doubling, but never past the frame: no more than the planes' own size at the end.
      if (done + n > plane.capacity()) plane.reserve(std::min(total, std::max(done + n, 2 * plane.capacity())));
      plane.resize(done + n);
      const std::size_t c = std::size_t(lc.channel[s] - chbegin);
      for (std::size_t i = 0; i < n; ++i) plane[done + i] = data[i * std::size_t(span) + c];
    }
  }
  in->close();
  data = {};
  // Absent channels: zeros (SPEC s.5), except P when depth stands for it, and uv1 (a pair, read
  // whole or refused above): empty u1 and v1, which mean uv1 = uv0 (itself 0 when absent).
  const bool uv1_absent = lc.channel[U1] < 0;
  for (int s = PX; s <= V1; ++s)
    if (lc.channel[s] < 0 && !(from_depth && s <= PZ) && !(uv1_absent && s >= U1))
      slot_plane(g, s)->assign(total, 0.0f);
  // The tangent's T.W absent: +1 (SPEC s.5).
  if (lc.channel[TX] >= 0 && lc.channel[TW] < 0) g.tw.assign(total, 1.0f);
  g.material.assign(total, 0);
  if (lc.channel[MAT] >= 0) fill_material(g, mat, path, lc.name[MAT]);
  return g;
}

void write_gbuffer(const GBuffer& g, const std::string& path) {
  using namespace OIIO;
  check_planes(g, path);
  if (g.width <= 0 || g.height <= 0) throw Error("cannot write " + path + ": the G-buffer is empty");

  // P when there are positions, Z when there is depth (SPEC s.5: a reader uses P if both).
  std::vector<int> slots;
  for (int s = 0; s < kSlots; ++s) {
    if (s <= PZ && g.px.empty()) continue;
    if (s == DEPTH && g.depth.empty()) continue;
    if ((s == U1 || s == V1) && !g.has_uv1()) continue;  // uv1 = uv0: the reader's default again
    if (s >= TX && s <= TW && !g.has_tangents()) continue;  // no tangent
    slots.push_back(s);
  }
  const std::size_t nch = slots.size();
  ImageSpec spec(g.width, g.height, int(nch), TypeDesc::FLOAT);
  spec.channelnames.clear();
  for (int s : slots) spec.channelnames.emplace_back(kSlotNames[s]);
  spec.alpha_channel = -1;
  spec.attribute("compression", "zip");
  std::vector<float> data(g.pixels() * nch);
  for (std::size_t i = 0; i < g.pixels(); ++i) {
    float* d = &data[i * nch];
    for (std::size_t k = 0; k < nch; ++k)
      d[k] = slots[k] == MAT ? float(g.material[i])  // exact for |index| < 2^24
                             : (*slot_plane(g, slots[k]))[i];
  }

  detail::write_image_whole(path, "openexr", spec, data.data());
}

void validate_gbuffer(const GBuffer& g, const Scene& scene, const std::string& name) {
  check_planes(g, name);
  if (!g.has_tangents() && scene_needs_tangents(scene)) {
    std::size_t k = 0;
    while (!scene.materials[k].needs_tangent()) ++k;
    const Material& m = scene.materials[k];
    throw InputError(name, "T.X",
                     "missing channel: the scene's materials[" + std::to_string(k) + "] has a " +
                         (m.normal_map.texture >= 0 ? "normal_map" : "bump_map") +
                         ", which needs the tangent channels T.X T.Y T.Z (SPEC s.5)");
  }
  if (needs_positions(g) && !scene.camera)
    throw InputError(scene.source.empty() ? name : scene.source, "camera",
                     "missing: the G-buffer " + name +
                         " gives depth and no position (P.X P.Y P.Z); rebuilding P from its depth channel needs "
                         "the scene's top-level \"camera\" (SPEC s.5)");
  std::size_t materials = scene.materials.size();
  for (std::size_t i = 0; i < g.pixels(); ++i) {
    if (is_background(g, i)) continue;
    int32_t m = g.material[i];
    if (m < 0 || std::size_t(m) >= materials) {
      int x = int(i % std::size_t(g.width)), y = int(i / std::size_t(g.width));
      throw InputError(name, "mat",
                       "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") has material index " +
                           std::to_string(m) + "; the scene has " + std::to_string(materials) + " materials");
    }
  }
}

}  // namespace clshade
