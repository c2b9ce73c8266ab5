// SPDX-License-Identifier: MIT
#include "app/fabrication/export_options.hpp"

namespace fabmark::fabrication {

const char* to_string(Printer p) noexcept {
  switch (p) {
    case Printer::fullcolour: return "fullcolour";
    case Printer::dual_fdm: return "dual-fdm";
  }
  return "?";
}

bool parse_printer(const std::string& text, Printer& out) noexcept {
  if (text == "fullcolour" || text == "fullcolor") {
    out = Printer::fullcolour;
    return true;
  }
  if (text == "dual-fdm") {
    out = Printer::dual_fdm;
    return true;
  }
  return false;
}

}  // namespace fabmark::fabrication
