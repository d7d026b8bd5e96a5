// The resampling engine shared by the entropy CIs and the stats bootstrap: the draw of one
// replicate and the seeding of replicates.
//   bootstrap: n units with replacement (Efron 1979), in draw order;
//   subsampling: floor(n/2) units without replacement (Politis, Romano & Wolf 1999), by a partial
//     Fisher-Yates shuffle, returned in ascending order (a replicate keeps the units' order).
// Replicate r draws from its own generator Rng(seed + r), so a replicate's value depends on its
// index only, never on the order or the thread that runs it.
#pragma once
#include "numeric/rng.hpp"

#include <cstdint>
#include <vector>

namespace gran::numeric {

enum class Resampling { bootstrap, subsampling };

// Units (rows, or clusters) of one replicate out of n.
std::vector<std::size_t> draw(std::size_t n, Rng& rng, Resampling method);

// n units in k disjoint parts of near-equal size (n / k rounded down or up; the first n mod k
// parts get one more), each part in ascending order, by a full Fisher-Yates shuffle: part j
// takes positions [start_j, start_j + size_j) of the shuffled units. 1 <= k <= n.
std::vector<std::vector<std::size_t>> partition(std::size_t n, std::size_t k, Rng& rng);

// The generator of replicate r.
inline Rng replicate_rng(std::uint64_t seed, int r) { return Rng(seed + std::uint64_t(r)); }

}  // namespace gran::numeric
