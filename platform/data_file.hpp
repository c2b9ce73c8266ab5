// SPDX-License-Identifier: MIT
// The data files fabmark ships (the Stanford bunny, which `--object bunny` and the
// evaluations load): where an installed program finds them, and where a program
// run from its build tree does.
#pragma once

#include <string>
#include <string_view>

namespace fabmark {

// PREFIX/share/fabmark/NAME when the running executable is PREFIX/bin/PROGRAM and
// that file exists (the package installs /usr/bin/fabmark and
// /usr/share/fabmark/bunny.ply); otherwise the source tree's tests/data/NAME, as
// the build tree's programs and the tests use it.
[[nodiscard]] std::string data_file(std::string_view name);

// The same search from an executable path (data_file passes /proc/self/exe's target).
[[nodiscard]] std::string data_file_for(std::string_view executable, std::string_view name);

}  // namespace fabmark
