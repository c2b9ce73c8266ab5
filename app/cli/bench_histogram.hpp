// SPDX-License-Identifier: MIT
// Histograms of the bench's timing series, one panel per measurement, as a PNG.
#pragma once

#include <string>
#include <vector>

#include "platform/status.hpp"

namespace fabmark::cli {

struct HistogramSeries {
  std::string title;
  std::vector<double> values_ms;
};

Status write_histograms(const std::string& path, const std::vector<HistogramSeries>& series);

}  // namespace fabmark::cli
