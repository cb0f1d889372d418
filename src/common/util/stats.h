// Named statistics (style.md, "Statistics"; in the spirit of pbrt-v4's util/stats.h). The hot
// loops count into plain structs of their own (TraceCounters, PuCounters, ...), which cost an
// increment and travel as plain data in the MPI reduction. A registry, a table of StatDef rows
// next to the code that reports a record, names each statistic and says how to read it from
// the record; Collect turns a record into a StatList, which the --stats JSON writes in table
// order and the summary reads by name. Adding a counter: the field and its increment where it
// is counted, and one row in the record's table.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

namespace setmpi {

class JsonWriter;

// A count, or a measure (seconds, a mean, a ratio): JSON writes the one as an integer, the
// other as a real, as the interface's statistics file has them.
using StatValue = std::variant<uint64_t, double>;

struct Stat {
    std::string key;  // the JSON key; "queues/input_max" is "input_max" in the object "queues"
    StatValue value;
};

// Statistics in the order they are reported.
class StatList {
public:
    void Add(std::string key, StatValue value) { stats_.push_back({std::move(key), value}); }
    const std::vector<Stat>& Entries() const { return stats_; }
    bool Has(std::string_view key) const { return Find(key) != nullptr; }
    // The named statistic as a count or as a measure (either kind converts); 0 when absent.
    uint64_t Count(std::string_view key) const;
    double Measure(std::string_view key) const;
    // Writes the statistics as fields of the open JSON object; consecutive keys with the same
    // "prefix/" share one nested object.
    void WriteFields(JsonWriter& w) const;

private:
    const Stat* Find(std::string_view key) const;
    std::vector<Stat> stats_;
};

// One row of a registry: a statistic of record R. `read` is a captureless lambda.
template <class R>
struct StatDef {
    const char* key;
    StatValue (*read)(const R&);
    bool everyRun = true;  // false: reported in a distributed run only
};

namespace stats_detail {
template <class T>
struct MemberOf;
template <class R, class V>
struct MemberOf<V R::*> {
    using Record = R;
};
template <auto M, auto... Ms, class R>
const auto& Follow(const R& r) {
    if constexpr (sizeof...(Ms) == 0) {
        return r.*M;
    } else {
        return Follow<Ms...>(r.*M);
    }
}
}  // namespace stats_detail

// A row's reader for a field of the record, or of a struct in it: ReadMember<&RankTotals::pu,
// &PuCounters::startRays> reads t.pu.startRays.
template <auto M, auto... Ms>
StatValue ReadMember(const typename stats_detail::MemberOf<decltype(M)>::Record& r) {
    const auto& v = stats_detail::Follow<M, Ms...>(r);
    if constexpr (std::is_integral_v<std::decay_t<decltype(v)>>) {
        return uint64_t(v);
    } else {
        return double(v);
    }
}

// The statistics of `record` that `defs` names, in their order (every run's only, unless
// `distributed`).
template <class R, size_t N>
StatList Collect(const StatDef<R> (&defs)[N], const R& record, bool distributed = true) {
    StatList list;
    for (const StatDef<R>& d : defs) {
        if (d.everyRun || distributed) list.Add(d.key, d.read(record));
    }
    return list;
}

}  // namespace setmpi
