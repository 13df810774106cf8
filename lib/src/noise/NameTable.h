#pragma once

// Tables of enum values and their names, and the lookups both ways (noise types in Noise.cc,
// Worley features and metrics in Worley.cc, compressions in Io.cc, NanoVDB types in Nano.cc, the
// scene's named parameters in Params.cc). Private to lib/src.

#include "vdbnoise/Errors.h"

#include <cctype>
#include <cstddef>
#include <string>

namespace vdbnoise::detail {

template <typename E>
struct NamedValue {
    E value;
    const char* name;
};

/// The name of value in table, or "unknown".
template <typename E, std::size_t N>
const char* nameOf(const NamedValue<E> (&table)[N], E value)
{
    for (const auto& n : table)
        if (n.value == value) return n.name;
    return "unknown";
}

inline bool equalsIgnoringCase(const std::string& a, const char* b)
{
    std::size_t i = 0;
    for (; i < a.size() && b[i] != '\0'; ++i) {
        if (std::tolower(static_cast<unsigned char>(a[i])) !=
            std::tolower(static_cast<unsigned char>(b[i]))) {
            return false;
        }
    }
    return i == a.size() && b[i] == '\0';
}

/// The value named name (ignoring ASCII case if asked); otherwise throws ValueError
/// "unknown <what> '<name>' (valid: <every name>)".
template <typename E, std::size_t N>
E valueNamed(const NamedValue<E> (&table)[N], const std::string& name, const char* what,
             bool ignoreCase)
{
    std::string valid;
    for (const auto& n : table) {
        if (ignoreCase ? equalsIgnoringCase(name, n.name) : name == n.name) return n.value;
        valid += (valid.empty() ? "" : ", ") + std::string(n.name);
    }
    throw ValueError("unknown " + std::string(what) + " '" + name + "' (valid: " + valid + ")");
}

}  // namespace vdbnoise::detail
