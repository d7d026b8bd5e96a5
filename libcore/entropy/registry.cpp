#include "entropy/family.hpp"

#include <algorithm>

namespace gran::entropy {

// The one list of families: its order is the default order of --estimators and of the records.
// (An explicit table rather than self-registering statics: a static library drops objects that
// nothing references, and their registrations with them.)
const std::vector<Family>& estimator_registry() {
  static const std::vector<Family> r{plugin_family(), binning_family(), kde_family(),
                                     spacing_family(), voronoi_family(), knn_family()};
  return r;
}

const Family* find_family(const std::string& name) {
  for (const Family& f : estimator_registry())
    if (f.name == name) return &f;
  return nullptr;
}

const std::vector<std::string>& estimator_families() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Family& f : estimator_registry()) n.push_back(f.name);
    return n;
  }();
  return names;
}

void check_estimator_names(const std::vector<std::string>& names) {
  for (const std::string& n : names)
    if (!find_family(n)) {
      std::string valid;
      for (const auto& v : estimator_families()) valid += (valid.empty() ? "" : ", ") + v;
      throw EntropyError("unknown estimator '" + n + "' (valid: " + valid + ")");
    }
}

}  // namespace gran::entropy
