#pragma once
// Internal to quadric_decimation.cpp: the plane quadric and the monotone candidate heap its
// collapse loop runs on, kept apart so that each can be read (and tested) on its own.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "shapekit/types.hpp"

namespace shapekit::processing::detail {

// Symmetric 4x4 quadric sum of w (n.x + d)^2 over planes, stored as its 10 upper entries, and the
// area of the faces whose planes it holds (for the RMS distance of max_error).
struct Quadric {
  double q[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};  // aa ab ac ad bb bc bd cc cd dd
  double area = 0.0;

  void add_plane(double a, double b, double c, double d, double w) {
    q[0] += w * a * a;
    q[1] += w * a * b;
    q[2] += w * a * c;
    q[3] += w * a * d;
    q[4] += w * b * b;
    q[5] += w * b * c;
    q[6] += w * b * d;
    q[7] += w * c * c;
    q[8] += w * c * d;
    q[9] += w * d * d;
  }
  Quadric& operator+=(const Quadric& o) {
    for (int i = 0; i < 10; ++i) q[i] += o.q[i];
    area += o.area;
    return *this;
  }
  double error(const double* x) const {
    const double X = x[0], Y = x[1], Z = x[2];
    return q[0] * X * X + 2 * q[1] * X * Y + 2 * q[2] * X * Z + 2 * q[3] * X + q[4] * Y * Y + 2 * q[5] * Y * Z +
           2 * q[6] * Y + q[7] * Z * Z + 2 * q[8] * Z + q[9];
  }
  // The minimiser of the error, A x = -b by Cramer's rule; false when A is near singular (flat or
  // cylindrical neighbourhoods): |det A| at most kSingular times trace(A)^3. Nearly flat but
  // curved neighbourhoods of fine meshes are solved (a bound of 1e-9 sent most placements of a
  // 1.3M-face sphere to the segment, inside the surface: to a tenth its mean distance was 1.8x
  // that of 1e-12), and the placement's distance test catches a solve that drifts (optimal()).
  static constexpr double kSingular = 1e-12;
  bool optimum(double* x) const {
    const double a = q[0], b = q[1], c = q[2], e = q[4], f = q[5], i = q[7];
    const double c00 = e * i - f * f, c01 = c * f - b * i, c02 = b * f - c * e;
    const double det = a * c00 + b * c01 + c * c02;
    const double scale = a + e + i;
    if (!(scale > 0) || std::abs(det) <= kSingular * scale * scale * scale) return false;
    const double c11 = a * i - c * c, c12 = b * c - a * f, c22 = a * e - b * b;
    const double r0 = -q[3], r1 = -q[6], r2 = -q[8];
    x[0] = (c00 * r0 + c01 * r1 + c02 * r2) / det;
    x[1] = (c01 * r0 + c11 * r1 + c12 * r2) / det;
    x[2] = (c02 * r0 + c12 * r1 + c22 * r2) / det;
    return std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]);
  }
};

// 16 bytes. The key is a non-negative float (the exact cost is recomputed when the candidate is
// taken), ordered as its bit pattern; `tick` is the collapse count when it was queued: it is
// current while neither vertex has changed since.
struct Candidate {
  std::uint32_t key;
  Index u, v;
  std::uint32_t tick;
};

// A radix heap (Ahuja et al.) on the keys' bytes: a monotone priority queue, right here because
// merged quadrics only grow, so every key queued is at least the last one taken. A key equal to
// the last one taken is in bucket 0; any other is in bucket (L, d) of its highest byte L that
// differs from the last key taken, d being its own value of that byte (one bit a bucket, per
// level, says which are not empty). Taking from an empty bucket 0 moves the lowest non-empty
// bucket down around its minimum, its keys then differing only in lower bytes: a key moves at
// most four times (a radix of two bits would move it up to 32), and a level-0 bucket holds one
// key alone, so it becomes bucket 0 by a swap. Pushes are appends and moves are linear scans (no
// cache-missing sift-downs): O(1) per push, O(4) amortised per pop plus a scan of 16 words.
class CandidateHeap {
 public:
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }
  std::uint32_t last() const { return last_; }
  void push(Candidate c) {
    c.key = std::max(c.key, last_);  // a rare non-monotone key (constrained placements) comes next
    put(c);
    ++size_;
  }
  // The smallest key queued (not empty).
  std::uint32_t min_key() {
    settle();
    return last_;
  }
  Candidate pop() {
    settle();
    const Candidate c = equal_.back();
    equal_.pop_back();
    --size_;
    return c;
  }
  // Fills bucket 0 with the smallest keys, when it is empty (not empty).
  void settle() {
    if (!equal_.empty()) return;
    int level = 0, word = 0;
    while (occupied_[level][word] == 0)
      if (++word == 4) {
        word = 0;
        ++level;
      }
    const int digit = 64 * word + __builtin_ctzll(occupied_[level][word]);
    std::vector<Candidate>& from = buckets_[level][digit];
    occupied_[level][word] &= ~(std::uint64_t{1} << (digit % 64));
    if (level == 0) {  // one key: the last one's upper bytes and this digit
      last_ = from.front().key;
      equal_.swap(from);
      return;
    }
    std::uint32_t lowest = from.front().key;
    for (const Candidate& c : from) lowest = std::min(lowest, c.key);
    last_ = lowest;
    for (const Candidate& c : from) put(c);  // all land below this level
    from.clear();
  }
  // Every queued candidate, for compaction (then refill with push).
  std::vector<Candidate> drain() {
    std::vector<Candidate> all;
    all.reserve(size_);
    all.insert(all.end(), equal_.begin(), equal_.end());
    equal_.clear();
    for (int level = 0; level < 4; ++level)
      for (int word = 0; word < 4; ++word)
        for (std::uint64_t bits = occupied_[level][word]; bits; bits &= bits - 1) {
          std::vector<Candidate>& b = buckets_[level][64 * word + __builtin_ctzll(bits)];
          all.insert(all.end(), b.begin(), b.end());
          b.clear();
        }
    std::memset(occupied_, 0, sizeof occupied_);
    size_ = 0;
    return all;
  }

 private:
  void put(const Candidate& c) {
    const std::uint32_t diff = c.key ^ last_;
    if (diff == 0) {
      equal_.push_back(c);
      return;
    }
    const int level = (31 - __builtin_clz(diff)) / 8;
    const int digit = static_cast<int>((c.key >> (8 * level)) & 255u);
    buckets_[level][digit].push_back(c);
    occupied_[level][digit / 64] |= std::uint64_t{1} << (digit % 64);
  }

  std::vector<Candidate> equal_;
  std::vector<Candidate> buckets_[4][256];
  std::uint64_t occupied_[4][4] = {};
  std::uint32_t last_ = 0;
  std::size_t size_ = 0;
};

}  // namespace shapekit::processing::detail
