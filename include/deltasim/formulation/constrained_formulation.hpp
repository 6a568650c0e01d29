#pragma once
// What the formulations in (q, v, lambda, ...) share: the actuator's states after the
// mechanical unknowns, and everything that follows from that alone (size, offset, switching
// functions, structure). `index1` (with `baumgarte` and `projection`) and `ggl` derive from it.
#include "deltasim/formulation/actuator_block.hpp"
#include "deltasim/formulation/formulation.hpp"
#include "deltasim/formulation/solver_config.hpp"
#include "deltasim/model/actuator.hpp"
#include "deltasim/model/model.hpp"

namespace deltasim {

class ConstrainedFormulation : public Formulation {
 public:
  int size() const final { return mechanical_size_ + actuator_.size(); }
  const SparsityPattern& pattern() const final { return pattern_; }
  int actuator_offset() const final { return actuator_.offset(); }
  int root_count() const final { return actuator_.root_count(); }
  void roots(double t, const double* y, double* g) const final { actuator_.roots(t, y, g); }
  void mark_structure(Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& s) const final {
    actuator_.mark_structure(s);
  }

 protected:
  /// `mechanical_size` unknowns (q, v, lambda, ...) come first, the actuator's after them.
  ConstrainedFormulation(const Model& model, const ActuatorView& input, const SolverConfig& solver, int mechanical_size)
      : model_(model),
        input_(input),
        actuator_(input, mechanical_size),
        solver_(solver),
        mechanical_size_(mechanical_size) {}

  const Model& model_;
  ActuatorView input_;
  ActuatorBlock actuator_;  ///< the actuator states after the mechanical unknowns
  SolverConfig solver_;
  SparsityPattern pattern_;  ///< set by the derived constructor (probing needs the residual)

 private:
  int mechanical_size_;
};

}  // namespace deltasim
