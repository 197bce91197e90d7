// Stiff solver: the 4th-order Rosenbrock method of Boost.Odeint
// (rosenbrock4 with its error controller and dense output, Shampine's
// coefficients `default_rosenbrock_coefficients`), on Eigen vectors.
//
// Why not odeint's rosenbrock4 itself: it is hard-wired to uBLAS, whose
// storage in Boost 1.74 calls std::allocator<T>::construct, removed in C++20,
// so it does not compile in this project. SUNDIALS CVODE (libsundials-dev)
// pulls in 140 Debian packages (PETSc, hypre, MPI). The step, controller and
// interpolation below follow odeint's code line by line, with Eigen's LU
// (dense) or, for a banded closed loop, LAPACK's banded LU (src/sim/banded_lu.cpp):
// a step of an N-car platoon then costs O(N) instead of O(N^3)
// (docs/performance.md).
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <boost/numeric/odeint/stepper/rosenbrock4.hpp>
#include <boost/numeric/odeint/util/odeint_error.hpp>

namespace smc::sim {

/// The linear algebra of a Rosenbrock step: the Jacobian's type and the
/// factorisation of M = I/(gamma dt) - J.
struct DenseLinearAlgebra {
  using Jacobian = Eigen::MatrixXd;
  struct Factor {
    Eigen::PartialPivLU<Eigen::MatrixXd> lu;
    void compute(const Jacobian& J, double a) { lu.compute(Eigen::MatrixXd::Identity(J.rows(), J.cols()) * a - J); }
    Eigen::VectorXd solve(const Eigen::VectorXd& b) const { return lu.solve(b); }
  };
};
/// A banded closed loop in the autonomous form (x, tau): J = [[J_x, df/dt],
/// [0, 0]] with J_x banded (lower bandwidth ml, upper mu; band[r * w + c - r + ml],
/// w = ml + mu + 1). M = a I - J is block triangular: a g_tau = b_tau, then
/// (a I - J_x) g = b + df/dt g_tau, factorised by LAPACK's banded LU with
/// partial pivoting (dgbtrf/dgbtrs): O(n ml (ml + mu)) a step, no fill
/// outside the band (Eigen's SparseLU filled it: the dense time column).
struct BandedJacobian {
  std::size_t n = 0, ml = 0, mu = 0;
  std::vector<double> band, dfdt;  // J_x in band storage; d f/dt (the time column)
  Eigen::Index rows() const { return static_cast<Eigen::Index>(n) + 1; }
};
struct BandedLinearAlgebra {
  using Jacobian = BandedJacobian;
  struct Factor {
    std::vector<double> ab;  // LAPACK band storage of a I - J_x, ldab = 2 ml + mu + 1
    std::vector<int> ipiv;
    const BandedJacobian* J = nullptr;
    double a = 1.0;
    bool singular = false;  // dgbtrf found a zero pivot: solve() gives NaN, the step is rejected
    void compute(const BandedJacobian& Jx, double a_);
    Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  };
};

template <class Algebra>
class Rosenbrock4 {
 public:
  using Vec = Eigen::VectorXd;
  using Mat = typename Algebra::Jacobian;

  /// J: the Jacobian's storage (its bandwidths, for the banded algebra),
  /// filled by the system at every step.
  Rosenbrock4(double atol, double rtol, Mat J = Mat()) : atol_(atol), rtol_(rtol), J_(std::move(J)) {}

  void initialize(const Vec& x, double t, double dt) {
    x_ = x;
    t_ = t;
    dt_ = dt;
    first_ = true;
    last_rejected_ = false;
  }
  double current_time() const { return t_; }
  double current_time_step() const { return dt_; }
  const Vec& current_state() const { return x_; }

  /// One accepted step; returns (t_old, t_new).
  template <class System>
  std::pair<double, double> do_step(System sys) {
    for (int tries = 0; tries < 500; ++tries) {
      if (try_step(sys)) return {t_old_, t_};
    }
    throw boost::numeric::odeint::step_adjustment_error("rosenbrock4: step size adjustment failed");  // odeint's own type: a solver failure, not the plant's error
  }

  /// Dense output on [t_old, t_new] (odeint's rosenbrock4::calc_state).
  void calc_state(double t, Vec& x) const {
    const double dt = t_ - t_old_;
    const double s = dt != 0.0 ? (t - t_old_) / dt : 1.0, s1 = 1.0 - s;
    x = x_old_ * s1 + s * (x_ + s1 * (cont3_ + s * cont4_));
  }

