// Invariant checks (style.md, "Errors"): CHECK(cond) and CHECK_EQ/NE/LT/LE/GT/GE(a, b) state
// what the code relies on and, when it does not hold, name the expression, both values and
// file:line. A failed check throws CheckFailure, a RuntimeFailure, so main() reports it as
// "fatal: ..." with exit code 1 and, under mpirun, the rank aborts the job as for any other
// failure; a unit test can catch it. CHECKs cost a comparison: keep them out of the per-ray
// loops. DCHECK variants compile to nothing unless SET_DCHECK is defined (CMake defines it in a
// Debug or SET_SANITIZE build), so they may sit in hot paths.
#pragma once

#include <sstream>
#include <string>

#include "common/util/errors.h"

namespace setmpi {

class CheckFailure : public RuntimeFailure {
public:
    using RuntimeFailure::RuntimeFailure;
};

namespace check_detail {

[[noreturn]] inline void Fail(const char* file, int line, const std::string& what) {
    throw CheckFailure(std::string(file) + ":" + std::to_string(line) + ": check failed: " +
                       what);
}

// Printable as a number even when the operand is a char-sized integer.
template <class T>
auto Printable(const T& v) {
    if constexpr (std::is_same_v<T, char> || std::is_same_v<T, signed char> ||
                  std::is_same_v<T, unsigned char>) {
        return int(v);
    } else {
        return v;
    }
}

template <class A, class B>
[[noreturn]] void FailOp(const char* file, int line, const char* expr, const A& a,
                         const B& b) {
    std::ostringstream s;
    s << expr << " (" << Printable(a) << " vs. " << Printable(b) << ")";
    Fail(file, line, s.str());
}

}  // namespace check_detail
}  // namespace setmpi

#define SET_CHECK_OP_(a, op, b)                                                          \
    do {                                                                                 \
        const auto& setCheckA_ = (a);                                                    \
        const auto& setCheckB_ = (b);                                                    \
        if (!(setCheckA_ op setCheckB_)) {                                               \
            ::setmpi::check_detail::FailOp(__FILE__, __LINE__, #a " " #op " " #b,        \
                                           setCheckA_, setCheckB_);                      \
        }                                                                                \
    } while (false)

#define CHECK(cond)                                                                      \
    do {                                                                                 \
        if (!(cond)) ::setmpi::check_detail::Fail(__FILE__, __LINE__, #cond);            \
    } while (false)
#define CHECK_EQ(a, b) SET_CHECK_OP_(a, ==, b)
#define CHECK_NE(a, b) SET_CHECK_OP_(a, !=, b)
#define CHECK_LT(a, b) SET_CHECK_OP_(a, <, b)
#define CHECK_LE(a, b) SET_CHECK_OP_(a, <=, b)
#define CHECK_GT(a, b) SET_CHECK_OP_(a, >, b)
#define CHECK_GE(a, b) SET_CHECK_OP_(a, >=, b)

#ifdef SET_DCHECK
#define DCHECK(cond) CHECK(cond)
#define DCHECK_EQ(a, b) CHECK_EQ(a, b)
#define DCHECK_NE(a, b) CHECK_NE(a, b)
#define DCHECK_LT(a, b) CHECK_LT(a, b)
#define DCHECK_LE(a, b) CHECK_LE(a, b)
#define DCHECK_GT(a, b) CHECK_GT(a, b)
#define DCHECK_GE(a, b) CHECK_GE(a, b)
#else
// Not evaluated, but still parsed, so a DCHECK cannot rot in a Release build.
#define SET_DCHECK_OFF_(expr)     \
    do {                          \
        if (false) (void)(expr);  \
    } while (false)
#define DCHECK(cond) SET_DCHECK_OFF_(cond)
#define DCHECK_EQ(a, b) SET_DCHECK_OFF_((a) == (b))
#define DCHECK_NE(a, b) SET_DCHECK_OFF_((a) != (b))
#define DCHECK_LT(a, b) SET_DCHECK_OFF_((a) < (b))
#define DCHECK_LE(a, b) SET_DCHECK_OFF_((a) <= (b))
#define DCHECK_GT(a, b) SET_DCHECK_OFF_((a) > (b))
#define DCHECK_GE(a, b) SET_DCHECK_OFF_((a) >= (b))
#endif

// Whether DCHECKs are compiled in this build (a test can say what it expects).
namespace setmpi {
#ifdef SET_DCHECK
inline constexpr bool kDchecksOn = true;
#else
inline constexpr bool kDchecksOn = false;
#endif
}  // namespace setmpi
