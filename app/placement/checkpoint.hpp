// SPDX-License-Identifier: MIT
// Checkpoints of a genetic placement run, so a long run can stop (Ctrl-C, a
// reboot) and resume where it was: the MGG state (loops done, population with
// fitness, history, evaluations, time) in a little-endian binary file:
//
//   "FMKPLCK1"  8-byte magic
//   u64         fingerprint of the fixed inputs (objects, sites, viewpoints, the
//               model and search parameters, the seed): a checkpoint is only
//               resumed by the run it belongs to
//   i32 i64 f64 loops done, evaluations, seconds
//   u32 ...     population: per individual its genomes (count, then site u32 and
//               size f32 per gene) and fitness; then the history
//   u64         FNV-1a hash of everything before it
//
// Written atomically (temp file, fsync, rename), so a crash mid-write leaves the
// previous checkpoint. The reader checks every count against the file's size and
// every site index against the sites, and says what is wrong.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "app/placement/candidate_sites.hpp"
#include "app/placement/mgg.hpp"
#include "platform/status.hpp"

namespace fabmark::placement {

// Mixes numbers into a fingerprint (FNV-1a over their bytes).
class Fingerprint {
 public:
  void add(const void* data, std::size_t size) noexcept;
  template <typename T>
  void add(const T& value) noexcept {
    add(&value, sizeof value);
  }
  [[nodiscard]] std::uint64_t value() const noexcept { return hash_; }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

std::string encode_checkpoint(const MggState& state, std::uint64_t fingerprint);
Result<MggState> decode_checkpoint(std::string_view bytes, std::uint64_t fingerprint,
                                   std::span<const CandidateSites* const> sites, const std::string& name);

Status write_checkpoint(const std::string& path, const MggState& state, std::uint64_t fingerprint);
Result<MggState> read_checkpoint(const std::string& path, std::uint64_t fingerprint,
                                 std::span<const CandidateSites* const> sites);

}  // namespace fabmark::placement
