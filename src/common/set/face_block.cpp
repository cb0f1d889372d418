#include "common/set/face_block.h"

#include <algorithm>
#include <cmath>

namespace setmpi {

QuantAxis MakeQuantAxis(float lo, float hi) {
    QuantAxis axis{lo, std::max(0.0f, (hi - lo) / float(kQuantMax)), 0.0f};
    // The division and the products round: widen the step until the last value reaches hi.
    while (axis.Value(kQuantMax) < hi) {
        axis.step = axis.step > 0.0f ? std::nextafter(axis.step, INFINITY) : std::nextafter(0.0f, 1.0f);
    }
    axis.inv = axis.step > 0.0f ? 1.0f / axis.step : 0.0f;
    return axis;
}

uint16_t QuantizeLow(const QuantAxis& axis, float x) {
    if (!(axis.Value(0) <= x)) return 0;  // below the span (held at its side)
    if (axis.Value(kQuantMax) <= x) return uint16_t(kQuantMax);
    // The greatest q with Value(q) <= x (Value is monotone in q; Value(0) <= x <
    // Value(kQuantMax)): from an estimate, a step or two at most, else by bisection.
    uint32_t q = uint32_t(std::clamp(std::floor((x - axis.lo) * axis.inv), 0.0f, float(kQuantMax)));
    for (int tries = 0; tries < 4; ++tries) {
        if (!(axis.Value(q) <= x)) {
            --q;  // q > 0, as Value(0) <= x
        } else if (axis.Value(q + 1) <= x) {
            ++q;  // q + 1 < kQuantMax, as Value(kQuantMax) > x
        } else {
            return uint16_t(q);
        }
    }
    uint32_t lo = 0, hi = kQuantMax;  // Value(lo) <= x < Value(hi)
    while (hi - lo > 1) {
        const uint32_t mid = lo + (hi - lo) / 2;
        if (axis.Value(mid) <= x) lo = mid; else hi = mid;
    }
    return uint16_t(lo);
}

uint16_t QuantizeHigh(const QuantAxis& axis, float x) {
    if (!(axis.Value(kQuantMax) >= x)) return uint16_t(kQuantMax);  // beyond the span
    if (axis.Value(0) >= x) return 0;
    // The least q with Value(q) >= x (Value(0) < x <= Value(kQuantMax)).
    uint32_t q = uint32_t(std::clamp(std::ceil((x - axis.lo) * axis.inv), 0.0f, float(kQuantMax)));
    for (int tries = 0; tries < 4; ++tries) {
        if (!(axis.Value(q) >= x)) {
            ++q;  // q < kQuantMax, as Value(kQuantMax) >= x
        } else if (axis.Value(q - 1) >= x) {
            --q;  // q - 1 > 0, as Value(0) < x
        } else {
            return uint16_t(q);
        }
    }
    uint32_t lo = 0, hi = kQuantMax;  // Value(lo) < x <= Value(hi)
    while (hi - lo > 1) {
        const uint32_t mid = lo + (hi - lo) / 2;
        if (axis.Value(mid) >= x) hi = mid; else lo = mid;
    }
    return uint16_t(hi);
}

}  // namespace setmpi
