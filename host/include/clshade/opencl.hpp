#pragma once
// The OpenCL C++ bindings as clshade uses them. Debian 12's opencl-clhpp-headers (2023.02.06)
// does not compile with a target version above 1.2 together with a minimum of 1.2, and PoCL's
// device language is OpenCL C 1.2 anyway (docs/DECISIONS.md). Exceptions are off: every
// call's return code is checked by clshade and turned into a CLError.
#ifndef CL_HPP_TARGET_OPENCL_VERSION
#define CL_HPP_TARGET_OPENCL_VERSION 120
#endif
#ifndef CL_HPP_MINIMUM_OPENCL_VERSION
#define CL_HPP_MINIMUM_OPENCL_VERSION 120
#endif
#ifndef CL_TARGET_OPENCL_VERSION
#define CL_TARGET_OPENCL_VERSION 120
#endif
#include <CL/opencl.hpp>

#include "clshade/error.hpp"

namespace clshade {

// Throws CLError(call, code) unless code is CL_SUCCESS.
inline void check(int code, const char* call) {
  if (code != CL_SUCCESS) throw CLError(call, code);
}

}  // namespace clshade
