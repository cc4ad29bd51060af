// SPDX-License-Identifier: GPL-3.0-or-later
// Options every tool and subcommand takes.
#include "plugin/cli/commands.h"

namespace hairsr::cli {

void addCommonOptions(CLI::App& cmd, GlobalOptions& g) {
    cmd.add_option("--threads", g.threads, "worker threads (0 = all cores)")->capture_default_str();
    cmd.add_option("--progress", g.progress, "auto, bar, plain, json or none")
        ->check(CLI::IsMember({"auto", "bar", "plain", "json", "none"}))
        ->capture_default_str();
    cmd.add_flag("-q,--quiet", g.quiet, "print nothing but errors");
    cmd.add_flag("-v,--verbose", g.verbose, "print more");
}

}  // namespace hairsr::cli
