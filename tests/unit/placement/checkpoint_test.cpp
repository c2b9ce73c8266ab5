// SPDX-License-Identifier: MIT
#include "app/placement/checkpoint.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "placement_fixture.hpp"

namespace fabmark::placement {
namespace {

MggConfig small_config() {
  MggConfig c;
  c.n_seed = 12;
  c.n_family = 5;
  c.markers_min = 6;
  c.markers_max = 12;
  c.markers_start = 9;
  c.seed = 7;
  return c;
}

TEST(Checkpoint, AResumedRunEndsWhereAnUninterruptedOneDoes) {
  const testing::ConeProblem p(24);
  const CandidateSites* sites[] = {&p.sites};
  WorkerPool pool(2);
  Mgg mgg({{&p.sites, p.model.get()}}, small_config(), pool);
  auto straight = *mgg.initialise();
  for (int i = 0; i < 20; ++i) mgg.step(straight);

  auto first = *mgg.initialise();
  for (int i = 0; i < 8; ++i) mgg.step(first);
  const std::string path = (std::filesystem::temp_directory_path() / "fabmark_checkpoint_test.ckpt").string();
  ASSERT_TRUE(write_checkpoint(path, first, 1234));
  auto resumed = read_checkpoint(path, 1234, sites);
  ASSERT_TRUE(resumed) << resumed.status().c_str();
  EXPECT_EQ(resumed->loops_done, 8);
  EXPECT_EQ(resumed->history.size(), first.history.size());
  for (int i = 8; i < 20; ++i) mgg.step(*resumed);
  ASSERT_EQ(resumed->population.size(), straight.population.size());
  for (std::size_t i = 0; i < straight.population.size(); ++i) {
    EXPECT_EQ(resumed->population[i].genomes, straight.population[i].genomes);
    EXPECT_EQ(resumed->population[i].fitness, straight.population[i].fitness);
  }
  EXPECT_EQ(resumed->evaluations, straight.evaluations);
  std::filesystem::remove(path);
}

TEST(Checkpoint, DamagedOrForeignFilesAreRejectedWithAReason) {
  const testing::ConeProblem p(8);
  const CandidateSites* sites[] = {&p.sites};
  WorkerPool pool(1);
  Mgg mgg({{&p.sites, p.model.get()}}, small_config(), pool);
  const auto state = *mgg.initialise();
  const std::string good = encode_checkpoint(state, 99);
  ASSERT_TRUE(decode_checkpoint(good, 99, sites, "c"));

  auto message = [&](const std::string& bytes, std::uint64_t fp) {
    const auto r = decode_checkpoint(bytes, fp, sites, "c");
    return r ? std::string("accepted") : std::string(r.status().c_str());
  };
  EXPECT_NE(message(good, 98).find("belongs to a run"), std::string::npos);
  std::string flipped = good;
  flipped[40] = static_cast<char>(flipped[40] ^ 0x10);
  EXPECT_NE(message(flipped, 99).find("checksum"), std::string::npos);
  for (std::size_t n : {std::size_t{0}, std::size_t{7}, std::size_t{30}, good.size() - 1})
    EXPECT_NE(message(good.substr(0, n), 99), "accepted") << "truncated to " << n;
  EXPECT_NE(message("not a checkpoint at all, but long enough", 99).find("header"), std::string::npos);

  // A well-formed file whose gene names a site this run does not have.
  MggState bad = state;
  bad.population[0].genomes[0][0].site = static_cast<std::uint32_t>(p.sites.sites.size() + 5);
  EXPECT_NE(message(encode_checkpoint(bad, 99), 99).find("site that does not exist"), std::string::npos);
  // A missing file names the file.
  const auto missing = read_checkpoint("/nonexistent/dir/x.ckpt", 99, sites);
  ASSERT_FALSE(missing);
  EXPECT_NE(std::string(missing.status().c_str()).find("/nonexistent/dir/x.ckpt"), std::string::npos);
}

}  // namespace
}  // namespace fabmark::placement
