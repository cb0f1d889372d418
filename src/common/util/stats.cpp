#include "common/util/stats.h"

#include "common/util/json_writer.h"

namespace setmpi {

const Stat* StatList::Find(std::string_view key) const {
    for (const Stat& s : stats_) {
        if (s.key == key) return &s;
    }
    return nullptr;
}

uint64_t StatList::Count(std::string_view key) const {
    const Stat* s = Find(key);
    if (!s) return 0;
    if (const uint64_t* n = std::get_if<uint64_t>(&s->value)) return *n;
    return uint64_t(std::get<double>(s->value));
}

double StatList::Measure(std::string_view key) const {
    const Stat* s = Find(key);
    if (!s) return 0;
    if (const double* x = std::get_if<double>(&s->value)) return *x;
    return double(std::get<uint64_t>(s->value));
}

void StatList::WriteFields(JsonWriter& w) const {
    std::string_view open;  // the nested object being written, if any
    for (const Stat& s : stats_) {
        const std::string_view key = s.key;
        const size_t slash = key.find('/');
        const std::string_view group = slash == key.npos ? std::string_view() : key.substr(0, slash);
        if (group != open) {
            if (!open.empty()) w.EndObject();
            if (!group.empty()) w.Key(group).BeginObject();
            open = group;
        }
        w.Key(slash == key.npos ? key : key.substr(slash + 1));
        std::visit([&](auto v) { w.Value(v); }, s.value);
    }
    if (!open.empty()) w.EndObject();
}

}  // namespace setmpi
