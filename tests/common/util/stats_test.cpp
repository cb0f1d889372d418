// The statistics registry: rows read a record's fields (through member pointers or lambdas),
// Collect keeps their order, StatList writes nested JSON and answers by name.
#include "common/util/stats.h"

#include <gtest/gtest.h>

#include "common/util/json_writer.h"

namespace setmpi {
namespace {

struct Inner {
    uint32_t hits = 0;
    double seconds = 0;
};
struct Record {
    uint64_t rays = 0;
    Inner inner;
};

const StatDef<Record> kDefs[] = {
    {"rays", ReadMember<&Record::rays>},
    {"inner/hits", ReadMember<&Record::inner, &Inner::hits>, false},
    {"inner/seconds", ReadMember<&Record::inner, &Inner::seconds>, false},
    {"twice", [](const Record& r) -> StatValue { return 2 * r.rays; }},
};

TEST(Stats, CollectReadsTheRowsInOrder) {
    Record r;
    r.rays = 5;
    r.inner.hits = 3;
    r.inner.seconds = 0.5;
    const StatList all = Collect(kDefs, r);
    ASSERT_EQ(all.Entries().size(), 4u);
    EXPECT_EQ(all.Entries()[1].key, "inner/hits");
    EXPECT_EQ(all.Count("rays"), 5u);
    EXPECT_EQ(all.Count("inner/hits"), 3u);
    EXPECT_EQ(all.Measure("inner/seconds"), 0.5);
    EXPECT_EQ(all.Count("twice"), 10u);
    EXPECT_EQ(all.Count("absent"), 0u);
    EXPECT_TRUE(std::holds_alternative<uint64_t>(all.Entries()[1].value));  // a count
    const StatList everyRun = Collect(kDefs, r, false);
    ASSERT_EQ(everyRun.Entries().size(), 2u);
    EXPECT_EQ(everyRun.Entries()[1].key, "twice");
}

TEST(Stats, WriteFieldsNestsByPrefix) {
    Record r;
    r.rays = 5;
    r.inner.hits = 3;
    r.inner.seconds = 0.5;
    JsonWriter w(false);
    w.BeginObject();
    Collect(kDefs, r).WriteFields(w);
    w.EndObject();
    EXPECT_EQ(w.Str(), R"({"rays":5,"inner":{"hits":3,"seconds":0.5},"twice":10})");
}

}  // namespace
}  // namespace setmpi
