#pragma once
// Shared helpers for the tests: the report's robot and random states.
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "deltasim/config/case_config.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/model.hpp"
#include "deltasim/simulation/simulate.hpp"

namespace deltasim::test {

inline std::string source_path(const std::string& relative) { return std::string(DELTASIM_SOURCE_DIR) + "/" + relative; }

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
