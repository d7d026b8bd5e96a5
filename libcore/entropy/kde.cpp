// The public KDE API (kde.hpp): preparation, the bandwidth choice, entropy and KL. The jobs
// behind it live in kde/ (kde/internal.hpp lists them).
#include "entropy/kde.hpp"

#include "entropy/kde/internal.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstring>
#include <functional>
#include <map>
#include <numeric>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <memory>

namespace gran::entropy {
namespace {
using namespace kde_impl;

struct Prepared {
  Whitening w;
  Samples Z;
  std::vector<ZAxis> ax;
};

Prepared prepare(const Samples& X, const Box& box, const char* who, bool rows_distinct) {
  if (box.dim() != std::size_t(X.cols())) throw EntropyError(std::string(who) + ": box and sample dimensions differ");
  check_finite(X, who, 3);
  refuse_integer(X, who);
  refuse_degenerate(X, who, rows_distinct);
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (std::size_t j = 0; j < box.dim(); ++j) {
      const Axis& a = box.axes[j];
      if (a.kind == Axis::Kind::bounded && (X(i, Eigen::Index(j)) < a.lo || X(i, Eigen::Index(j)) > a.hi)) {
        std::ostringstream m;
        m << who << ": value " << X(i, Eigen::Index(j)) << " (row " << i << ", column " << j
          << ") lies outside the bounded support [" << a.lo << ", " << a.hi << "]";
        throw EntropyError(m.str());
      }
      if (a.kind == Axis::Kind::periodic && !(std::isfinite(a.length()) && a.length() > 0))
        throw EntropyError(std::string(who) + ": periodic axis needs a finite period");
    }
  Prepared p;
  p.w = whitening(X, !box.any_constrained(), who);
  p.Z = p.w.apply(X);
  for (std::size_t j = 0; j < box.dim(); ++j) {
    const double s = p.w.L(Eigen::Index(j), Eigen::Index(j)), m = p.w.mean(Eigen::Index(j));
    ZAxis z;
    z.kind = box.axes[j].kind;
    z.lo = (box.axes[j].lo - m) / s;
    z.hi = (box.axes[j].hi - m) / s;
    p.ax.push_back(z);
  }
  return p;
}

double select_h(const Samples& X, const Prepared& p, const KdeOptions& opt, std::string& selector) {
  if (opt.h_whitened > 0) { selector = "given"; return opt.h_whitened; }
  double h;
  const bool plain1d = X.cols() == 1 && p.ax[0].kind == Axis::Kind::open;
  if (plain1d) {
    h = dpik(X.col(0)) / p.w.L(0, 0);
    selector = "dpik (KernSmooth/ks::hpi two-stage plug-in)";
  } else {
    const bool mirrored = std::any_of(p.ax.begin(), p.ax.end(), [](const ZAxis& a) { return a.kind == Axis::Kind::bounded; });
    if (X.cols() == 1 && mirrored) {
      // 1-D bounded: dpik on the mirrored sample, the reflected density's bandwidth at 2n... n
      const Samples A = with_mirrors(p.Z, p.ax);
      h = dpik(A.col(0));
      h *= std::pow(double(A.rows()) / double(p.Z.rows()), 0.2);  // dpik used n_aug: rescale to n
      selector = "dpik on the sample mirrored at the bounds";
    } else {
      const Samples A = mirrored ? with_mirrors(p.Z, p.ax) : p.Z;
      bool fb = false, bin = false;
      h = sphered_plugin(A, p.ax, opt.functionals, fb, bin);
      const int d = int(X.cols());
      h *= std::pow(double(A.rows()) / double(p.Z.rows()), 1.0 / (d + 4));
      selector = std::string(fb ? "normal-scale rule (plug-in functional had the wrong sign)" : "sphered two-stage plug-in") +
                 ", H = h^2 " + (p.w.full ? "S" : "diag(S)") + (mirrored ? " (mirrored sample)" : "") +
                 (fb ? "" : bin ? ", binned functionals" : ", exact functionals");
    }
  }
  return h * opt.bandwidth_scale;
}

// Bandwidth matrix in data units: given (H, or h in the sample's whitened units: H = h^2 L L^T),
// the unconstrained plug-in Hpi (on request: d >= 2, all axes open), else the scalar selectors above
// (H = h^2 S, or h^2 diag(S) with bounded/periodic axes, where the kernel must stay axis-aligned).
Eigen::MatrixXd bandwidth(const Samples& X, const Prepared& p, const KdeOptions& opt, const Eigen::MatrixXd& given,
                          double h_given, std::string& selector) {
  const Eigen::MatrixXd LLt = p.w.L * p.w.L.transpose();
  if (given.size()) {
    if (given.rows() != X.cols() || given.cols() != X.cols()) throw EntropyError("KDE: given H has the wrong size");
    selector = "given H";
    return given;
  }
  if (h_given > 0) { selector = "given"; return h_given * h_given * LLt; }
  std::string pre;
  if (X.cols() >= 2 && p.w.full && opt.selector == KdeOptions::Selector::hpi) {
    const HpiResult hr = hpi_unconstrained(X, opt.functionals);
    if (hr.ok) {
      selector = std::string("unconstrained plug-in Hpi (") + (X.cols() == 2 ? "SAMSE" : "dscalar") + " pilot, " +
                 (hr.binned ? "binned" : "exact") + " functionals)";
      return hr.H * opt.bandwidth_scale * opt.bandwidth_scale;
    }
    pre = "Hpi: " + hr.why + " -> ";
  }
  KdeOptions o = opt;
  o.h_whitened = 0;
  const double h = select_h(X, p, o, selector);
  selector = pre + selector;
  return h * h * LLt;
}

// Coordinates in which the kernel N(0, H) is N(0, I): z = L^{-1} (x - mean), H = L L^T.
struct Frame {
  Samples Z;
  std::vector<ZAxis> ax;
  double log_det = 0;  // ln |det L| = 0.5 ln det H
};

Frame frame(const Samples& X, const Eigen::VectorXd& mean, const Eigen::MatrixXd& H, const Box& box) {
  Eigen::LLT<Eigen::MatrixXd> llt(H);
  if (llt.info() != Eigen::Success) throw EntropyError("KDE: bandwidth matrix not positive definite");
  const Eigen::MatrixXd L = llt.matrixL();
  Frame f;
  const Samples C = X.rowwise() - mean.transpose();
  f.Z = L.triangularView<Eigen::Lower>().solve(C.transpose()).transpose();
  for (Eigen::Index j = 0; j < L.rows(); ++j) f.log_det += std::log(L(j, j));
  for (std::size_t j = 0; j < box.dim(); ++j) {
    const Eigen::Index J = Eigen::Index(j);
    if (box.axes[j].kind != Axis::Kind::open)
      for (Eigen::Index k = 0; k < L.cols(); ++k)
        if (k != J && (L(J, k) != 0 || L(k, J) != 0))
          throw EntropyError("KDE: a bounded/periodic axis needs an axis-aligned (diagonal) bandwidth");
    ZAxis z;
    z.kind = box.axes[j].kind;
    z.lo = (box.axes[j].lo - mean(J)) / L(J, J);
    z.hi = (box.axes[j].hi - mean(J)) / L(J, J);
    f.ax.push_back(z);
  }
  return f;
}

// What q^cs's bandwidth selection depends on besides the sample and the box.
std::vector<double> q_options(const KdeOptions& o) {
  return {double(int(o.functionals)), double(int(o.selector)), o.bandwidth_scale};
}

// What p's leave-one-out term depends on besides the sample and the box: the evaluation and H.
std::vector<double> loo_key(const KdeOptions& o, const Eigen::MatrixXd& H) {
  std::vector<double> k{double(int(o.eval)), double(o.max_cells), double(H.rows())};
  k.insert(k.end(), H.data(), H.data() + H.size());
  return k;
}

}  // namespace

KdeResult kde_entropy(const Samples& X, const Box& box, const KdeOptions& opt) {
  const Prepared p = prepare(X, box, "KDE entropy", opt.rows_distinct);
  KdeResult r;
  r.n = std::size_t(X.rows());
  r.H = bandwidth(X, p, opt, opt.H, opt.h_whitened, r.selector);
  const Frame f = frame(X, p.w.mean, r.H, box);
  r.h = std::exp((f.log_det - p.w.log_det) / double(X.cols()));
  KdeEvalPath path;
  const double s = sum_log_loo(f.Z, f.ax, 1.0, opt, path, r.fallback_points, r.isolated_points);
  r.binned = path.binned;
  r.tail_points = path.tail;
  r.grid_cells = path.cells;
  r.value = -s / double(X.rows()) + f.log_det;
  if (opt.loo_cache)
    opt.loo_cache->put(X, box, loo_key(opt, r.H),
                       std::make_shared<const KdeLooTerm>(KdeLooTerm{s, path, r.fallback_points, r.isolated_points}));
  return r;
}

KdeResult kde_kl(const Samples& X, const Samples& Y, const Box& box, const KdeOptions& opt, KdeQCache* cache) {
  if (X.cols() != Y.cols()) throw EntropyError("KDE KL: p and q have different dimensions");
  const Prepared p = prepare(X, box, "KDE KL", opt.rows_distinct);
  const Prepared q = prepare(Y, box, "KDE KL reference q", opt.rows_distinct);
  KdeResult r;
  r.n = std::size_t(X.rows());
  r.H = bandwidth(X, p, opt, opt.H, opt.h_whitened, r.selector);
  // q's own bandwidth (its own shape and scale); the caller's cache remembers it for the same q
  if (opt.Hq.size() || opt.h_whitened_q > 0) {
    r.Hq = bandwidth(Y, q, opt, opt.Hq, opt.h_whitened_q, r.selector_q);
  } else if (const auto hit = cache ? cache->get(Y, box, q_options(opt)) : nullptr) {
    r.Hq = hit->H;
    r.selector_q = hit->selector;
  } else {
    r.Hq = bandwidth(Y, q, opt, Eigen::MatrixXd(), 0, r.selector_q);
    if (cache) cache->put(Y, box, q_options(opt), std::make_shared<const KdeQSelection>(KdeQSelection{r.Hq, r.selector_q}));
  }
  // ln p-hat_{-i}(x_i) in p's kernel frame, ln q-hat(x_i) in q's; the frames' Jacobians are added
  const Frame fp = frame(X, p.w.mean, r.H, box);
  const Frame fq = frame(Y, p.w.mean, r.Hq, box), fqx = frame(X, p.w.mean, r.Hq, box);
  r.h = std::exp((fp.log_det - p.w.log_det) / double(X.cols()));
  r.hq = std::exp((fq.log_det - q.w.log_det) / double(X.cols()));
  std::size_t fb = 0;
  double sp;
  KdeEvalPath path;
  if (const auto hit = opt.loo_cache ? opt.loo_cache->get(X, box, loo_key(opt, r.H)) : nullptr) {
    sp = hit->sum;  // kde_entropy's sum in the same frame (fp is frame(X, p's mean, H) there too)
    path = hit->path; fb = hit->fallback; r.isolated_points = hit->isolated;
  } else {
    sp = sum_log_loo(fp.Z, fp.ax, 1.0, opt, path, fb, r.isolated_points);
  }
  r.binned = path.binned;
  r.tail_points = path.tail;
  r.grid_cells = path.cells;
  // p rows that are q rows (exact copies)
  const std::vector<Eigen::Index> qself = match_rows(X, Y);
  for (Eigen::Index m : qself) r.coincident += m >= 0;
  const double sq = sum_log_cross(fq.Z, fqx.Z, fq.ax, 1.0, opt, fb, r.isolated_points, qself);
  r.fallback_points = fb;
  r.value = (sp - sq) / double(X.rows()) - fp.log_det + fq.log_det;
  return r;
}

}  // namespace gran::entropy
