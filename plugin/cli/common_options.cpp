// SPDX-License-Identifier: GPL-3.0-or-later
// Options every tool and subcommand takes, and the typed options several share.
#include "plugin/cli/commands.h"

#include "core/base/error.h"
#include "plugin/cli/cli_progress.h"

namespace hairsr::cli {

void addCommonOptions(CLI::App& cmd, GlobalOptions& g) {
    cmd.add_option("--threads", g.threads, "worker threads (0 = the scene's, else all cores); also LibTorch's")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    cmd.add_option("--progress", g.progress, progressModeList())
        ->check(CLI::IsMember(enumNames(kProgressModeNames)))
        ->capture_default_str();
    cmd.add_flag("-q,--quiet", g.quiet, "print nothing but errors");
    cmd.add_flag("-v,--verbose", g.verbose, "print more");
}

std::string methodHelp() {
    std::string s;
    for (const auto& m : kMethodNames) s += std::string("\n    ") + m.name + ": " + m.help;
    return s;
}

CLI::Option* addMethodOption(CLI::App& cmd, std::optional<Method>& method, const std::string& help) {
    return cmd
        .add_option_function<std::string>(
            "--method",
            [&method](const std::string& name) {
                try {
                    method = parseEnum(kMethodNames, name, "--method");
                } catch (const ValueError& e) {
                    throw CLI::ValidationError(e.what());
                }
            },
            help + ":" + methodHelp())
        ->type_name("METHOD");
}

CLI::Option* addFramesOption(CLI::App& cmd, std::optional<FrameRange>& frames, const std::string& help) {
    return cmd
        .add_option_function<std::string>(
            "--frames",
            [&frames](const std::string& text) {
                try {
                    frames = parseFrameRange(text, "--frames");
                } catch (const UsageError& e) {
                    throw CLI::ValidationError(e.what());
                }
            },
            help)
        ->type_name("A-B");
}

CLI::Option* addCacheFormatOption(CLI::App& cmd, CacheFormat& format) {
    std::string help = "the cache's Alembic back end:";
    for (const auto& f : kCacheFormatNames) help += std::string(" ") + f.name + " (" + f.help + ")";
    return cmd
        .add_option_function<std::string>(
            "--format",
            [&format](const std::string& name) {
                try {
                    format = parseEnum(kCacheFormatNames, name, "--format");
                } catch (const ValueError& e) {
                    throw CLI::ValidationError(e.what());
                }
            },
            help)
        ->type_name("FORMAT");
}

CLI::Option* addCachedWritesOption(CLI::App& cmd, bool& cachedWrites) {
    return cmd.add_flag("--cached-writes", cachedWrites,
                        "write the cache's samples through the page cache too (default: around it, with O_DIRECT, "
                        "where the file system allows; the file is the same)");
}

}  // namespace hairsr::cli
