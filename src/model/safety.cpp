#include "deltasim/model/safety.hpp"

#include <fmt/format.h>

#include "deltasim/model/kinematics.hpp"

namespace deltasim {

std::optional<std::string> singularity_violation(const Model& model, const SafetyConfig& safety, const Vec6& q) {
  const SingularityMeasures s = singularity_measures(model, q);
  Eigen::Index arm = 0;
  const double serial = s.serial.minCoeff(&arm);
  if (!(serial >= safety.serial_margin))
    return fmt::format("serial singularity of arm {}: |d.e|/(L1 L2) = {:.3e} < safety.serial_margin = {:.1e}", arm + 1,
                       serial, safety.serial_margin);
  if (!(s.parallel >= safety.parallel_margin))
    return fmt::format("parallel singularity: |det(d1,d2,d3)|/L2^3 = {:.3e} < safety.parallel_margin = {:.1e}",
                       s.parallel, safety.parallel_margin);
  return std::nullopt;
}

}  // namespace deltasim
