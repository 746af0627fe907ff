#pragma once
// The scene on the device: its lights (sorted by type into three record arrays, point lights and
// spots in space order), materials and
// textures as kernels/layout.h lays them out, the host staging each array is written from, and
// the frame's constants (eye, ambient, background) as the kernel takes them. It also keeps the
// scene as last given, without the texels, for the checks and decisions of later changes.
#include <cstddef>
#include <vector>

#include "clshade/context.hpp"
#include "clshade/scene.hpp"
#include "device_array.hpp"

namespace clshade::detail {

// A double as hi + lo floats: hi = fl(x), lo = fl(x - hi). The kernels form Q - P as
// (hi - P) + lo, close to the double difference where P is near Q.
void split(double x, float& hi, float& lo);
float to_float_clamped(double x);

class DeviceScene {
 public:
  explicit DeviceScene(Context& context) : context_(context) {}
  ~DeviceScene() { wait_all(); }
  DeviceScene(DeviceScene&&) = delete;

  // The scene's arrays are buffers: each must fit the device's largest allocation. Throws Error
  // naming the count and the most the device holds; changes nothing.
  void check_lights(const std::vector<Light>& lights) const;

  // The eye, ambient, background, source and camera of `scene`.
  void set_frame_constants(const Scene& scene);
  void set_eye(const Vec3& eye);
  // The lights' positions are written relative to `origin` (Renderer's origin()), in double
  // before the split.
  void upload_lights(const std::vector<Light>& lights, const Vec3& origin);
  // case_of[k]: the light loop compiled for material k (KernelConfig::case_of; 0: the run-time one).
  // custom_models: the variant's custom models in name order (KernelConfig::custom_models).
  void upload_materials(const std::vector<Material>& list, const std::vector<int>& case_of,
                        const std::vector<std::string>& custom_models);
  // Written only where what would be written differs from what is there, or with `force`.
  void upload_textures(const std::vector<Texture>& textures, bool force);
  // Waits for the writes from the staging memory (errors dropped: for destructors).
  void wait_all() noexcept;

  const Scene& scene() const { return scene_; }
  int n_point() const { return n_point_; }
  int n_directional() const { return n_directional_; }
  int n_spot() const { return n_spot_; }
  const cl::Buffer& point_lights() const { return point_lights_.buffer; }
  const cl::Buffer& directional_lights() const { return directional_lights_.buffer; }
  const cl::Buffer& spot_lights() const { return spot_lights_.buffer; }
  const cl::Buffer& materials() const { return materials_.buffer; }
  const cl::Buffer& texture_info() const { return texture_info_.buffer; }
  const cl::Buffer& texels() const { return texels_.buffer; }
  // The records as written (the culling planes are made from them), and the scene light each
  // point and spot record holds (the records are in space order: device_scene.cpp).
  const std::vector<float>& point_records() const { return point_staging_; }
  const std::vector<float>& spot_records() const { return spot_staging_; }
  const std::vector<std::size_t>& point_sources() const { return point_source_; }
  const std::vector<std::size_t>& spot_sources() const { return spot_source_; }
  float max_texel() const { return max_texel_; }  // the largest R, G or B of the uploaded texels
  // The eye as float pairs, and the ambient and background colours as float.
  cl_float4 eye_hi() const { return {{eye_hi_[0], eye_hi_[1], eye_hi_[2], 0}}; }
  cl_float4 eye_lo() const { return {{eye_lo_[0], eye_lo_[1], eye_lo_[2], 0}}; }
  cl_float4 ambient() const { return {{ambient_[0], ambient_[1], ambient_[2], 0}}; }
  // The background's alpha rides in w: 0 (SPEC s.6), or 1 where an opaque background is asked for.
  cl_float4 background() const { return {{background_[0], background_[1], background_[2], background_alpha_}}; }
  void set_opaque_background(bool on) { background_alpha_ = on ? 1.0f : 0.0f; }
  bool opaque_background() const { return background_alpha_ != 0.0f; }

  std::size_t buffers_created() const { return buffers_created_; }
  std::size_t texture_uploads() const { return texture_uploads_; }

 private:
  void write(DeviceArray& array, const void* data, std::size_t bytes, std::size_t min_bytes, const char* what);

  Context& context_;
  Scene scene_;  // without the texels: texel_staging_ holds them as uploaded
  DeviceArray point_lights_, directional_lights_, spot_lights_, materials_, texture_info_, texels_;
  std::vector<float> point_staging_, directional_staging_, spot_staging_, material_staging_;
  std::vector<std::size_t> point_source_, spot_source_;
  std::vector<cl_int4> info_staging_;     // also what is on the device: compared by upload_textures()
  std::vector<cl_float4> texel_staging_;  // likewise
  int n_point_ = 0, n_directional_ = 0, n_spot_ = 0;
  float max_texel_ = 0;
  float eye_hi_[3] = {0, 0, 0}, eye_lo_[3] = {0, 0, 0};
  float ambient_[3] = {0, 0, 0}, background_[3] = {0, 0, 0};
  float background_alpha_ = 0;
  std::size_t buffers_created_ = 0, texture_uploads_ = 0;
};

}  // namespace clshade::detail
