#pragma once
// The whole public API.
#include "clshade/camera.hpp"
#include "clshade/compare.hpp"
#include "clshade/context.hpp"
#include "clshade/error.hpp"
#include "clshade/gbuffer.hpp"
#include "clshade/image.hpp"
#include "clshade/kernel_config.hpp"
#include "clshade/raycast.hpp"
#include "clshade/reference.hpp"
#include "clshade/renderer.hpp"
#include "clshade/scene.hpp"
#include "clshade/stability.hpp"
