// plugin: the discrete family (discrete.hpp): reported H Chao-Shen, NSB in the note; H^cs by the
// bias-corrected plug-in KL, or the delete-a-specimen jackknife when specimens are labelled.
#include "entropy/discrete.hpp"
#include "entropy/family.hpp"

#include <algorithm>
#include <functional>
#include <sstream>

namespace gran::entropy {
namespace {

Samples without(const Samples& S, const std::vector<std::uint32_t>& lab, std::uint32_t g) {
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < S.rows(); ++i)
    if (lab[std::size_t(i)] != g) keep.push_back(i);
  Samples R(Eigen::Index(keep.size()), S.cols());
  for (std::size_t r = 0; r < keep.size(); ++r) R.row(Eigen::Index(r)) = S.row(keep[r]);
  return R;
}

// Delete-a-specimen jackknife of a plug-in KL (Quenouille 1956; Efron & Stein 1981): with G
// independent specimens the plug-in's bias is a/G whatever the dependence of the rows inside a
// specimen, so KL_J = G KL - (G - 1) mean_g KL_{-g} (specimen g left out of p and q) removes it.
// The first-order formula (K-1)/(2N) + sum p(1-q)/(2Mq) assumes independent rows: on the study's
// contact journal (rows of one face share its valence) it left H^cs ~ -0.03 in the null test.
double jackknife_kl(const Samples& P, const Samples& Q, const std::vector<std::uint32_t>& gp,
                    const std::vector<std::uint32_t>& gq, const std::function<double(const Samples&, const Samples&)>& kl) {
  std::vector<std::uint32_t> labels(gp);
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  const double G = double(labels.size()), full = kl(P, Q);
  double loo = 0;
  for (std::uint32_t g : labels) loo += kl(without(P, gp, g), without(Q, gq, g));
  return G * full - (G - 1) * loo / G;
}

void estimate(const FamilyInput& in, EstimateRecord& r, FamilyRun& f) {
  const Samples& X = in.X;
  const Samples* Y = in.Y;
  const Box& box = in.box;
  const EstimateSpec& spec = in.spec;
  const Clusters* clusters = in.clusters;
  const Histogram hx = count_states(X);
  const auto de = discrete_entropy(hx);
  std::ostringstream note;
  note << "plugin " << de.plugin << ", miller-madow " << de.miller_madow << ", chao-shen " << de.chao_shen
       << ", K " << de.k_observed << ", coverage " << de.coverage;
  // NSB alongside (reported H stays Chao-Shen): alphabet = |Omega| if every state is in the
  // integer box, else the product of the observed ranges (discrete.hpp, nsb_alphabet)
  try {
    const Alphabet al = nsb_alphabet(hx, f.omega_ok ? &box : nullptr);
    const NsbResult nb = nsb_entropy(hx, al.K);
    note << "; nsb " << nb.value << " (posterior sd " << nb.sd << ", alphabet " << al.K << " from " << al.source << ")";
  } catch (const EntropyError& e) {
    note << "; nsb not computed: " << e.what();
  }
  r.note = note.str();
  r.variant = "chao-shen";
  if (f.omega_ok) {
    try { f.log_omega = log_lattice_size(box); } catch (const EntropyError& e) { f.omega_ok = false; f.omega_flag = e.what(); }
  }
  f.h = [](const Samples& S) { return discrete_entropy(count_states(S)).chao_shen; };
  const double pc = spec.pseudo_count;
  // unseen states (pseudo-count 0): KL on the common support, the mass outside reported
  // (discrete.hpp, UnseenStates; ESTIMATORS.md "Discrete H^cs with unseen states")
  const UnseenStates unseen = UnseenStates::common_support;
  f.kl = [pc, unseen](const Samples& P, const Samples& Q) {
    const KLResult k = discrete_kl(count_states(P), count_states(Q), pc, nullptr, unseen);
    return k.finite ? k.kl_bias_corrected : std::numeric_limits<double>::infinity();
  };
  f.resampling = Resampling::bootstrap;
  r.H = finite_value(de.chao_shen);
  if (!Y) return;
  const KLResult k = discrete_kl(count_states(X), count_states(*Y), spec.pseudo_count, nullptr, unseen);
  if (k.finite) r.Hcs = finite_value(-k.kl_bias_corrected);
  else { r.Hcs.v = -std::numeric_limits<double>::infinity(); r.Hcs.flag = k.note; }
  if (!k.note.empty() && k.finite) r.note += "; " + k.note;
  if (spec.pseudo_count == 0) r.cs_unsupported_mass = k.p_mass_unsupported;
  if (k.excess_unsupported) r.Hcs.flag = k.note;
  const bool jack = spec.kl_specimen_jackknife && clusters && clusters->x.size() == std::size_t(X.rows()) &&
                    clusters->y.size() == std::size_t(Y->rows()) && several(clusters->x);
  if (!jack || !k.finite) return;
  // bias by the delete-a-specimen jackknife (rows of a specimen are dependent)
  auto plain = [pc, unseen](const Samples& P, const Samples& Q) {
    const KLResult a = discrete_kl(count_states(P), count_states(Q), pc, nullptr, unseen);
    return a.finite ? a.kl : std::numeric_limits<double>::infinity();
  };
  const double kj = jackknife_kl(X, *Y, clusters->x, clusters->y, plain);
  std::ostringstream nj;
  nj << "; H^cs bias by the delete-a-specimen jackknife (first-order formula: " << -k.kl_bias_corrected << ")";
  r.note += nj.str();
  r.variant += ", H^cs specimen jackknife";
  // the Good-Turing/Poisson check assumes independent rows: rare states of a specimen
  // come in clumps (a face's valence in each of its links), so on the study's null test
  // it fired at 4 of 6 snapshots; with specimens the unseen mass is reported, not flagged
  r.Hcs = finite_value(-kj);
  if (k.excess_unsupported) r.note += " (Good-Turing check not applied: rows of a specimen are dependent)";
  f.h = [](const Samples& L) { std::vector<std::uint32_t> g; return discrete_entropy(count_states(split_labels(L, g))).chao_shen; };
  f.kl = [plain](const Samples& LP, const Samples& LQ) {
    std::vector<std::uint32_t> gp, gq;
    const Samples P = split_labels(LP, gp), Q = split_labels(LQ, gq);
    return several(gp) ? jackknife_kl(P, Q, gp, gq, plain) : plain(P, Q);
  };
  f.ci_x = labelled(X, clusters->x);
  f.ci_y = labelled(*Y, clusters->y);
  f.ci_labelled = true;
}

}  // namespace

Family plugin_family() {
  Family f;
  f.name = "plugin";
  f.data = Family::Data::discrete;
  f.estimate = estimate;
  return f;
}

}  // namespace gran::entropy
