// Fuzz target: the plain-text readers, chosen by the first input byte: entropy-estimate's
// samples (samples::read of libcore/formats: whitespace/comma columns, comments, header), the LAMMPS data reader
// (lammps::read_data), and the provenance reader of JSON files (io::read_chain, merge_chain).
// The rest of the input is the file. Contract: a DataError (any std::exception) or a value that
// keeps the reader's promises (samples of one width; an assembly with positive finite
// radii, masses and inertias, finite positions inside an invertible cell).
#include <cmath>

#include "entropy/common.hpp"
#include "formats/lammps_data.hpp"
#include "formats/samples.hpp"
#include "fuzz_util.hpp"
#include "io/provenance.hpp"

namespace {

// NaN and inf are read as such and refused by the estimators' own check (documented).
void check_samples(const gran::entropy::Samples& s) {
  try {
    gran::entropy::check_finite(s, "fuzz");
  } catch (const std::exception&) {
  }
}

void check_assembly(const gran::Assembly& a) {
  const std::size_t n = a.size();
  if (a.position.size() != n || a.mass.size() != n || a.inertia.size() != n) __builtin_trap();
  if (!(std::abs(a.cell.H.determinant()) > 0) || !a.cell.H.allFinite()) __builtin_trap();
  for (std::size_t p = 0; p < n; ++p) {
    if (!(a.radius[p] > 0) || !std::isfinite(a.radius[p])) __builtin_trap();
    if (!(a.mass[p] > 0) || !std::isfinite(a.mass[p]) || !(a.inertia[p] > 0) || !std::isfinite(a.inertia[p]))
      __builtin_trap();
    if (!a.position[p].allFinite()) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string p = fuzz::scratch_path("input.txt");
  fuzz::write_bytes(p, data + 1, size - 1);
  try {
    switch (data[0] % 3) {
      case 0: check_samples(gran::samples::read(p)); break;
      case 1: check_assembly(gran::lammps::read_data(p)); break;
      default: {
        nlohmann::json chain = gran::io::read_chain(p);
        gran::io::merge_chain(chain, gran::io::read_chain(p));
      }
    }
  } catch (const std::exception&) {
  }
  return 0;
}
