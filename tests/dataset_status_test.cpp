// Where a dataset run stands (dataset_status.h) and how much of it is seed noise
// (dataset_stability.h), on the small spec of dataset_test_util.h.
#include <gtest/gtest.h>

#include "dataset_test_util.h"
#include "il/core/error.h"
#include "il/core/folder_lock.h"
#include "il/scenes/dataset_stability.h"
#include "il/scenes/dataset_status.h"

namespace il::scenes {
namespace {

using namespace dataset_tests;
namespace fs = std::filesystem;

TEST(DatasetStatus, CountsWhatAShardHoldsWhileItRuns) {
  EXPECT_EQ(shardItemCount(6, 0, 4), 2u);  // ordinals 0, 4
  EXPECT_EQ(shardItemCount(6, 3, 4), 1u);  // 3
  EXPECT_EQ(shardItemCount(2, 3, 4), 0u);
  EXPECT_EQ(shardItemCount(7, 0, 1), 7u);
  const DatasetSpec spec = smallSpec();
  const fs::path dir = kDir / "status";
  fs::remove_all(dir);
  // Not started: every item of the shard remains.
  const ShardStatus before = readShardStatus(dir, 1, 2, 6);
  EXPECT_EQ(before.expected, 3u);
  EXPECT_EQ(before.remaining(), 3u);
  EXPECT_FALSE(before.writer);
  EXPECT_THROW(readShardStatus(dir), IoError);  // no dataset.json to describe it
  // Killed after one item of shard 1/2: one done and timed, two remaining.
  struct Killed {};
  EXPECT_THROW(run(spec, dir, ShardSpec{1, 2},
                   [](const ItemRecord&, std::size_t finished, std::size_t) {
                     if (finished == 1) throw Killed{};
                   }),
               Killed);
  ShardStatus mid = readShardStatus(dir);
  EXPECT_EQ(mid.index, 1u);
  EXPECT_EQ(mid.count, 2u);
  EXPECT_EQ(mid.done, 1u);
  EXPECT_EQ(mid.remaining(), 2u);
  EXPECT_EQ(mid.items_timed, 1u);
  EXPECT_GT(meanItemSeconds({mid}), 0.0);
  EXPECT_THROW(readShardStatus(dir, 0, 2, 6), ConfigError);  // it is shard 1, not 0
  EXPECT_THROW(readShardStatus(dir, 1, 2, 7), ConfigError);  // of 6 items, not 7
  {
    const FolderLock lock(dir, "test writer");
    ASSERT_TRUE(readShardStatus(dir).writer);
    EXPECT_NE(readShardStatus(dir).writer->find("test writer"), std::string::npos);
  }
  run(spec, dir, ShardSpec{1, 2});
  EXPECT_TRUE(readShardStatus(dir).complete());
  EXPECT_EQ(readShardStatus(dir).done, 3u);
}

TEST(DatasetStability, ReRunsASampleWithAnotherSeed) {
  const fs::path& ref = referenceRun();
  const DatasetSpec spec = smallSpec();
  const StabilityReport r = measureStability(spec, ref, 3);
  ASSERT_EQ(r.items.size(), 3u);
  EXPECT_EQ(r.items[0].item, datasetItems(spec)[0].id);  // evenly: items 0, 2, 4
  EXPECT_EQ(r.items[1].item, datasetItems(spec)[2].id);
  for (const auto& item : r.items) EXPECT_GT(item.distance, 0.0) << item.item;  // a new seed
  EXPECT_GT(r.within_class_mean, 0.0);
  EXPECT_NEAR(r.figure, r.mean_seed_distance / r.within_class_mean, 1e-12);
  EXPECT_EQ(measureStability(spec, ref, 3).figure, r.figure);  // deterministic
  EXPECT_THROW(measureStability(spec, ref, 0), ConfigError);
  EXPECT_THROW(measureStability(spec, ref, 7), ConfigError);
}

}  // namespace
}  // namespace il::scenes
