// SPDX-License-Identifier: MIT
// Statistics of a periodic task in fixed memory: a histogram of durations in 10 us
// bins up to 200 ms (longer ones land in the last bin), deadline misses, max.
// Percentiles come from the histogram, so they are exact to one bin (10 us).
#pragma once

#include <array>
#include <cstdint>

#include "platform/clock.hpp"

namespace fabmark {

class DurationHistogram {
 public:
  static constexpr MonoNs kBinNs = 10'000;
  static constexpr std::size_t kBins = 20'000;

  void add(MonoNs duration_ns) noexcept {
    const MonoNs d = duration_ns < 0 ? 0 : duration_ns;
    const auto bin = static_cast<std::size_t>(d / kBinNs);
    ++bins_[bin < kBins ? bin : kBins - 1];
    ++count_;
    if (d > max_) max_ = d;
    sum_ += d;
  }
  // p in [0, 1]; upper edge of the bin holding the p-quantile, in ms.
  [[nodiscard]] double percentile_ms(double p) const noexcept {
    if (count_ == 0) return 0;
    const auto target = static_cast<std::uint64_t>(p * static_cast<double>(count_ - 1)) + 1;
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < kBins; ++i) {
      seen += bins_[i];
      if (seen >= target) return ns_to_ms(static_cast<MonoNs>(i + 1) * kBinNs);
    }
    return ns_to_ms(max_);
  }
  [[nodiscard]] double max_ms() const noexcept { return ns_to_ms(max_); }
  [[nodiscard]] double mean_ms() const noexcept { return count_ ? ns_to_ms(sum_) / static_cast<double>(count_) : 0; }
  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  void reset() noexcept { *this = DurationHistogram{}; }

 private:
  std::array<std::uint32_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  MonoNs max_ = 0;
  MonoNs sum_ = 0;
};

}  // namespace fabmark
