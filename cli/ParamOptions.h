#pragma once

/// @file ParamOptions.h
/// @brief CLI options from the parameter tables (visitParams in scene/Scene.h): one option per
///        parameter, named by flagOf, with its help text and its current value as the default.

#include "vdbnoise/scene/Scene.h"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <type_traits>

namespace vdbnoise::cli {

/// "X,Y,Z" with %g.
inline std::string formatVector(const glm::dvec3& v)
{
    char text[96];
    std::snprintf(text, sizeof text, "%g,%g,%g", v.x, v.y, v.z);
    return text;
}

/// Parses "X,Y,Z" (three finite numbers); returns an error message, empty when it parsed.
inline std::string parseVector(const std::string& text, glm::dvec3& out)
{
    const std::string bad = "must be X,Y,Z (three finite numbers), got '" + text + "'";
    size_t start = 0;
    for (int a = 0; a < 3; ++a) {
        const size_t end = a < 2 ? text.find(',', start) : text.size();
        if (end == std::string::npos) return bad;
        const std::string part = text.substr(start, end - start);
        char* stop = nullptr;
        const double x = std::strtod(part.c_str(), &stop);
        if (part.empty() || stop != part.c_str() + part.size() || !std::isfinite(x)) return bad;
        out[a] = x;
        start = end + 1;
    }
    return std::string();
}

/// Adds an option for each visited parameter to a command. Named parameters (shapes, noises,
/// compressions, ...) take their names; a wrong one fails parsing with the library's message.
class OptionBinder {
public:
    explicit OptionBinder(CLI::App& cmd) : mCmd(cmd) {}

    /// Binds only the parameter with this key, under flag (for an option a command adds alone).
    OptionBinder(CLI::App& cmd, const char* onlyKey, std::string flag)
        : mCmd(cmd), mOnly(onlyKey), mFlag(std::move(flag))
    {}

    void operator()(const ParamInfo& info, bool& value)
    {
        const std::string flag = flagFor(info);
        if (!flag.empty()) mCmd.add_flag(flag, value, info.help);
    }

    /// Levels as "A-B" (or "A"); a bad range fails parsing with the library's message.
    void operator()(const ParamInfo& info, LodLevels& value)
    {
        const std::string flag = flagFor(info);
        if (flag.empty()) return;
        CLI::Validator range(
            [](std::string& text) {
                try {
                    parseLodLevels(text);
                } catch (const ValueError& e) {
                    return std::string(e.what());
                }
                return std::string();
            },
            "");
        mCmd.add_option_function<std::string>(
                flag, [&value](const std::string& text) { value = parseLodLevels(text); },
                info.help)
            ->check(range)
            ->type_name("A-B");
    }

    void operator()(const ParamInfo& info, glm::dvec3& value)
    {
        const std::string flag = flagFor(info);
        if (flag.empty()) return;
        CLI::Validator vector(
            [](std::string& text) {
                glm::dvec3 v;
                return parseVector(text, v);
            },
            "");
        mCmd.add_option_function<std::string>(
                flag, [&value](const std::string& text) { parseVector(text, value); }, info.help)
            ->check(vector)
            ->type_name("X,Y,Z")
            ->default_str(formatVector(value));
    }

    template <typename T>
    void operator()(const ParamInfo& info, T& value)
    {
        const std::string flag = flagFor(info);
        if (flag.empty()) return;
        if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, std::string>) {
            CLI::Option* option = mCmd.add_option(flag, value, info.help);
            // NaN means "not given" (a field's --low and --high): no default to show.
            if constexpr (std::is_floating_point_v<T>) {
                if (std::isnan(value)) return;
            }
            option->capture_default_str();
        } else {
            CLI::Validator known(
                [](std::string& name) {
                    T parsed{};
                    try {
                        parseParam(name, parsed);
                    } catch (const ValueError& e) {
                        return std::string(e.what());
                    }
                    return std::string();
                },
                "");
            mCmd.add_option_function<std::string>(
                    flag, [&value](const std::string& name) { parseParam(name, value); }, info.help)
                ->check(known)
                ->type_name("TEXT")
                ->default_str(paramName(value));
        }
    }

private:
    std::string flagFor(const ParamInfo& info) const
    {
        if (mOnly) return std::string(info.key) == mOnly ? mFlag : std::string();
        return flagOf(info);
    }

    CLI::App& mCmd;
    const char* mOnly = nullptr;
    std::string mFlag;
};

}  // namespace vdbnoise::cli
