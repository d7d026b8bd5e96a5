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
//   mass and state count, never NaN; or KL on the common support with the mass outside it
//   reported (UnseenStates::common_support, the study default for discrete quantities); or a
//   stated pseudo-count alpha (additive smoothing of q: q_s = (m_s + alpha) / (M + alpha K),
//   K = states in the union of supports or |Omega|).
//
//   NSB (Nemenman, Shafee & Bialek 2002, "Entropy and inference, revisited", NIPS 14; numerics
//   as in Archer, Park & Pillow 2014, Entropy 16, sec. 4.2): the posterior mean of H under the
//   mixture of symmetric Dirichlet(a) priors over K states whose mixing density makes the prior
//   mean entropy xi(a) uniform on [0, ln K]:
//     xi(a)   = psi(K a + 1) - psi(a + 1),  dxi/da = K psi1(K a + 1) - psi1(a + 1)  (> 0, K > 1)
//     p(n|a)  = Gamma(A)/Gamma(N + A) prod_s Gamma(n_s + a)/Gamma(a),   A = K a
//     E[H|n,a] = psi(N + A + 1) - sum_s (n_s + a)/(N + A) psi(n_s + a + 1)   (Wolpert & Wolf 1995)
//     H_NSB = int E[H|n,a] p(n|a) dxi/da da / int p(n|a) dxi/da da,
//   and the posterior sd from E[H^2|n,a] (Wolpert & Wolf 1995; Archer et al. 2014 eq. 22-23).
//   Integrated over t = ln a in logs (log-evidence via stable lgamma differences, shifted by its
//   maximum), states grouped by their count (the K - K_obs empty states are one group), so the
//   cost is O(distinct counts) per node.  K is the alphabet size and must be given: the caller
//   states it (entropy-estimate: |Omega| of the box when every state is inside it, else the
//   product of the observed ranges max - min + 1 per axis, see nsb_alphabet()).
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

// NSB posterior over H for an alphabet of K states (K >= number of occupied states; any real
// K >= 1, e.g. |Omega| of a joint box).  K = 1 -> H = 0 exactly (one state).  Throws on an empty
// histogram, K < occupied states, or non-finite K.  Never NaN.
struct NsbResult {
  double value = 0;   // posterior mean of H (nats)
  double sd = 0;      // posterior standard deviation of H
  double K = 0;       // alphabet size used
  double a_map = 0;   // Dirichlet concentration per state at the posterior mode (in ln a)
  std::size_t nodes = 0;  // quadrature nodes used
};
NsbResult nsb_entropy(const Histogram& h, double K);

// Alphabet size for NSB: |Omega| if omega is a finite integer box holding every state of h
// (source "Omega"), else prod_j (max_j - min_j + 1) over the observed states ("observed range").
struct Alphabet {
  double K = 0;
  std::string source;
};
Alphabet nsb_alphabet(const Histogram& h, const Box* omega = nullptr);

// Prior mean entropy xi(a) = psi(K a + 1) - psi(a + 1) of the symmetric Dirichlet(a) on K
// states, and trigamma psi1(x) (x > 0); exposed for the tests.
double nsb_xi(double a, double K);
double trigamma(double x);

// ln |Omega| for an integer box: sum_j ln(hi_j - lo_j + 1).  Throws if not finite.
double log_lattice_size(const Box& box);
// States of h outside the integer box (reported: with any, KL(p||q^u) = +inf).
double mass_outside(const Histogram& h, const Box& box);

struct KLResult {
  double kl = 0;               // KL(p||q) (plug-in, common support, or with pseudo-count), +inf if unsupported
  double kl_bias_corrected = 0;  // minus first-order bias (K_p-1)/(2N) + sum p(1-q)/(2Mq)
  bool finite = true;
  double p_mass_unsupported = 0;     // p mass on states with q = 0 (before pseudo-count)
  std::size_t states_unsupported = 0;
  double pseudo_count = 0;
  // common support only: Good-Turing missing mass of q, (f1_q + 1)/(M + 1), and whether the p
  // mass outside q's support exceeds what sampling q explains (Poisson tail < 0.001)
  double q_missing_mass = 0;
  bool excess_unsupported = false;
  std::string note;
};

// What to do with p states that q never saw (pseudo-count 0).
//   infinite: KL = +inf, finite = false (the plug-in answer).
//   common_support: KL of p conditioned on the support of q against q itself,
//     S = {s: n_s > 0, m_s > 0},  KL_S = sum_S p~_s ln(p~_s / q_s),  p~_s = n_s / N_S (N_S = p's
//     count on S), q_s = m_s / M (not renormalised: q's mass off S counts against p, as in KL),
//     bias-corrected by (K_S - 1)/(2 N_S) + sum_S p~ (1 - q)/(2 M q); the p mass outside S is
//     reported (p_mass_unsupported).  KL_S >= -ln Q(S) >= 0 (Gibbs), KL_S = 0 iff p~ = q, and
//     KL_S = KL(p||q) when p has no unseen state: the divergence on the states q saw.  Under p = q the
//     p mass outside supp q is sampling: its expectation is q's missing mass, estimated by Good-
//     Turing (f1_q/M, Good 1953; here (f1 + 1)/(M + 1) so that it is never 0); if the count of p
//     rows outside S is improbable under Poisson(N x that mass) (upper tail < 0.001) the result
//     sets excess_unsupported (a real divergence KL_S cannot see) and the note says so.
enum class UnseenStates { infinite, common_support };

// alpha > 0: additive smoothing of q over K states; box (optional) fixes K = |Omega|.
KLResult discrete_kl(const Histogram& p, const Histogram& q, double pseudo_count = 0,
                     const Box* omega = nullptr, UnseenStates unseen = UnseenStates::infinite);

}  // namespace gran::entropy
