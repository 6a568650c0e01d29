#include "deltasim/output/workspace_file.hpp"

#include <string>
#include <vector>

namespace deltasim {

void write_workspace(Hdf5File& file, const CaseConfig& config, const WorkspaceMap& map) {
  using Dims = std::vector<unsigned long long>;
  const auto size = [](const Eigen::ArrayXd& a) { return static_cast<unsigned long long>(a.size()); };
  const Dims grid{size(map.x), size(map.y), size(map.z)};
  const Dims per_motor{grid[0], grid[1], grid[2], 3};
  file.write_array("x", {grid[0]}, map.x.data(), {"x"}, {"m"});
  file.write_array("y", {grid[1]}, map.y.data(), {"y"}, {"m"});
  file.write_array("z", {grid[2]}, map.z.data(), {"z"}, {"m"});
  file.write_array("reachable", grid, map.reachable.data(), {"reachable"}, {"1"});
  file.write_array("safe", grid, map.safe.data(), {"safe"}, {"1"});
  file.write_array("condition_number", grid, map.condition_number.data(), {"condition_number"}, {"1"});
  file.write_array("serial_distance", grid, map.serial_distance.data(), {"serial_distance"}, {"1"});
  file.write_array("parallel_distance", grid, map.parallel_distance.data(), {"parallel_distance"}, {"1"});
  file.write_array("holding_torque", per_motor, map.holding_torque.data(), {"tau1", "tau2", "tau3"},
                   {"N m", "N m", "N m"});

  write_case_attributes(file.id(), config);
  file.set_root_attribute("program", "deltasim workspace");
  file.set_root_attribute("resolution", static_cast<long long>(map.x.size()));
  file.set_root_attribute("reachable_points", static_cast<long long>(map.reachable_points()));
  file.set_root_number("reachable_fraction", map.reachable_fraction());
  file.set_root_number("reachable_volume", map.reachable_volume());
  file.set_root_number("safety_serial_margin", config.safety.serial_margin);
  file.set_root_number("safety_parallel_margin", config.safety.parallel_margin);
}

}  // namespace deltasim
