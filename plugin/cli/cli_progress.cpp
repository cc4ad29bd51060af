// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/cli/cli_progress.h"

#include <csignal>
#include <cstdio>
#include <stdexcept>
#include <unistd.h>

namespace hairsr::cli {

namespace {
Progress* gSignalTarget = nullptr;
extern "C" void onSignal(int) {
    if (gSignalTarget) gSignalTarget->requestCancel();
}
}  // namespace

std::string progressModeList() {
    std::string s = "progress output on stderr:";
    for (const auto& m : kProgressModeNames) s += std::string(" ") + m.name + " (" + m.help + ")";
    return s;
}

std::string jsonEscape(const std::string& s) {
    std::string o;
    o.reserve(s.size() + 2);
    for (char c : s) {
        switch (c) {
        case '"': o += "\\\""; break;
        case '\\': o += "\\\\"; break;
        case '\n': o += "\\n"; break;
        case '\t': o += "\\t"; break;
        case '\r': o += "\\r"; break;
        default:
            if (static_cast<unsigned char>(c) < 0x20) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", c);
                o += buf;
            } else {
                o += c;
            }
        }
    }
    return o;
}

CliProgress::CliProgress(ProgressMode mode, bool quiet) : mMode(mode), mQuiet(quiet) {
    if (mMode == ProgressMode::Auto) mMode = ::isatty(2) ? ProgressMode::Bar : ProgressMode::Plain;
    if (quiet && mMode != ProgressMode::Json) mMode = ProgressMode::None;
    mStart = mLast = std::chrono::steady_clock::now();
}

CliProgress::~CliProgress() {
    clearBar();
    if (gSignalTarget == this) gSignalTarget = nullptr;
}

double CliProgress::elapsedSeconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - mStart).count();
}

void CliProgress::installSignalHandlers() {
    gSignalTarget = this;
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
}

void CliProgress::clearBar() {
    if (mBarShown) {
        std::fprintf(stderr, "\r\033[K");
        std::fflush(stderr);
        mBarShown = false;
    }
}

void CliProgress::report(const std::string& stage, int64_t done, int64_t total) {
    const auto now = std::chrono::steady_clock::now();
    const double sinceLast = std::chrono::duration<double>(now - mLast).count();
    const bool last = total > 0 && done >= total;
    const bool newStage = stage != mLastStage;
    switch (mMode) {
    case ProgressMode::Json:
        std::fprintf(stderr,
                     "{\"event\":\"progress\",\"stage\":\"%s\",\"done\":%lld,\"total\":%lld,\"elapsed_s\":%.3f}\n",
                     jsonEscape(stage).c_str(), (long long)done, (long long)total, elapsedSeconds());
        std::fflush(stderr);
        break;
    case ProgressMode::Plain:
        if (!(newStage || last || sinceLast >= 1.0)) return;
        std::fprintf(stderr, "hairsr: %s %lld/%lld (%.1f s)\n", stage.c_str(), (long long)done,
                     (long long)total, elapsedSeconds());
        break;
    case ProgressMode::Bar: {
        if (!(newStage || last || sinceLast >= 0.1)) return;
        const int width = 30;
        const double f = total > 0 ? double(done) / double(total) : 0.0;
        const int fill = int(f * width + 0.5);
        std::string bar(size_t(fill), '#');
        bar.resize(width, '.');
        std::fprintf(stderr, "\r\033[K%-8s [%s] %lld/%lld %5.1f s", stage.c_str(), bar.c_str(),
                     (long long)done, (long long)total, elapsedSeconds());
        std::fflush(stderr);
        mBarShown = true;
        if (last) {
            std::fprintf(stderr, "\n");
            mBarShown = false;
        }
        break;
    }
    default: return;
    }
    mLast = now;
    mLastStage = stage;
}

void CliProgress::stageDone(const std::string& stage, double seconds) {
    if (mMode == ProgressMode::Json)
        std::fprintf(stderr, "{\"event\":\"stage\",\"stage\":\"%s\",\"seconds\":%.4f}\n",
                     jsonEscape(stage).c_str(), seconds);
}

void CliProgress::finish(bool ok, const std::string& output, const std::string& error) {
    clearBar();
    if (mMode == ProgressMode::Json) {
        std::fprintf(stderr, "{\"event\":\"done\",\"ok\":%s,\"output\":\"%s\",\"seconds\":%.3f%s%s%s}\n",
                     ok ? "true" : "false", jsonEscape(output).c_str(), elapsedSeconds(),
                     error.empty() ? "" : ",\"error\":\"", jsonEscape(error).c_str(), error.empty() ? "" : "\"");
        std::fflush(stderr);
    }
}

void CliProgress::info(const std::string& line) {
    if (mMode == ProgressMode::Json || mMode == ProgressMode::None) return;
    clearBar();
    std::fprintf(stderr, "%s\n", line.c_str());
}

void CliProgress::onWarning(const std::string& message, int64_t count) {
    if (mMode == ProgressMode::Json) {
        std::fprintf(stderr, "{\"event\":\"warning\",\"message\":\"%s\",\"count\":%lld}\n",
                     jsonEscape(message).c_str(), (long long)count);
        return;
    }
    if (mMode == ProgressMode::None && mQuiet) return;
    clearBar();
    if (count == 1) std::fprintf(stderr, "hairsr: warning: %s\n", message.c_str());
    else std::fprintf(stderr, "hairsr: warning (x%lld): %s\n", (long long)count, message.c_str());
}

}  // namespace hairsr::cli
