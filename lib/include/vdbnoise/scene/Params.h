#pragma once

/// @file Params.h
/// @brief Descriptions of parameters — key, accepted values, help — after FastNoise2's node
///        metadata: one description per parameter drives the scene reader and writer, validate()
///        and the CLI's options (see visitParams in Scene.h, and docs/CLI.md "Scene files").

#include "vdbnoise/Errors.h"

#include <string>

namespace vdbnoise {

/// The values a parameter accepts.
struct ParamRange {
    enum Kind {
        Any,          ///< any value of the type (integers: any int)
        Finite,       ///< finite
        Positive,     ///< finite and > 0
        NonNegative,  ///< finite and >= 0
        Closed,       ///< in [lo, hi]
        HalfOpen,     ///< in [lo, hi)
    };
    Kind kind = Any;
    double lo = 0, hi = 0;

    static constexpr ParamRange finite() { return {Finite}; }
    static constexpr ParamRange positive() { return {Positive}; }
    static constexpr ParamRange nonNegative() { return {NonNegative}; }
    static constexpr ParamRange closed(double lo, double hi) { return {Closed, lo, hi}; }
    static constexpr ParamRange halfOpen(double lo, double hi) { return {HalfOpen, lo, hi}; }
};

/// The description of one parameter. Its default is the initial value of its member in the
/// parameter struct (CloudParams{} etc.), so it is written once.
struct ParamInfo {
    /// Key in scene files; in messages with spaces for underscores ("detail frequency").
    const char* key;
    /// Accepted values (integers are read from scene files only inside a Closed range).
    ParamRange range;
    /// Help text of the CLI option.
    const char* help;
    /// CLI option names when not "--" + key with '-' for '_' (e.g. "-o,--output"); "" for a
    /// parameter the volume commands do not offer as an option of their own.
    const char* flag = nullptr;
    /// False for a setting left out of sceneToJson (the thread count: it changes no result).
    bool written = true;
};

/// The CLI option names of a parameter ("--detail-frequency"; "" when it has none).
std::string flagOf(const ParamInfo& info);

/// A parameter value outside its range: what() is "<key with spaces> <problem>", e.g.
/// "coverage must be in [0, 1], got 2"; the CLI puts its flag in place of the key.
class ParamError : public ValueError {
public:
    ParamError(const ParamInfo& info, const std::string& problem);

    /// The parameter's key and CLI option names (flagOf), and what is wrong with the value.
    const std::string& key() const { return mKey; }
    const std::string& flag() const { return mFlag; }
    const std::string& problem() const { return mProblem; }

private:
    std::string mKey, mFlag, mProblem;
};

/// Throws ParamError unless value is in info.range.
void checkRange(const ParamInfo& info, double value);

/// Throws ParamError unless value is in info.range ("must be in [lo, hi], got x").
void checkRange(const ParamInfo& info, long long value);

}  // namespace vdbnoise
