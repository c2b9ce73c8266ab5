// SPDX-License-Identifier: MIT
#include "platform/data_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <array>

#ifndef FABMARK_SOURCE_DATA_DIR
#error "FABMARK_SOURCE_DATA_DIR: platform/CMakeLists.txt defines the source tree's tests/data"
#endif

namespace fabmark {

namespace {

bool is_regular_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

}  // namespace

std::string data_file_for(std::string_view executable, std::string_view name) {
  // PREFIX/bin/PROGRAM -> PREFIX/share/fabmark/NAME
  const auto slash = executable.rfind('/');
  if (slash != std::string_view::npos) {
    const std::string_view bin = executable.substr(0, slash);
    const auto up = bin.rfind('/');
    if (up != std::string_view::npos && bin.substr(up + 1) == "bin") {
      std::string installed(bin.substr(0, up));
      installed += "/share/fabmark/";
      installed += name;
      if (is_regular_file(installed)) return installed;
    }
  }
  std::string source = FABMARK_SOURCE_DATA_DIR;
  source += '/';
  source += name;
  return source;
}

std::string data_file(std::string_view name) {
  std::array<char, 4096> exe{};
  // No executable path (no /proc): the build tree's copy, which a message about a
  // missing file then names.
  const ssize_t n = ::readlink("/proc/self/exe", exe.data(), exe.size() - 1);
  return data_file_for(n > 0 ? std::string_view(exe.data(), static_cast<std::size_t>(n)) : std::string_view{}, name);
}

}  // namespace fabmark
