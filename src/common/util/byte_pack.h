// Packing plain values and arrays into byte buffers for set-up messages and final
// reductions (the ray traffic itself uses the structs of dist/messages.h). Both classes have
// Fields(...): the packer puts the values given, the reader fills them in the same order, so a
// message's fields are listed once, in a template over the two (PackTotals, PackLayout).
#pragma once

#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <vector>

namespace setmpi {

class BytePacker {
public:
    template <typename T>
    void Put(const T& v) { PutArray(&v, 1); }
    template <typename T>
    void PutArray(const T* data, size_t n) {
        static_assert(std::is_trivially_copyable_v<T>);
        const size_t at = bytes.size();
        bytes.resize(at + n * sizeof(T));  // resize + memcpy: g++ 12 warns falsely on insert
        if (n) std::memcpy(bytes.data() + at, data, n * sizeof(T));
    }
    template <typename T>
    void PutVector(const std::vector<T>& v) {
        Put(uint64_t(v.size()));
        PutArray(v.data(), v.size());
    }
    template <typename... T>
    void Fields(const T&... v) { (Field(v), ...); }
    std::vector<char> bytes;

private:
    template <typename T>
    void Field(const T& v) { Put(v); }
    template <typename T>
    void Field(const std::vector<T>& v) { PutVector(v); }
};

class ByteReader {
public:
    explicit ByteReader(const std::vector<char>& bytes) : p_(bytes.data()), end_(bytes.data() + bytes.size()) {}
    template <typename T>
    T Get() {
        T v;
        GetArray(&v, 1);
        return v;
    }
    template <typename T>
    void GetArray(T* data, size_t n) {
        static_assert(std::is_trivially_copyable_v<T>);
        if (size_t(end_ - p_) < n * sizeof(T)) throw std::runtime_error("ByteReader: message too short");
        if (n) std::memcpy(data, p_, n * sizeof(T));
        p_ += n * sizeof(T);
    }
    template <typename T>
    std::vector<T> GetVector() {
        std::vector<T> v(size_t(Get<uint64_t>()));
        GetArray(v.data(), v.size());
        return v;
    }
    template <typename... T>
    void Fields(T&... v) { (Field(v), ...); }
    bool AtEnd() const { return p_ == end_; }

private:
    template <typename T>
    void Field(T& v) { v = Get<T>(); }
    template <typename T>
    void Field(std::vector<T>& v) { v = GetVector<T>(); }

    const char* p_;
    const char* end_;
};

}  // namespace setmpi
