#include "deltasim/model/andrews.hpp"

#include <cmath>
#include <vector>

namespace deltasim {
namespace {

enum Coordinate { kBeta, kTheta, kGamma, kPhi, kDelta, kOmega, kEpsilon };

/// One link of a planar loop: the vector amplitude * R(quarter * pi/2) (cos a, sin a), where the
/// angle a is the sum of some coordinates. R(pi/2) (cos a, sin a) = (-sin a, cos a) exactly.
struct LoopTerm {
  double amplitude;
  bool quarter;
  std::vector<int> angles;  ///< the coordinates whose sum is a
};

/// A loop: its links from the origin O minus the fixed point it closes on, (x, y) = 0.
struct Loop {
  std::vector<LoopTerm> terms;
  double x, y;
};

/// The three loops of the mechanism, each closing through O-F-E: on B (the gamma body), and on A
/// through the delta and the epsilon bodies.
std::array<Loop, 3> loops(const AndrewsParameters& p) {
  const LoopTerm crank{p.rr, false, {kBeta}}, rod{-p.d, false, {kBeta, kTheta}};
  return {{{{crank, rod, {p.ss, true, {kGamma}}}, p.xb, p.yb},
           {{crank, rod, {p.e, true, {kPhi, kDelta}}, {-p.zt, false, {kDelta}}}, p.xa, p.ya},
           {{crank, rod, {-p.zf, false, {kOmega, kEpsilon}}, {p.u, true, {kEpsilon}}}, p.xa, p.ya}}};
}

double angle_of(const LoopTerm& term, const Eigen::VectorXd& x) {
  double a = 0;
  for (const int k : term.angles) a += x[k];
  return a;
}

/// w(a) and its derivative dw/da = R(pi/2) w (and d2w/da2 = -w).
Eigen::Vector2d link(const LoopTerm& term, double a) {
  const double c = std::cos(a), s = std::sin(a);
  return term.quarter ? Eigen::Vector2d(-term.amplitude * s, term.amplitude * c)
                      : Eigen::Vector2d(term.amplitude * c, term.amplitude * s);
}
Eigen::Vector2d turn(const Eigen::Vector2d& w) { return {-w.y(), w.x()}; }

/// The spring from D (on the gamma body) to the fixed point C: its length L, s = (D - C) . D'
/// and s' = |D'|^2 + (D - C) . D'' with ' = d/dgamma.
struct Spring {
  double length, s, ds;
};
Spring spring(const AndrewsParameters& p, double gamma) {
  const double c = std::cos(gamma), sn = std::sin(gamma);
  const Eigen::Vector2d arm(p.sd * c + p.sc * sn, p.sd * sn - p.sc * c);  // D - B
  const Eigen::Vector2d delta = arm + Eigen::Vector2d(p.xb - p.xc, p.yb - p.yc);
  const Eigen::Vector2d darm = turn(arm);
  return {delta.norm(), delta.dot(darm), darm.squaredNorm() - delta.dot(arm)};
}

}  // namespace

AndrewsSqueezer::AndrewsSqueezer(const AndrewsParameters& p) : p_(p) {}

std::string AndrewsSqueezer::coordinate_name(int k) const {
  static constexpr const char* names[7] = {"beta", "Theta", "gamma", "Phi", "delta", "Omega", "epsilon"};
  return names[k];
}

void AndrewsSqueezer::mass_matrix(const Vector& q, Matrix& M) const {
  const AndrewsParameters& p = p_;
  const double ct = std::cos(q[kTheta]), sp = std::sin(q[kPhi]), so = std::sin(q[kOmega]);
  const double e4 = p.e - p.ea, f6 = p.zf - p.fa;
  M.setZero();
  M(0, 0) = p.m1 * p.ra * p.ra + p.m2 * (p.rr * p.rr - 2 * p.da * p.rr * ct + p.da * p.da) + p.i1 + p.i2;
  M(0, 1) = M(1, 0) = p.m2 * (p.da * p.da - p.da * p.rr * ct) + p.i2;
  M(1, 1) = p.m2 * p.da * p.da + p.i2;
  M(2, 2) = p.m3 * (p.sa * p.sa + p.sb * p.sb) + p.i3;
  M(3, 3) = p.m4 * e4 * e4 + p.i4;
  M(3, 4) = M(4, 3) = p.m4 * (e4 * e4 + p.zt * e4 * sp) + p.i4;
  M(4, 4) = p.m4 * (p.zt * p.zt + 2 * p.zt * e4 * sp + e4 * e4) + p.m5 * (p.ta * p.ta + p.tb * p.tb) + p.i4 + p.i5;
  M(5, 5) = p.m6 * f6 * f6 + p.i6;
  M(5, 6) = M(6, 5) = p.m6 * (f6 * f6 - p.u * f6 * so) + p.i6;
  M(6, 6) = p.m6 * (f6 * f6 - 2 * p.u * f6 * so + p.u * p.u) + p.m7 * (p.ua * p.ua + p.ub * p.ub) + p.i6 + p.i7;
}

void AndrewsSqueezer::mass_times_accel_dq(const Vector& q, const Vector& a, Matrix& out) const {
  const AndrewsParameters& p = p_;
  out.setZero();
  const double k2 = p.m2 * p.da * p.rr * std::sin(q[kTheta]);           // -dM01/dTheta, -dM00/dTheta / 2
  const double k4 = p.m4 * p.zt * (p.e - p.ea) * std::cos(q[kPhi]);     // dM34/dPhi, dM44/dPhi / 2
  const double k6 = -p.m6 * p.u * (p.zf - p.fa) * std::cos(q[kOmega]);  // dM56/dOmega, dM66/dOmega / 2
  out(0, kTheta) = 2 * k2 * a[0] + k2 * a[1];
  out(1, kTheta) = k2 * a[0];
  out(3, kPhi) = k4 * a[4];
  out(4, kPhi) = k4 * a[3] + 2 * k4 * a[4];
  out(5, kOmega) = k6 * a[6];
  out(6, kOmega) = k6 * a[5] + 2 * k6 * a[6];
}

void AndrewsSqueezer::forces(double, const Vector& q, const Vector& v, Vector& f) const {
  const AndrewsParameters& p = p_;
  const double c2 = p.m2 * p.da * p.rr, c4 = p.m4 * p.zt * (p.e - p.ea), c6 = p.m6 * p.u * (p.zf - p.fa);
  const double st = std::sin(q[kTheta]), cp = std::cos(q[kPhi]), co = std::cos(q[kOmega]);
  const Spring sp = spring(p, q[kGamma]);
  f[0] = p.mom - c2 * v[kTheta] * (v[kTheta] + 2 * v[kBeta]) * st;
  f[1] = c2 * v[kBeta] * v[kBeta] * st;
  f[2] = -p.c0 * (sp.length - p.l0) / sp.length * sp.s;  // -dV/dgamma of c0 (L - l0)^2 / 2
  f[3] = c4 * v[kDelta] * v[kDelta] * cp;
  f[4] = -c4 * v[kPhi] * (v[kPhi] + 2 * v[kDelta]) * cp;
  f[5] = -c6 * v[kEpsilon] * v[kEpsilon] * co;
  f[6] = c6 * v[kOmega] * (v[kOmega] + 2 * v[kEpsilon]) * co;
}

void AndrewsSqueezer::forces_dq(double, const Vector& q, const Vector& v, Matrix& out) const {
  const AndrewsParameters& p = p_;
  const double c2 = p.m2 * p.da * p.rr, c4 = p.m4 * p.zt * (p.e - p.ea), c6 = p.m6 * p.u * (p.zf - p.fa);
  const double ct = std::cos(q[kTheta]), sp = std::sin(q[kPhi]), so = std::sin(q[kOmega]);
  out.setZero();
  out(0, kTheta) = -c2 * v[kTheta] * (v[kTheta] + 2 * v[kBeta]) * ct;
  out(1, kTheta) = c2 * v[kBeta] * v[kBeta] * ct;
  const Spring s = spring(p, q[kGamma]);
  // f2 = -c0 (1 - l0 / L) s with dL/dgamma = s / L.
  out(2, kGamma) = -p.c0 * (p.l0 / (s.length * s.length) * (s.s / s.length) * s.s + (1 - p.l0 / s.length) * s.ds);
  out(3, kPhi) = -c4 * v[kDelta] * v[kDelta] * sp;
  out(4, kPhi) = c4 * v[kPhi] * (v[kPhi] + 2 * v[kDelta]) * sp;
  out(5, kOmega) = c6 * v[kEpsilon] * v[kEpsilon] * so;
  out(6, kOmega) = -c6 * v[kOmega] * (v[kOmega] + 2 * v[kEpsilon]) * so;
}

void AndrewsSqueezer::forces_dv(double, const Vector& q, const Vector& v, Matrix& out) const {
  const AndrewsParameters& p = p_;
  const double c2 = p.m2 * p.da * p.rr, c4 = p.m4 * p.zt * (p.e - p.ea), c6 = p.m6 * p.u * (p.zf - p.fa);
  const double st = std::sin(q[kTheta]), cp = std::cos(q[kPhi]), co = std::cos(q[kOmega]);
  out.setZero();
  out(0, kBeta) = -2 * c2 * v[kTheta] * st;
  out(0, kTheta) = -2 * c2 * (v[kTheta] + v[kBeta]) * st;
  out(1, kBeta) = 2 * c2 * v[kBeta] * st;
  out(3, kDelta) = 2 * c4 * v[kDelta] * cp;
  out(4, kPhi) = -2 * c4 * (v[kPhi] + v[kDelta]) * cp;
  out(4, kDelta) = -2 * c4 * v[kPhi] * cp;
  out(5, kEpsilon) = -2 * c6 * v[kEpsilon] * co;
  out(6, kOmega) = 2 * c6 * (v[kOmega] + v[kEpsilon]) * co;
  out(6, kEpsilon) = 2 * c6 * v[kOmega] * co;
}

// The loops' terms, with a the angle of a link, w its vector, a' = sum of the rates of its angles:
//   g = sum w - fixed,  G = dw/da per angle,  (dG/dt) v = -sum w a'^2.

void AndrewsSqueezer::constraint(const Vector& q, Vector& g) const {
  const auto all = loops(p_);
  for (int l = 0; l < 3; ++l) {
    Eigen::Vector2d sum(-all[l].x, -all[l].y);
    for (const LoopTerm& term : all[l].terms) sum += link(term, angle_of(term, q));
    g.segment<2>(2 * l) = sum;
  }
}

void AndrewsSqueezer::constraint_jacobian(const Vector& q, Matrix& G) const {
  G.setZero();
  const auto all = loops(p_);
  for (int l = 0; l < 3; ++l)
    for (const LoopTerm& term : all[l].terms) {
      const Eigen::Vector2d dw = turn(link(term, angle_of(term, q)));
      for (const int k : term.angles) G.block<2, 1>(2 * l, k) += dw;
    }
}

void AndrewsSqueezer::constraint_bias(const Vector& q, const Vector& v, Vector& b) const {
  const auto all = loops(p_);
  for (int l = 0; l < 3; ++l) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (const LoopTerm& term : all[l].terms) {
      const double rate = angle_of(term, v);
      sum -= link(term, angle_of(term, q)) * (rate * rate);
    }
    b.segment<2>(2 * l) = sum;
  }
}

