#include "app/scene_exchange.h"

#include <chrono>
#include <string>

#include "comm/mpi_session.h"
#include "common/util/byte_pack.h"
#include "common/util/errors.h"
#include "dist/scene_transfer.h"

namespace setmpi {

PreparedScene ShareScene(const SceneSettings& settings, int rank) {
    enum : uint8_t { kScene = 0, kBadInput = 1 };
    std::vector<char> bytes;
    PreparedScene prepared;
    if (rank == 0) {
        BytePacker p;
        try {
            prepared = PrepareScene(settings);
        } catch (const std::runtime_error& e) {
            const bool badInput = dynamic_cast<const InputError*>(&e) != nullptr ||
                                  dynamic_cast<const UsageError*>(&e) != nullptr;
            if (!badInput) throw;  // main aborts the whole job on anything else
            p.Put(uint8_t(kBadInput));
            const std::string what = e.what();
            p.PutVector(std::vector<char>(what.begin(), what.end()));
            BroadcastBytes(p.bytes, 0);
            throw;
        }
        p.Put(uint8_t(kScene));
        p.Put(prepared.loadSeconds);
        p.Put(prepared.buildSeconds);
        p.PutVector(PackScene(prepared.scene));
        BroadcastBytes(p.bytes, 0);
        return prepared;
    }
    BroadcastBytes(bytes, 0);
    ByteReader r(bytes);
    if (r.Get<uint8_t>() == kBadInput) {
        const std::vector<char> what = r.GetVector<char>();
        throw UsageError(std::string(what.begin(), what.end()));
    }
    prepared.loadSeconds = r.Get<double>();
    prepared.buildSeconds = r.Get<double>();
    prepared.scene = UnpackScene(r.GetVector<char>());
    return prepared;
}

}  // namespace setmpi
