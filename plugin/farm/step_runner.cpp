// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/farm/step_runner.h"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/base/error.h"
#include "plugin/farm/process.h"

namespace hairsr::farm {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string hostName() {
    char buf[256] = {0};
    if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
    return buf;
}

/// The Slurm job this process runs in ("123_4" for an array task), empty outside Slurm.
std::string slurmJob() {
    const char* array = std::getenv("SLURM_ARRAY_JOB_ID");
    const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
    if (array && task) return std::string(array) + "_" + task;
    const char* job = std::getenv("SLURM_JOB_ID");
    return job ? job : "";
}

void appendLog(const fs::path& log, const std::string& text) {
    std::ofstream o(log, std::ios::app | std::ios::binary);
    o << text;
    if (!o) throw IoError(log.string() + ": cannot append to the step log");
}

}  // namespace

bool readStepState(const Step& step, StepState& s) {
    std::error_code ec;
    if (!fs::is_regular_file(step.state, ec)) return false;
    try {
        const json j = json::parse(readFile(step.state));
        s.state = j.at("state").get<std::string>();
        s.attempt = j.at("attempt").get<int>();
        s.attempts = j.at("attempts").get<int>();
        s.exit = j.value("exit", "");
        s.host = j.value("host", "");
        s.job = j.value("job", "");
        s.started = j.value("started", "");
        s.finished = j.value("finished", "");
        s.seconds = j.value("seconds", 0.0);
    } catch (const json::exception& e) {
        throw FormatError(step.state.string() + ": damaged step state: " + e.what());
    }
    return true;
}

void writeStepState(const Step& step, const StepState& s) {
    const json j = {{"step", step.id()},     {"state", s.state},       {"attempt", s.attempt},
                    {"attempts", s.attempts}, {"exit", s.exit},         {"host", s.host},
                    {"job", s.job},           {"started", s.started},   {"finished", s.finished},
                    {"seconds", s.seconds},   {"log", step.log.string()}, {"output", step.output.string()}};
    writeFileAtomic(step.state, j.dump(2) + "\n");
}

bool stepDone(const Step& step) {
    StepState s;
    std::error_code ec;
    return readStepState(step, s) && s.state == "done" && fs::is_regular_file(step.output, ec);
}

StepResult runStep(const Plan& plan, const Step& step, Progress* progress) {
    StepState st;
    st.attempts = 1 + plan.retries;
    st.host = hostName();
    st.job = slurmJob();
    fs::create_directories(step.log.parent_path());
    fs::create_directories(step.state.parent_path());
    std::error_code ec;
    for (st.attempt = 1; st.attempt <= st.attempts; ++st.attempt) {
        st.state = "running";
        st.started = localTimeNow();
        st.finished.clear();
        st.exit.clear();
        writeStepState(step, st);
        appendLog(step.log, "==== hairsr farm: " + step.id() + " attempt " + std::to_string(st.attempt) + " of " +
                                std::to_string(st.attempts) + " on " + st.host +
                                (st.job.empty() ? "" : " (slurm job " + st.job + ")") + " at " + st.started +
                                "\n$ " + commandLine(step.argv) + "\n");
        const auto t0 = std::chrono::steady_clock::now();
        ExitStatus es;
        bool cancelled = false;
        try {
            ChildProcess child = ChildProcess::start(step.argv, step.log);
            auto killAt = std::chrono::steady_clock::time_point::max();
            while (!child.tryWait(es)) {
                if (!cancelled && progress && progress->cancelled()) {
                    cancelled = true;
                    child.signal(SIGTERM);
                    killAt = std::chrono::steady_clock::now() + std::chrono::seconds(10);
                }
                if (std::chrono::steady_clock::now() > killAt) child.signal(SIGKILL);
                std::this_thread::sleep_for(std::chrono::milliseconds(50));
            }
        } catch (const IoError& e) {
            // The program could not be started: an attempt that failed (a missing tool on
            // one node is worth a retry elsewhere only through resume, but it is logged).
            appendLog(step.log, std::string("hairsr farm: ") + e.what() + "\n");
            es.code = 127;
        }
        // A scheduler that cancels a job signals every process of it at once: the tool may
        // end (killed, or exiting 1 after its own clean cancel) before this process sees its
        // signal. Give that signal a moment to arrive before calling the attempt a failure
        // worth a retry.
        if (!cancelled && progress && !es.ok()) {
            const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
            while (!progress->cancelled() && std::chrono::steady_clock::now() < until)
                std::this_thread::sleep_for(std::chrono::milliseconds(20));
            cancelled = progress->cancelled();
        }
        st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        st.finished = localTimeNow();
        st.exit = es.describe();
        const bool produced = fs::is_regular_file(step.output, ec);
        std::string verdict;
        if (cancelled) {
            st.state = "cancelled";
            verdict = "cancelled";
        } else if (es.ok() && produced) {
            st.state = "done";
            verdict = "done";
        } else {
            st.state = "failed";
            verdict = es.ok() ? "failed: exit 0 but no output " + step.output.string() : "failed: " + st.exit;
        }
        char secs[32];
        std::snprintf(secs, sizeof secs, "%.2f", st.seconds);
        appendLog(step.log, "==== " + step.id() + " attempt " + std::to_string(st.attempt) + ": " + verdict + " after " +
                                secs + " s\n");
        writeStepState(step, st);
        if (st.state == "done") return StepResult::Done;
        if (st.state == "cancelled") return StepResult::Cancelled;
    }
    return StepResult::Failed;
}

}  // namespace hairsr::farm
