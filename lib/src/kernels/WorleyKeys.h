#pragma once

// Distance keys of the exact Worley searches (Worley.cc per point, WorleyLeaf.cc per leaf): the
// metric of a displacement, squared for Euclidean so the loops have no sqrt. Each key is
// non-decreasing in every |component|, also in floating point (rounding is monotone and the
// evaluation order is fixed), which is all the searches' pruning relies on. Private to lib/src.

#include "vdbnoise/noise/Worley.h"

#include <algorithm>
#include <cmath>

namespace vdbnoise::detail {

template <WorleyMetric M>
inline double distanceKey(double x, double y, double z)
{
    if constexpr (M == WorleyMetric::Euclidean) {
        return x * x + y * y + z * z;
    } else if constexpr (M == WorleyMetric::Manhattan) {
        return std::fabs(x) + std::fabs(y) + std::fabs(z);
    } else {
        return std::max(std::fabs(x), std::max(std::fabs(y), std::fabs(z)));
    }
}

/// The distance a key stands for.
template <WorleyMetric M>
inline double distanceFromKey(double key)
{
    if constexpr (M == WorleyMetric::Euclidean) {
        return std::sqrt(key);
    } else {
        return key;
    }
}

}  // namespace vdbnoise::detail