void AndrewsSqueezer::constraint_jacobian_dq(const Vector& q, const Vector& w, Matrix& out) const {
  // G w = sum dw/da (c . w): d/dq_k = -sum w (c . w) for each angle k of the link.
  out.setZero();
  const auto all = loops(p_);
  for (int l = 0; l < 3; ++l)
    for (const LoopTerm& term : all[l].terms) {
      const Eigen::Vector2d d2 = -link(term, angle_of(term, q)) * angle_of(term, w);
      for (const int k : term.angles) out.block<2, 1>(2 * l, k) += d2;
    }
}

void AndrewsSqueezer::constraint_transpose_dq(const Vector& q, const Vector& lambda, Matrix& out) const {
  // (G^T lambda)_j = sum over links with angle j of dw/da . lambda_loop.
  out.setZero();
  const auto all = loops(p_);
  for (int l = 0; l < 3; ++l)
    for (const LoopTerm& term : all[l].terms) {
      const double d2 = -link(term, angle_of(term, q)).dot(lambda.segment<2>(2 * l));
      for (const int j : term.angles)
        for (const int k : term.angles) out(j, k) += d2;
    }
}

void AndrewsSqueezer::constraint_bias_dq(const Vector& q, const Vector& v, Matrix& out) const {
  out.setZero();
  const auto all = loops(p_);
  for (int l = 0; l < 3; ++l)
    for (const LoopTerm& term : all[l].terms) {
      const double rate = angle_of(term, v);
      const Eigen::Vector2d d = -turn(link(term, angle_of(term, q))) * (rate * rate);
      for (const int k : term.angles) out.block<2, 1>(2 * l, k) += d;
    }
}

