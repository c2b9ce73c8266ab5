// SPDX-License-Identifier: MIT
#include "app/cli/args.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace fabmark::cli {

Result<Args> Args::parse(int argc, char** argv, int first, const std::set<std::string>& switches) {
  Args a;
  for (int i = first; i < argc; ++i) {
    std::string s = argv[i];
    if (s.rfind("--", 0) != 0 || s == "--") {
      a.positional_.push_back(s);
      continue;
    }
    std::string name = s.substr(2), value;
    const auto eq = name.find('=');
    if (eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    } else if (switches.count(name) == 0) {
      if (i + 1 >= argc) return Status::error(ErrorCode::invalid_argument, "--%s needs a value", name.c_str());
      value = argv[++i];
    } else {
      value = "1";
    }
    a.flags_.emplace(name, value);
  }
  return a;
}

bool Args::has(const std::string& name) const { return flags_.count(name) > 0; }

std::string Args::get(const std::string& name, const std::string& fallback) const {
  const auto it = flags_.find(name);
  return it == flags_.end() ? fallback : it->second;
}

std::vector<std::string> Args::get_all(const std::string& name) const {
  std::vector<std::string> out;
  const auto [b, e] = flags_.equal_range(name);
  for (auto it = b; it != e; ++it) out.push_back(it->second);
  return out;
}

Result<double> Args::number(const std::string& name, double fallback, double min, double max) const {
  if (!has(name)) return fallback;
  const std::string v = get(name, "");
  char* end = nullptr;
  errno = 0;
  const double d = std::strtod(v.c_str(), &end);
  if (end == v.c_str() || *end != '\0' || errno != 0 || !std::isfinite(d) || d < min || d > max) {
    return Status::error(ErrorCode::invalid_argument, "--%s %s: expected a number from %g to %g", name.c_str(),
                         v.c_str(), min, max);
  }
  return d;
}

Result<long long> Args::integer(const std::string& name, long long fallback, long long min, long long max) const {
  if (!has(name)) return fallback;
  const std::string v = get(name, "");
  char* end = nullptr;
  errno = 0;
  const long long d = std::strtoll(v.c_str(), &end, 10);
  if (end == v.c_str() || *end != '\0' || errno != 0 || d < min || d > max) {
    return Status::error(ErrorCode::invalid_argument, "--%s %s: expected a whole number from %lld to %lld",
                         name.c_str(), v.c_str(), min, max);
  }
  return d;
}

Status Args::reject_unknown(const std::set<std::string>& known) const {
  for (const auto& [name, value] : flags_) {
    if (known.count(name) == 0) return Status::error(ErrorCode::invalid_argument, "unknown option --%s", name.c_str());
  }
  return Status::ok();
}

}  // namespace fabmark::cli
