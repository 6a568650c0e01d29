#include "deltasim/formulation/implicit_system.hpp"

namespace deltasim {

SparsityPattern SparsityPattern::from_structure(const Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& s) {
  SparsityPattern p;
  p.n = static_cast<int>(s.cols());
  p.column_start.reserve(p.n + 1);
  p.column_start.push_back(0);
  for (int c = 0; c < p.n; ++c) {
    for (int r = 0; r < s.rows(); ++r)
      if (s(r, c)) p.row_index.push_back(r);
    p.column_start.push_back(p.nonzeros());
  }
  return p;
}

SparsityPattern probe_pattern(const ImplicitSystem& f,
                              const std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>>& samples) {
  const int n = f.size();
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> s =
      Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(n, n, false);
  Eigen::MatrixXd J(n, n);
  double cj = 1.37;
  for (const auto& [y, yp] : samples) {
    f.jacobian(0.123, y.data(), yp.data(), cj, J);
    s = s.array() || (J.array() != 0.0);
    cj *= 3.1;
  }
  f.mark_structure(s);
  return SparsityPattern::from_structure(s);
}

}  // namespace deltasim
