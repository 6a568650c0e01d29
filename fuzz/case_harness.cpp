#include "case_harness.hpp"

#include <exception>
#include <sstream>
#include <string>
#include <vector>

#include "deltasim/config/case_file.hpp"
#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/formulation/make_formulation.hpp"
#include "deltasim/simulation/simulate.hpp"

namespace deltasim::fuzz {

void exercise_case_input(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::string text = input;
  std::vector<std::string> overrides;
  if (const auto marker = input.find("#%SET\n"); marker != std::string::npos) {
    text = input.substr(0, marker);
    // One --set argument per line; with a record separator (0x1e) anywhere, one per record, so
    // that arguments holding newlines and other control characters are fuzzed too.
    const std::string rest_text = input.substr(marker + 6);
    const char separator = rest_text.find('\x1e') != std::string::npos ? '\x1e' : '\n';
    std::stringstream rest(rest_text);
    for (std::string arg; std::getline(rest, arg, separator) && overrides.size() < 16;) overrides.push_back(arg);
  }
  try {
    // Relative table paths resolve against the fuzzer's working directory.
    const CaseConfig config = parse_case(text, "fuzz/case.toml", overrides);
    const Model model = build_model(config);
    const MechanicalPose pose = resolve_initial_pose(model, config.initial);
    const auto actuator = make_actuator(model, config, pose.q);
    ActuatorState state = actuator->initial_state();
    actuator->sample(state, 0.0, pose.q, pose.v, nullptr);
    const auto formulation = make_formulation(model, {*actuator, state}, config.solver);
    const InitialValues iv = formulation->initial_values(pose, 0.0);
    std::vector<double> g(static_cast<std::size_t>(formulation->root_count()));
    formulation->roots(0.0, iv.y.data(), g.data());
  } catch (const std::exception&) {
    // Rejected input: every rejection is an exception with a message; that is the contract.
  }
}

}  // namespace deltasim::fuzz
