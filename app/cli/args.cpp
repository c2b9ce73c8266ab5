// SPDX-License-Identifier: MIT
#include "app/cli/args.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "platform/data_file.hpp"

namespace fabmark::cli {

namespace {

// A switch's explicit value: the four spellings a script may use, nothing else.
Result<bool> switch_value(const std::string& name, const std::string& value) {
  if (value == "true" || value == "1") return true;
  if (value == "false" || value == "0") return false;
  return Status::error(ErrorCode::invalid_argument, "--%s=%s: expected true, false, 1 or 0 (or --%s alone)",
                       name.c_str(), value.c_str(), name.c_str());
}

}  // namespace

Result<Args> Args::parse(int argc, char** argv, int first, const std::set<std::string>& switches,
                         const std::set<std::string>& repeatable) {
  Args a;
  std::set<std::string> seen;
  for (int i = first; i < argc; ++i) {
    std::string s = argv[i];
    if (s.rfind("--", 0) != 0 || s == "--") {
      a.positional_.push_back(s);
      continue;
    }
    std::string name = s.substr(2), value;
    const auto eq = name.find('=');
    const bool is_switch = switches.count(name.substr(0, eq)) > 0;
    if (eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    } else if (!is_switch) {
      if (i + 1 >= argc) return Status::error(ErrorCode::invalid_argument, "--%s needs a value", name.c_str());
      value = argv[++i];
    } else {
      value = "1";
    }
    if (!seen.insert(name).second && repeatable.count(name) == 0) {
      return Status::error(ErrorCode::invalid_argument, "--%s given more than once: give it once", name.c_str());
    }
    if (is_switch) {
      auto on = switch_value(name, value);
      if (!on) return on.status();
      if (!*on) continue;  // `--json=false`: as if not given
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

std::string bunny_ply(const Args& args) { return args.has("bunny") ? args.get("bunny", "") : data_file("bunny.ply"); }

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

std::vector<std::string> split_list(const std::string& list) {
  std::vector<std::string> out;
  for (std::size_t a = 0; a <= list.size();) {
    const std::size_t b = std::min(list.find(',', a), list.size());
    if (b > a) out.push_back(list.substr(a, b - a));
    a = b + 1;
  }
  return out;
}

}  // namespace fabmark::cli
