#include "deltasim/formulation/formulation.hpp"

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

}  // namespace deltasim