 private:
  template <class System>
  void step(System& sys, const Vec& x, double t, double dt, Vec& xout, Vec& xerr) {
    const auto& c = coef_;
    const Eigen::Index n = x.size();
    Vec dxdt(n), dfdt(n), xtmp(n), fnew(n);
    if constexpr (std::is_same_v<Mat, Eigen::MatrixXd>)
      if (J_.rows() != n) J_.resize(n, n);
    sys.first(x, dxdt, t);
    sys.second(x, J_, t, dfdt);
    auto& lu = factor_;
    lu.compute(J_, 1.0 / (c.gamma * dt));
    g1_ = lu.solve(Vec(dxdt + dt * c.d1 * dfdt));
    xtmp = x + c.a21 * g1_;
    sys.first(xtmp, fnew, t + c.c2 * dt);
    g2_ = lu.solve(Vec(fnew + dt * c.d2 * dfdt + c.c21 * g1_ / dt));
    xtmp = x + c.a31 * g1_ + c.a32 * g2_;
    sys.first(xtmp, fnew, t + c.c3 * dt);
    g3_ = lu.solve(Vec(fnew + dt * c.d3 * dfdt + (c.c31 * g1_ + c.c32 * g2_) / dt));
    xtmp = x + c.a41 * g1_ + c.a42 * g2_ + c.a43 * g3_;
    sys.first(xtmp, fnew, t + c.c4 * dt);
    g4_ = lu.solve(Vec(fnew + dt * c.d4 * dfdt + (c.c41 * g1_ + c.c42 * g2_ + c.c43 * g3_) / dt));
    xtmp = x + c.a51 * g1_ + c.a52 * g2_ + c.a53 * g3_ + c.a54 * g4_;
    sys.first(xtmp, fnew, t + dt);
    g5_ = lu.solve(Vec(fnew + (c.c51 * g1_ + c.c52 * g2_ + c.c53 * g3_ + c.c54 * g4_) / dt));
    xtmp += g5_;
    sys.first(xtmp, fnew, t + dt);
    xerr = lu.solve(Vec(fnew + (c.c61 * g1_ + c.c62 * g2_ + c.c63 * g3_ + c.c64 * g4_ + c.c65 * g5_) / dt));
    xout = xtmp + xerr;
  }

  template <class System>
  bool try_step(System& sys) {
    constexpr double safe = 0.9, fac1 = 5.0, fac2 = 1.0 / 6.0;
    Vec xout, xerr;
    step(sys, x_, t_, dt_, xout, xerr);
    double err = 0.0;
    for (Eigen::Index i = 0; i < x_.size(); ++i) {
      const double sk = atol_ + rtol_ * std::max(std::abs(x_(i)), std::abs(xout(i)));
      err += xerr(i) * xerr(i) / (sk * sk);
    }
    err = std::sqrt(err / static_cast<double>(x_.size()));
    double fac = std::max(fac2, std::min(fac1, std::pow(err, 0.25) / safe));
    double dt_new = dt_ / fac;
    if (err <= 1.0) {
      if (first_) {
        first_ = false;
      } else {
        double fac_pred = (dt_old_ / dt_) * std::pow(err * err / err_old_, 0.25) / safe;
        fac_pred = std::max(fac2, std::min(fac1, fac_pred));
        fac = std::max(fac, fac_pred);
        dt_new = dt_ / fac;
      }
      dt_old_ = dt_;
      err_old_ = std::max(0.01, err);
      if (last_rejected_) dt_new = std::min(dt_new, dt_);
      // accept: keep what the dense output needs
      const auto& c = coef_;
      cont3_ = c.d21 * g1_ + c.d22 * g2_ + c.d23 * g3_ + c.d24 * g4_ + c.d25 * g5_;
      cont4_ = c.d31 * g1_ + c.d32 * g2_ + c.d33 * g3_ + c.d34 * g4_ + c.d35 * g5_;
      x_old_ = x_;
      t_old_ = t_;
      x_ = xout;
      t_ += dt_;
      dt_ = dt_new;
      last_rejected_ = false;
      return true;
    }
    if (!std::isfinite(err)) dt_new = dt_ * fac2;
    dt_ = dt_new;
    last_rejected_ = true;
    return false;
  }

  boost::numeric::odeint::default_rosenbrock_coefficients<double> coef_{};
  double atol_, rtol_;
  Mat J_;
  typename Algebra::Factor factor_;
  Vec x_, x_old_, g1_, g2_, g3_, g4_, g5_, cont3_, cont4_;
  double t_ = 0.0, t_old_ = 0.0, dt_ = 0.0, dt_old_ = 0.0, err_old_ = 0.0;
  bool first_ = true, last_rejected_ = false;
};

using Rosenbrock4Dense = Rosenbrock4<DenseLinearAlgebra>;
using Rosenbrock4Banded = Rosenbrock4<BandedLinearAlgebra>;

}  // namespace smc::sim
