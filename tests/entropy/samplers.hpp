// Seeded samplers with known differential entropies (nats), for the entropy tests.
#pragma once
#include "entropy/common.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>

namespace gran::entropy::test {

inline Samples normal(std::size_t n, std::size_t d, std::uint64_t seed, double sd = 1) {
  Rng r(seed);
  Samples X{Eigen::Index(n), Eigen::Index(d)};
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (Eigen::Index j = 0; j < X.cols(); ++j) X(i, j) = sd * r.normal();
  return X;
}
inline Samples uniform(std::size_t n, std::size_t d, std::uint64_t seed, double lo = 0, double hi = 1) {
  Rng r(seed);
  Samples X{Eigen::Index(n), Eigen::Index(d)};
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (Eigen::Index j = 0; j < X.cols(); ++j) X(i, j) = lo + (hi - lo) * r.uniform();
  return X;
}
inline Samples exponential(std::size_t n, std::uint64_t seed, double rate = 1) {
  Rng r(seed);
  Samples X{Eigen::Index(n), Eigen::Index(1)};
  for (Eigen::Index i = 0; i < X.rows(); ++i) X(i, 0) = -std::log(1 - r.uniform()) / rate;
  return X;
}
inline Samples cauchy(std::size_t n, std::uint64_t seed) {
  Rng r(seed);
  Samples X{Eigen::Index(n), Eigen::Index(1)};
  for (Eigen::Index i = 0; i < X.rows(); ++i) X(i, 0) = std::tan(M_PI * (r.uniform() - 0.5));
  return X;
}
// Multivariate Student t with nu (integer) degrees of freedom: Z / sqrt(W / nu), W ~ chi^2_nu.
inline Samples student_t(std::size_t n, std::size_t d, int nu, std::uint64_t seed) {
  Rng r(seed);
  Samples X{Eigen::Index(n), Eigen::Index(d)};
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    for (Eigen::Index j = 0; j < X.cols(); ++j) X(i, j) = r.normal();
    double w = 0;
    for (int k = 0; k < nu; ++k) { const double z = r.normal(); w += z * z; }
    X.row(i) /= std::sqrt(w / nu);
  }
  return X;
}
// N(mu, S) via Cholesky.
inline Samples correlated(std::size_t n, const Eigen::MatrixXd& S, std::uint64_t seed,
                          const Eigen::VectorXd* mu = nullptr) {
  Eigen::MatrixXd L = S.llt().matrixL();
  Samples Z = normal(n, std::size_t(S.rows()), seed);
  Samples X = Z * L.transpose();
  if (mu) X.rowwise() += mu->transpose();
  return X;
}
inline double h_normal(const Eigen::MatrixXd& S) {
  const double d = double(S.rows());
  return 0.5 * d * std::log(2 * M_PI * M_E) + 0.5 * std::log(S.determinant());
}
inline double kl_normal(const Eigen::VectorXd& m0, const Eigen::MatrixXd& S0, const Eigen::VectorXd& m1,
                        const Eigen::MatrixXd& S1) {
  const Eigen::MatrixXd S1i = S1.inverse();
  const Eigen::VectorXd dm = m1 - m0;
  return 0.5 * ((S1i * S0).trace() + dm.dot(S1i * dm) - double(S0.rows()) +
                std::log(S1.determinant() / S0.determinant()));
}
inline Eigen::MatrixXd equicorrelated(int d, double rho) {
  Eigen::MatrixXd S = Eigen::MatrixXd::Constant(d, d, rho);
  S.diagonal().setOnes();
  return S;
}

}  // namespace gran::entropy::test