double AndrewsSqueezer::energy(const Vector& q, const Vector& v) const {
  Matrix M(7, 7);
  mass_matrix(q, M);
  const double stretch = spring(p_, q[kGamma]).length - p_.l0;
  return 0.5 * v.dot(M * v) + 0.5 * p_.c0 * stretch * stretch - p_.mom * q[kBeta];
}

MechanicalSystem::State AndrewsSqueezer::initial_state() const {
  State s{Vector(7), Vector::Zero(7)};
  s.q << -0.0617138900142764496358948458001, 0.0, 0.455279819163070380255912382449, 0.222668390165885884674473185609,
      0.487364979543842550225598953530, -0.222668390165885884674473185609, 1.23054744454982119249735015568;
  return s;
}

Eigen::VectorXd andrews_initial_acceleration() {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(7);
  a[0] = 14222.4439199541138705911625887;
  a[1] = -10666.8329399655854029433719415;
  return a;
}

Eigen::VectorXd andrews_initial_multipliers() {
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(6);
  lambda[0] = 98.5668703962410896057654982170;
  lambda[1] = -6.12268834425566265503114393122;
  return lambda;
}

const std::array<double, 27>& andrews_reference_solution() {
  static const std::array<double, 27> y = {
      0.1581077119629904e+2,  -0.1575637105984298e+2, 0.4082224013073101e-1,  -0.5347301163226948e+0,
      0.5244099658805304e+0,  0.5347301163226948e+0,  0.1048080741042263e+1,  0.1139920302151208e+4,
      -0.1424379294994111e+4, 0.1103291221937134e+2,  0.1929337464421385e+2,  0.5735699284790808e+0,
      -0.1929337464421385e+2, 0.3231791658026955e+0,  -0.2463176316945196e+5, 0.5185037701610329e+5,
      0.3241025686413781e+6,  0.5667493645176213e+6,  0.1674362929479361e+5,  -0.5667493645176222e+6,
      0.9826520791458422e+4,  0.1991753333731910e+3,  -0.2975531228015052e+2, 0.2306654119098399e+2,
      0.3145271365475927e+2,  0.2264249232082739e+2,  0.1161740700019673e+2};
  return y;
}

}  // namespace deltasim
