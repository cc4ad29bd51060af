// SPDX-License-Identifier: GPL-3.0-or-later
// Progress output of the command-line tools, on stderr (stdout carries data only):
//   bar   a one-line bar redrawn in place (only sensible on a TTY)
//   plain one line per report, rate-limited
//   json  one JSON object per line, for hosts such as the Blender add-on:
//         {"event":"progress","stage":"sim","done":3,"total":48,"elapsed_s":1.2}
//         {"event":"warning","message":"...","count":1}
//         {"event":"stage","stage":"sim","seconds":2.5}
//         {"event":"done","ok":true,"output":"out.abc","seconds":12.0}
//   none  nothing but errors
//   auto  bar on a TTY, plain otherwise
// SIGINT/SIGTERM request cancellation; the running operation stops at its next check, the
// partial output is removed, and the tool exits 1.
#pragma once

#include <chrono>
#include <string>

#include "core/base/enum_names.h"
#include "core/base/progress.h"

namespace hairsr::cli {

enum class ProgressMode { Auto, Bar, Plain, Json, None };
inline constexpr EnumName<ProgressMode> kProgressModeNames[] = {
    {ProgressMode::Auto, "auto", "bar on a terminal, plain otherwise"},
    {ProgressMode::Bar, "bar", "one line redrawn in place"},
    {ProgressMode::Plain, "plain", "one line per report, rate-limited"},
    {ProgressMode::Json, "json", "one JSON object per line, for hosts (the Blender add-on, a farm)"},
    {ProgressMode::None, "none", "nothing but errors"},
};
/// Parses auto|bar|plain|json|none; throws ValueError otherwise.
inline ProgressMode parseProgressMode(const std::string& s) { return parseEnum(kProgressModeNames, s, "--progress"); }
/// "progress output: auto (...), bar (...), ..." for --help.
std::string progressModeList();

class CliProgress : public Progress {
public:
    explicit CliProgress(ProgressMode mode, bool quiet = false);
    ~CliProgress() override;

    void report(const std::string& stage, int64_t done, int64_t total) override;
    /// Per-stage timing line (json: a "stage" event; plain/bar: a line when verbose).
    void stageDone(const std::string& stage, double seconds);
    /// Final event (json mode) so hosts know the run ended and how.
    void finish(bool ok, const std::string& output, const std::string& error = "");
    /// An informational line on stderr (suppressed in json and none modes).
    void info(const std::string& line) override;
    ProgressMode mode() const { return mMode; }
    double elapsedSeconds() const;

    /// Installs SIGINT/SIGTERM handlers that call requestCancel() on this object.
    void installSignalHandlers();

protected:
    void onWarning(const std::string& message, int64_t count) override;

private:
    void clearBar();
    ProgressMode mMode;
    bool mQuiet;
    bool mBarShown = false;
    std::chrono::steady_clock::time_point mStart, mLast;
    std::string mLastStage;
};

/// JSON string escaping for hand-written JSON lines.
std::string jsonEscape(const std::string& s);

}  // namespace hairsr::cli
