// SPDX-License-Identifier: MIT
// `--board WxH`: the chessboard's inner corners, as the calibrate commands take it.
#pragma once

#include <string>

#include "app/calibration/board.hpp"
#include "platform/status.hpp"

namespace fabmark::cli {

Result<calibration::BoardSize> parse_board(const std::string& text);

}  // namespace fabmark::cli
