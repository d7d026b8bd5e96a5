// A cache of what depends on one reference sample q^cs alone (its Voronoi cells, its KDE
// bandwidth): the study asks for the same q^cs at every snapshot of a phase, so the caller (the
// study driver, through estimate_all's EstimateCache) keeps one and passes it in. Keyed by the
// exact sample, box and options (a hash finds the candidate, the bytes are compared, so a hit is
// always the value a fresh computation gives: results never depend on the cache or on how many
// threads share it). FIFO, at most `capacity` entries; a mutex makes it safe to share.
#pragma once
#include "entropy/common.hpp"

#include <cstdint>
#include <cstring>
#include <memory>
#include <mutex>
#include <vector>

namespace gran::entropy {

template <class T>
class ReferenceCache {
 public:
  explicit ReferenceCache(std::size_t capacity) : capacity_(capacity) {}
  // options: whatever else the value depends on (selector, scale, ...), as doubles
  std::shared_ptr<const T> get(const Samples& Y, const Box& box, const std::vector<double>& options) const {
    const std::vector<double> k = key(box, options);
    const std::uint64_t h = hash(Y, k);
    std::lock_guard<std::mutex> lock(mu_);
    for (const Entry& e : entries_)
      if (e.hash == h && e.key == k && e.Y.rows() == Y.rows() && e.Y.cols() == Y.cols() &&
          std::memcmp(e.Y.data(), Y.data(), sizeof(double) * std::size_t(Y.size())) == 0) {
        ++hits_;
        return e.value;
      }
    return nullptr;
  }
  void put(const Samples& Y, const Box& box, const std::vector<double>& options, std::shared_ptr<const T> value) {
    std::vector<double> k = key(box, options);
    const std::uint64_t h = hash(Y, k);
    std::lock_guard<std::mutex> lock(mu_);
    if (capacity_ == 0) return;
    if (entries_.size() >= capacity_) entries_.erase(entries_.begin());
    entries_.push_back(Entry{h, Y, std::move(k), std::move(value)});
  }
  std::size_t size() const { std::lock_guard<std::mutex> lock(mu_); return entries_.size(); }
  std::size_t hits() const { std::lock_guard<std::mutex> lock(mu_); return hits_; }  // get()s answered

 private:
  struct Entry {
    std::uint64_t hash;
    Samples Y;
    std::vector<double> key;
    std::shared_ptr<const T> value;
  };
  static std::vector<double> key(const Box& box, const std::vector<double>& options) {
    std::vector<double> v;
    for (const Axis& a : box.axes) { v.push_back(double(int(a.kind))); v.push_back(a.lo); v.push_back(a.hi); }
    v.insert(v.end(), options.begin(), options.end());
    return v;
  }
  static std::uint64_t hash(const Samples& Y, const std::vector<double>& k) {  // FNV-1a
    std::uint64_t h = 1469598103934665603ULL;
    auto mix = [&h](const void* p, std::size_t n) {
      const auto* c = static_cast<const unsigned char*>(p);
      for (std::size_t i = 0; i < n; ++i) { h ^= c[i]; h *= 1099511628211ULL; }
    };
    const Eigen::Index rc[2] = {Y.rows(), Y.cols()};
    mix(rc, sizeof rc);
    mix(Y.data(), sizeof(double) * std::size_t(Y.size()));
    mix(k.data(), sizeof(double) * k.size());
    return h;
  }
  std::size_t capacity_;
  mutable std::size_t hits_ = 0;
  mutable std::mutex mu_;
  std::vector<Entry> entries_;
};

}  // namespace gran::entropy
