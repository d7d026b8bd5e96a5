// Discrete (plug-in) entropy and KL for integer data: coordination, valence, journal pairs.
//
// Inputs: an N x d matrix of integer values (each row one state, d > 1 = a joint), or counts.
// Outputs (nats):
//   plug-in      H = -sum_s p_s ln p_s, p_s = n_s / N                      (maximum likelihood)
//   Miller-Madow H_MM = H + (K - 1)/(2N), K = occupied states          (Miller 1955)
//   Chao-Shen    H_CS = -sum_s C p_s ln(C p_s) / (1 - (1 - C p_s)^N),
//                C = 1 - f1/N (Good-Turing coverage, f1 = singletons; f1 = N -> N-1)
//                                                                     (Chao & Shen 2003, eq. 9)
//   H^u = H - ln|Omega|, |Omega| = number of lattice states in the box (study.md s.5; worked
//   check: 1..10, all 7s -> -ln 10 = -2.303; half 6s half 8s -> ln 2 - ln 10 = -1.609).
//   KL(p||q) = sum_s p_s ln(p_s / q_s); H^cs = -KL(p||q^cs).  If p has mass on a state where
//   q^cs has none, KL = +infinity: returned as kl = +inf with finite = false and the unsupported
//   mass and state count, never NaN; optionally a stated pseudo-count alpha (additive smoothing
//   of q: q_s = (m_s + alpha) / (M + alpha K), K = states in the union of supports or |Omega|).
#pragma once
#include "entropy/common.hpp"

#include <map>

namespace gran::entropy {

using State = std::vector<long long>;

struct Histogram {
  std::map<State, double> counts;  // ordered: deterministic iteration
  double n = 0;                    // total count
  std::size_t dim = 0;
};

// Throws EntropyError on non-finite or non-integer values, or an empty sample.
Histogram count_states(const Samples& X);

struct DiscreteEntropy {
  double plugin = 0, miller_madow = 0, chao_shen = 0;
  double n = 0;
  std::size_t k_observed = 0, singletons = 0;
  double coverage = 1;  // Good-Turing estimate of the sample coverage C
};
DiscreteEntropy discrete_entropy(const Histogram& h);

// ln |Omega| for an integer box: sum_j ln(hi_j - lo_j + 1).  Throws if not finite.
double log_lattice_size(const Box& box);
// States of h outside the integer box (reported: with any, KL(p||q^u) = +inf).
double mass_outside(const Histogram& h, const Box& box);

struct KLResult {
  double kl = 0;               // KL(p||q) (plug-in, or with pseudo-count), +inf if unsupported
  double kl_bias_corrected = 0;  // minus first-order bias (K_p-1)/(2N) + sum p(1-q)/(2Mq)
  bool finite = true;
  double p_mass_unsupported = 0;     // p mass on states with q = 0 (before pseudo-count)
  std::size_t states_unsupported = 0;
  double pseudo_count = 0;
  std::string note;
};
// alpha > 0: additive smoothing of q over K states; box (optional) fixes K = |Omega|.
KLResult discrete_kl(const Histogram& p, const Histogram& q, double pseudo_count = 0,
                     const Box* omega = nullptr);

}  // namespace gran::entropy
