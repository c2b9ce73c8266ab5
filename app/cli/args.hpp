// SPDX-License-Identifier: MIT
// Command-line flags: `--name value`, `--name=value`, `--switch`, and positionals.
// Every lookup names the flag in its error so a person knows what to fix. An
// option given twice is refused (which one would count?) unless it is one that
// gathers a list (`--left A --left B`). A switch takes no value, or exactly
// `=true`, `=false`, `=1` or `=0`: `--json=no` is refused, never read as true.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "platform/status.hpp"

namespace fabmark::cli {

class Args {
 public:
  // `switches` are flags that take no value; `repeatable` the options that may be
  // given more than once (read them with get_all).
  static Result<Args> parse(int argc, char** argv, int first, const std::set<std::string>& switches,
                            const std::set<std::string>& repeatable = {});

  [[nodiscard]] bool has(const std::string& name) const;
  [[nodiscard]] std::string get(const std::string& name, const std::string& fallback) const;
  [[nodiscard]] std::vector<std::string> get_all(const std::string& name) const;
  [[nodiscard]] Result<double> number(const std::string& name, double fallback, double min, double max) const;
  [[nodiscard]] Result<long long> integer(const std::string& name, long long fallback, long long min,
                                          long long max) const;
  [[nodiscard]] const std::vector<std::string>& positional() const { return positional_; }
  // Flags given but never asked for: typos the user should hear about.
  [[nodiscard]] Status reject_unknown(const std::set<std::string>& known) const;

 private:
  std::multimap<std::string, std::string> flags_;
  std::vector<std::string> positional_;
};

// The mesh `--object bunny` loads: the --bunny file, else the Stanford bunny fabmark
// ships (platform/data_file.hpp, looked up only then).
[[nodiscard]] std::string bunny_ply(const Args& args);

// A comma-separated option value ("a.yaml,b.yaml") as its items; empty items are dropped.
[[nodiscard]] std::vector<std::string> split_list(const std::string& list);

}  // namespace fabmark::cli
