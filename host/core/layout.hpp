#pragma once
// The kernels' records, counters and parameter lists as the host sees them: kernels/layout.h,
// compiled here as C++ inside clshade::layout, and an enumerator per kernel argument made from
// its parameter lists, so that an argument is set by name in any order and the host checks that
// every one was set.
#include <cstdint>

#include "clshade/opencl.hpp"

namespace clshade::layout {
#include "layout.h"

#define CLSHADE_ARG_COMMA() ,
#define CLSHADE_SHADE_ENUM(type, name) SA_##name
#define CLSHADE_BOUNDS_ENUM(type, name) BA_##name
#define CLSHADE_LISTS_ENUM(type, name) LA_##name
#define CLSHADE_SCAN_ENUM(type, name) CA_##name
#define CLSHADE_BLOCK_ENUM(type, name) KA_##name
#define CLSHADE_REACH_ENUM(type, name) RA_##name
enum ShadeArg : unsigned { SHADE_ARG_LIST(CLSHADE_SHADE_ENUM, CLSHADE_ARG_COMMA), SA_COUNT };
enum BoundsArg : unsigned { BOUNDS_ARG_LIST(CLSHADE_BOUNDS_ENUM, CLSHADE_ARG_COMMA), BA_COUNT };
enum ListsArg : unsigned { LISTS_ARG_LIST(CLSHADE_LISTS_ENUM, CLSHADE_ARG_COMMA), LA_COUNT };
enum ScanArg : unsigned { SCAN_ARG_LIST(CLSHADE_SCAN_ENUM, CLSHADE_ARG_COMMA), CA_COUNT };
enum BlockArg : unsigned { BLOCK_ARG_LIST(CLSHADE_BLOCK_ENUM, CLSHADE_ARG_COMMA), KA_COUNT };
enum ReachArg : unsigned { REACH_ARG_LIST(CLSHADE_REACH_ENUM, CLSHADE_ARG_COMMA), RA_COUNT };
#undef CLSHADE_SHADE_ENUM
#undef CLSHADE_BOUNDS_ENUM
#undef CLSHADE_LISTS_ENUM
#undef CLSHADE_SCAN_ENUM
#undef CLSHADE_BLOCK_ENUM
#undef CLSHADE_REACH_ENUM
#undef CLSHADE_ARG_COMMA
static_assert(SA_COUNT <= 64 && BA_COUNT <= 64 && LA_COUNT <= 64 && CA_COUNT <= 64 && KA_COUNT <= 64 && RA_COUNT <= 64,
              "ArgBinder's mask holds 64 arguments");

// Sets a kernel's arguments by their enumerators and checks, before the launch, that each was
// set: a parameter added to a list without a value on the host fails here, with its index.
template <class Index, unsigned Count>
class ArgBinder {
 public:
  ArgBinder(const cl::Kernel& kernel, const char* name) : kernel_(kernel), name_(name) {}
  template <class T>
  void operator()(Index i, const T& value) {
    check(kernel_.setArg(cl_uint(i), value), name_);
    set_ |= std::uint64_t(1) << unsigned(i);
  }
  // Throws Error naming the first argument left unset.
  void check_all() const;

 private:
  cl::Kernel kernel_;
  const char* name_;
  std::uint64_t set_ = 0;
};

}  // namespace clshade::layout
