#include "common/image/hits_io.h"

#include <bit>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "common/util/atomic_file.h"
#include "common/util/errors.h"

namespace setmpi {

namespace {

void PutU32(uint8_t* p, uint32_t v) {
    p[0] = static_cast<uint8_t>(v);
    p[1] = static_cast<uint8_t>(v >> 8);
    p[2] = static_cast<uint8_t>(v >> 16);
    p[3] = static_cast<uint8_t>(v >> 24);
}

uint32_t GetU32(const uint8_t* p) {
    return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
           static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24;
}

// Records are encoded a block of rays at a time to bound the buffer.
constexpr std::size_t kBlockRecords = 1 << 16;

}  // namespace

HitMap::HitMap(int width, int height) : width(width), height(height) {
    ids.assign(Size(), -1);
    t.assign(Size(), kInf);
}

void HitMap::Set(int x, int y, const Hit& hit) {
    const std::size_t i = Index(x, y);
    ids[i] = hit.Valid() ? hit.primId : -1;
    t[i] = hit.Valid() ? hit.t : kInf;
}

void WriteHits(const std::string& path, const HitMap& hits) {
    if (hits.width <= 0 || hits.height <= 0 || hits.ids.size() != hits.Size() ||
        hits.t.size() != hits.Size())
        throw RuntimeFailure(path + ": hit map of " + std::to_string(hits.width) + "x" +
                             std::to_string(hits.height) + " holds " +
                             std::to_string(hits.ids.size()) + " ids and " +
                             std::to_string(hits.t.size()) + " distances");
    AtomicFile file(path);
    std::ofstream os(file.TempPath(), std::ios::binary | std::ios::trunc);
    if (!os)
        throw RuntimeFailure(path + ": cannot open '" + file.TempPath() +
                             "' for writing: " + std::strerror(errno));

    uint8_t header[kHitsHeaderBytes];
    std::memcpy(header, "HITS", 4);
    PutU32(header + 4, static_cast<uint32_t>(kHitsVersion));
    PutU32(header + 8, static_cast<uint32_t>(hits.width));
    PutU32(header + 12, static_cast<uint32_t>(hits.height));
    os.write(reinterpret_cast<const char*>(header), sizeof header);

    std::vector<uint8_t> block(std::min(hits.Size(), kBlockRecords) * kHitsRecordBytes);
    for (std::size_t start = 0; start < hits.Size() && os; start += kBlockRecords) {
        const std::size_t n = std::min(kBlockRecords, hits.Size() - start);
        for (std::size_t k = 0; k < n; ++k) {
            PutU32(block.data() + k * kHitsRecordBytes,
                   static_cast<uint32_t>(hits.ids[start + k]));
            PutU32(block.data() + k * kHitsRecordBytes + 4,
                   std::bit_cast<uint32_t>(hits.t[start + k]));
        }
        os.write(reinterpret_cast<const char*>(block.data()),
                 static_cast<std::streamsize>(n * kHitsRecordBytes));
    }
    os.close();
    if (os.fail())
        throw RuntimeFailure(path + ": cannot write the hit map: " + std::strerror(errno));
    file.Commit();
}

HitMap ReadHits(const std::string& path) {
    std::ifstream is(path, std::ios::binary);
    if (!is) throw InputError(path, 0, std::string("cannot open: ") + std::strerror(errno));
    is.seekg(0, std::ios::end);
    const std::streamoff size = is.tellg();
    is.seekg(0, std::ios::beg);
    if (!is || size < 0) throw InputError(path, 0, "cannot determine the file size");

    uint8_t header[kHitsHeaderBytes];
    if (static_cast<std::size_t>(size) < kHitsHeaderBytes ||
        !is.read(reinterpret_cast<char*>(header), sizeof header))
        throw InputError(path, 0,
                         "not a hits file: " + std::to_string(size) +
                             " bytes, shorter than the 16-byte header");
    if (std::memcmp(header, "HITS", 4) != 0)
        throw InputError(path, 0, "not a hits file: the first 4 bytes are not \"HITS\"");
    const int32_t version = static_cast<int32_t>(GetU32(header + 4));
    if (version != kHitsVersion)
        throw InputError(path, 0,
                         "hits file version " + std::to_string(version) + ", expected 1");
    const int32_t width = static_cast<int32_t>(GetU32(header + 8));
    const int32_t height = static_cast<int32_t>(GetU32(header + 12));
    if (width <= 0 || height <= 0)
        throw InputError(path, 0,
                         "impossible ray grid " + std::to_string(width) + "x" +
                             std::to_string(height));
    const uint64_t records = static_cast<uint64_t>(width) * static_cast<uint64_t>(height);
    // Compared as a record count: 16 + 8 * records could overflow for a forged header.
    const uint64_t payload = static_cast<uint64_t>(size) - kHitsHeaderBytes;
    if (payload % kHitsRecordBytes != 0 || payload / kHitsRecordBytes != records)
        throw InputError(path, 0,
                         "hits file of " + std::to_string(size) + " bytes, expected 16 + 8 * " +
                             std::to_string(records) + " for a " + std::to_string(width) + "x" +
                             std::to_string(height) + " grid (truncated or trailing data?)");

    HitMap hits;
    hits.width = width;
    hits.height = height;
    hits.ids.resize(records);
    hits.t.resize(records);
    std::vector<uint8_t> block(std::min<uint64_t>(records, kBlockRecords) * kHitsRecordBytes);
    for (std::size_t start = 0; start < records; start += kBlockRecords) {
        const std::size_t n = std::min<std::size_t>(kBlockRecords, records - start);
        if (!is.read(reinterpret_cast<char*>(block.data()),
                     static_cast<std::streamsize>(n * kHitsRecordBytes)))
            throw InputError(path, 0, "read error in the records");
        for (std::size_t k = 0; k < n; ++k) {
            hits.ids[start + k] =
                static_cast<int32_t>(GetU32(block.data() + k * kHitsRecordBytes));
            hits.t[start + k] =
                std::bit_cast<float>(GetU32(block.data() + k * kHitsRecordBytes + 4));
        }
    }
    return hits;
}

}  // namespace setmpi
