#pragma once
// Shared by the tests that run the deltasim executable: its exit code and output, and the HDF5
// attributes they read back.
#include <array>
#include <cstdio>
#include <string>

#include <hdf5.h>
#include <sys/wait.h>

namespace deltasim::test {

struct CommandResult {
  int code;            ///< exit code; -1 when killed by a signal (a crash)
  std::string output;  ///< stdout and stderr
};

inline CommandResult run_command(const std::string& command) {
  CommandResult r{-1, ""};
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), pipe)) r.output += buf.data();
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// `deltasim ARGS`.
inline CommandResult run_deltasim(const std::string& args) {
  return run_command(std::string(DELTASIM_EXE) + " " + args);
}

/// A string attribute, or "<missing>".
inline std::string string_attribute(hid_t loc, const char* name) {
  const hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  if (a < 0) return "<missing>";
  const hid_t t = H5Aget_type(a);
  char* value = nullptr;
  H5Aread(a, t, &value);
  std::string out = value ? value : "";
  H5free_memory(value);
  H5Tclose(t);
  H5Aclose(a);
  return out;
}

}  // namespace deltasim::test
