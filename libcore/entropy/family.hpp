// Estimator families registered by name (as LAMMPS registers its pair styles): a family is one
// entry of the registry (registry.cpp) and one file under families/. Its `estimate` turns the
// estimator of its own header into the record's values (H, H^cs, variant, note) and says how a
// CI replicate recomputes them; estimate_all (estimate.cpp) does what every family shares: the
// data-kind and dimension checks, Omega and H^u, the support flags, the CIs and the timing.
// A new family: a file families/NAME.cpp defining NAME_family(), one line in registry.cpp.
#pragma once
#include "entropy/estimate.hpp"

#include <limits>
#include <string>
#include <vector>

namespace gran::entropy {

struct FamilyInput {
  const Samples& X;             // p
  const Samples* Y;             // q^cs, or nullptr
  const Box& box;               // Omega
  const EstimateSpec& spec;
  const Clusters* clusters;     // specimen labels, or nullptr
  EstimateCache* cache;         // caller-owned, or nullptr
};

// What a family hands back to estimate_all besides the record's values.
struct FamilyRun {
  Estimator1 h;                 // the estimate on one replicate (CIs)
  Estimator2 kl;                // KL on one replicate pair (empty: no H^cs CI)
  Resampling resampling = Resampling::subsampling;
  Samples ci_x, ci_y;           // what the CIs resample when it is not X, Y (labels as a last column)
  bool ci_labelled = false;
  // ln vol(Omega) (continuous, set by estimate_all) or ln |Omega| (discrete, set by the family)
  double log_omega = 0;
  bool omega_ok = false;
  std::string omega_flag;
};

struct Family {
  std::string name;
  enum class Data { discrete, continuous };
  Data data = Data::continuous;  // discrete: integer data only; continuous: integer data refused
  int max_dim = std::numeric_limits<int>::max();  // larger d refused with dim_error
  std::string dim_error;
  int ci_max_dim = std::numeric_limits<int>::max();  // larger d: no CI (cost), ci_skip_note says so
  std::string ci_skip_note;
  // fills the record's values and the run, or throws EntropyError (the record's error)
  void (*estimate)(const FamilyInput& in, EstimateRecord& r, FamilyRun& run) = nullptr;
};

// The registry, in the default order of --estimators; find_family: nullptr for an unknown name.
const std::vector<Family>& estimator_registry();
const Family* find_family(const std::string& name);

// The families (families/NAME.cpp).
Family plugin_family();
Family binning_family();
Family kde_family();
Family spacing_family();
Family voronoi_family();
Family knn_family();

// Shared by the families (families/support.cpp).
Value finite_value(double v);  // ok if finite, else flagged "non-finite value"
// specimen labels as a last column (so a CI's resampling, of rows or specimens, carries them),
// and back; several: more than one label
Samples labelled(const Samples& S, const std::vector<std::uint32_t>& g);
Samples split_labels(const Samples& L, std::vector<std::uint32_t>& g);
bool several(const std::vector<std::uint32_t>& g);

}  // namespace gran::entropy
