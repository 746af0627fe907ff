#pragma once
// Errors. Every failure clshade reports is one of these; what() is a single line a CLI can print.
#include <stdexcept>
#include <string>

namespace clshade {

// Base of all clshade errors.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad input: a scene, G-buffer or texture that does not meet SPEC. The message names the file,
// the key (or channel, or pixel) and what was expected.
class InputError : public Error {
 public:
  InputError(const std::string& file, const std::string& key, const std::string& problem);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_, key_, problem_;
};

// An OpenCL call failed: names the call and the error ("clEnqueueNDRangeKernel failed:
// CL_OUT_OF_RESOURCES (-5)").
class CLError : public Error {
 public:
  CLError(const std::string& call, int code, const std::string& detail = "");
  int code() const { return code_; }
  const std::string& call() const { return call_; }

 private:
  std::string call_;
  int code_;
};

// A kernel build failed; carries the compiler's log and the options it was built with.
class BuildError : public CLError {
 public:
  BuildError(int code, const std::string& options, const std::string& log);
  const std::string& log() const { return log_; }
  const std::string& options() const { return options_; }

 private:
  std::string options_, log_;
};

// "CL_OUT_OF_RESOURCES" for -5, "CL_UNKNOWN_ERROR" for codes it does not know.
const char* cl_error_name(int code);

}  // namespace clshade
