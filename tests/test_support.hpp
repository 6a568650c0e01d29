#pragma once
// Shared helpers for the tests: the report's robot and random states.
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "deltasim/config/case_config.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/model.hpp"
#include "deltasim/simulation/simulate.hpp"

namespace deltasim::test {

inline std::string source_path(const std::string& relative) {
  return std::string(DELTASIM_SOURCE_DIR) + "/" + relative;
}

/// `text` written to NAME in the tests' temporary folder; returns its path.
inline std::string temp_file(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

/// A file's bytes ("" when it cannot be read).
inline std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// The message of the CaseError that loading `file` with `overrides` throws ("" if none).
inline std::string case_error_of_file(const std::string& file, const std::vector<std::string>& overrides) {
  try {
    load_case(file, overrides);
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

/// The report's robot with its rounded masses (m1 = 0.103 kg, m2 = 0.124 kg).
inline RobotConfig report_robot() {
  RobotConfig r;
  r.links.upper_arm_mass = 0.103;
  r.links.forearm_mass = 0.124;
  return r;
}

inline Model report_model(Variant variant, double alpha = 0.5) {
  return build_model(report_robot(), ModelConfig{variant, alpha});
}

/// A Delta as built, not as drawn: every chain with its own lengths, radii, direction on the
/// base and link masses (a few per cent apart, the direction by a few degrees).
inline RobotConfig asymmetric_robot() {
  RobotConfig r;
  r.upper_arm_length = PerChain(0.5, 0.515, 0.49);
  r.forearm_length = PerChain(0.6, 0.62, 0.585);
  r.base_radius = PerChain(0.1, 0.108, 0.095);
  r.platform_radius = PerChain(0.05, 0.046, 0.054);
  r.chain_angles = PerChain(0.03, 2.0943951023931953 - 0.05, 4.1887902047863905 + 0.04);
  r.links.upper_arm_mass = PerChain(0.103, 0.11, 0.098);
  r.links.forearm_mass = PerChain(0.124, 0.13, 0.119);
  r.links.upper_arm_inertia = PerChain(0.0086, 0.0095, 0.0079);
  return r;
}

inline Model asymmetric_model(Variant variant, double alpha = 0.5) {
  return build_model(asymmetric_robot(), ModelConfig{variant, alpha});
}

/// Motor angles well inside the workspace.
inline Vec3 random_angles(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.2, 1.1);
  return {u(rng), u(rng), u(rng)};
}

inline Vec6 random_pose(const Model& model, std::mt19937& rng) {
  for (;;) {
    if (auto q = pose_from_angles(model, random_angles(rng))) return *q;
  }
}

inline Vec6 random_vector6(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vec6 v;
  for (auto& x : v) x = u(rng);
  return v;
}

/// Keeps every sample of a run.
struct Recorder : SampleSink {
  std::vector<Sample> samples;
  void write(const Sample& s) override { samples.push_back(s); }
};

}  // namespace deltasim::test
