// SPDX-License-Identifier: MIT
#include "app/placement/checkpoint.hpp"

#include <cmath>
#include <cstring>

#include "platform/atomic_file.hpp"

namespace fabmark::placement {
namespace {

constexpr char kMagic[8] = {'F', 'M', 'K', 'P', 'L', 'C', 'K', '1'};

class Writer {
 public:
  template <typename T>
  void put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));  // the formats are little-endian, as every target we build for
    out.append(b, sizeof(T));
  }
  std::string out;
};

class Reader {
 public:
  explicit Reader(std::string_view in) : in_(in) {}
  template <typename T>
  bool get(T& v) {
    if (in_.size() - pos_ < sizeof(T)) return false;
    std::memcpy(&v, in_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  [[nodiscard]] std::size_t left() const { return in_.size() - pos_; }

 private:
  std::string_view in_;
  std::size_t pos_ = 0;
};

void put_fitness(Writer& w, const Fitness& f) {
  w.put<std::int32_t>(f.valid);
  w.put<std::int32_t>(f.robust);
}

bool get_fitness(Reader& r, Fitness& f) {
  std::int32_t v = 0, b = 0;
  if (!r.get(v) || !r.get(b)) return false;
  f = {v, b};
  return true;
}

}  // namespace

void Fingerprint::add(const void* data, std::size_t size) noexcept {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) hash_ = (hash_ ^ p[i]) * 0x100000001b3ULL;
}

std::string encode_checkpoint(const MggState& state, std::uint64_t fingerprint) {
  Writer w;
  w.out.append(kMagic, sizeof kMagic);
  w.put<std::uint64_t>(fingerprint);
  w.put<std::int32_t>(state.loops_done);
  w.put<std::int64_t>(state.evaluations);
  w.put<double>(state.seconds);
  w.put<std::uint32_t>(static_cast<std::uint32_t>(state.population.size()));
  for (const Individual& ind : state.population) {
    w.put<std::uint32_t>(static_cast<std::uint32_t>(ind.genomes.size()));
    for (std::size_t o = 0; o < ind.genomes.size(); ++o) {
      w.put<std::uint32_t>(static_cast<std::uint32_t>(ind.genomes[o].size()));
      for (const Gene& g : ind.genomes[o]) {
        w.put<std::uint32_t>(g.site);
        w.put<float>(g.size_mm);
      }
      put_fitness(w, o < ind.per_object.size() ? ind.per_object[o] : Fitness{});
    }
    put_fitness(w, ind.fitness);
  }
  w.put<std::uint32_t>(static_cast<std::uint32_t>(state.history.size()));
  for (const HistoryPoint& h : state.history) {
    put_fitness(w, h.best);
    w.put<double>(h.mean_valid);
  }
  Fingerprint check;
  check.add(w.out.data(), w.out.size());
  w.put<std::uint64_t>(check.value());
  return std::move(w.out);
}

Result<MggState> decode_checkpoint(std::string_view bytes, std::uint64_t fingerprint,
                                   std::span<const CandidateSites* const> sites, const std::string& name) {
  auto bad = [&](const char* what) {
    return Status::error(ErrorCode::invalid_argument, "%s: not a usable placement checkpoint: %s", name.c_str(), what);
  };
  if (bytes.size() < sizeof kMagic + 16 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    return bad("no FMKPLCK1 header");
  Fingerprint check;
  check.add(bytes.data(), bytes.size() - 8);
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  if (stored != check.value()) return bad("its checksum does not match (the file is damaged or truncated)");
  Reader r(bytes.substr(sizeof kMagic, bytes.size() - sizeof kMagic - 8));
  std::uint64_t fp = 0;
  MggState s;
  std::int32_t loops = 0;
  std::int64_t evaluations = 0;
  std::uint32_t population = 0;
  if (!r.get(fp) || !r.get(loops) || !r.get(evaluations) || !r.get(s.seconds) || !r.get(population))
    return bad("truncated header");
  if (fp != fingerprint) {
    return Status::error(ErrorCode::invalid_argument,
                         "%s: this checkpoint belongs to a run with other objects, sites, viewpoints or parameters; "
                         "resume with the same command line, or start afresh without --resume",
                         name.c_str());
  }
  if (loops < 0 || evaluations < 0 || !std::isfinite(s.seconds)) return bad("negative counts");
  s.loops_done = loops;
  s.evaluations = evaluations;
  // Each individual takes at least 12 bytes: a count that exceeds the file lies.
  if (population == 0 || population > r.left() / 12) return bad("population count does not fit the file");
  s.population.resize(population);
  for (Individual& ind : s.population) {
    std::uint32_t objects = 0;
    if (!r.get(objects) || objects != sites.size()) return bad("an individual's object count differs from the run's");
    ind.genomes.resize(objects);
    ind.per_object.resize(objects);
    for (std::uint32_t o = 0; o < objects; ++o) {
      std::uint32_t genes = 0;
      if (!r.get(genes) || genes > FastModel::kMaxMarkers) return bad("a genome's gene count is out of range");
      ind.genomes[o].resize(genes);
      for (Gene& g : ind.genomes[o]) {
        if (!r.get(g.site) || !r.get(g.size_mm)) return bad("truncated genome");
        if (g.site >= sites[o]->sites.size()) return bad("a gene names a site that does not exist");
        if (!(g.size_mm >= sites[o]->size_min_mm - 1e-4 && g.size_mm <= sites[o]->sites[g.site].max_size_mm + 1e-4))
          return bad("a gene's size is outside its site's range");
      }
      if (!get_fitness(r, ind.per_object[o])) return bad("truncated fitness");
    }
    if (!get_fitness(r, ind.fitness)) return bad("truncated fitness");
  }
  std::uint32_t history = 0;
  if (!r.get(history) || history > r.left() / 16) return bad("history count does not fit the file");
  s.history.resize(history);
  for (HistoryPoint& h : s.history)
    if (!get_fitness(r, h.best) || !r.get(h.mean_valid)) return bad("truncated history");
  if (r.left() != 0) return bad("bytes after the history");
  return s;
}

Status write_checkpoint(const std::string& path, const MggState& state, std::uint64_t fingerprint) {
  return write_file_atomic(path, encode_checkpoint(state, fingerprint));
}

Result<MggState> read_checkpoint(const std::string& path, std::uint64_t fingerprint,
                                 std::span<const CandidateSites* const> sites) {
  auto bytes = read_file(path);
  if (!bytes) return bytes.status();
  return decode_checkpoint(*bytes, fingerprint, sites, path);
}

}  // namespace fabmark::placement
