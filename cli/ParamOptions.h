#pragma once

/// @file ParamOptions.h
/// @brief CLI options from the parameter tables (visitParams in scene/Scene.h): one option per
///        parameter, named by flagOf, with its help text and its current value as the default.

#include "vdbnoise/scene/Scene.h"

#include <CLI/CLI.hpp>

#include <cmath>
#include <string>
#include <type_traits>

namespace vdbnoise::cli {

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
