// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/farm/local_runner.h"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/base/error.h"
#include "plugin/farm/process.h"
#include "plugin/farm/step_runner.h"

namespace hairsr::farm {

namespace fs = std::filesystem;

namespace {

/// Field 22 of /proc/PID/stat (start time in clock ticks since boot): with the pid it names
/// one process, so a recycled pid is not taken for the runner.
std::string startTimeOf(int pid) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
    std::string text;
    std::getline(in, text);
    const size_t close = text.rfind(')');
    if (close == std::string::npos) return "";
    std::istringstream rest(text.substr(close + 2));
    std::string field;
    for (int i = 3; i <= 22 && rest >> field; ++i) {
    }
    return field;
}

fs::path pidFile(const Plan& plan) { return plan.jobDir / "local.pid"; }

struct Node {
    const Shot* shot = nullptr;
    const Stage* stage = nullptr;
    const Step* step = nullptr;
    enum State { Waiting, Running, Done, Failed, Skipped } state = Waiting;
    ChildProcess child;
};

struct PidFileGuard {
    fs::path path;
    ~PidFileGuard() {
        std::error_code ec;
        fs::remove(path, ec);
    }
};

}  // namespace

int localRunnerPid(const Plan& plan) {
    std::ifstream in(pidFile(plan));
    int pid = 0;
    std::string start;
    if (!(in >> pid >> start) || pid <= 0) return 0;
    if (startTimeOf(pid) != start) return 0;
    return pid;
}

LocalRunSummary runLocal(const Plan& plan, int jobs, const std::function<void(const LocalEvent&)>& onEvent,
                         Progress* progress) {
    if (jobs < 1) throw ValueError("farm: -j must be >= 1");
    if (const int other = localRunnerPid(plan); other != 0 && other != int(::getpid()))
        throw ValueError(plan.jobDir.string() + ": a local run of this job folder is going on already (pid " +
                         std::to_string(other) + ")");
    writeFileAtomic(pidFile(plan), std::to_string(::getpid()) + " " + startTimeOf(::getpid()) + "\n");
    PidFileGuard guard{pidFile(plan)};

    auto emit = [&](LocalEvent::Kind k, const Step* s, std::string detail = {}) {
        if (onEvent) onEvent(LocalEvent{k, s, std::move(detail)});
    };
    std::vector<Node> nodes;
    for (const Shot& shot : plan.shots)
        for (const Stage& st : shot.stages)
            for (const Step& s : st.steps) {
                Node n;
                n.shot = &shot;
                n.stage = &st;
                n.step = &s;
                nodes.push_back(std::move(n));
            }
    LocalRunSummary sum;
    for (Node& n : nodes)
        if (stepDone(*n.step)) {
            n.state = Node::Done;
            ++sum.reused;
            emit(LocalEvent::Reused, n.step);
        }
    const int total = int(nodes.size());
    int finished = sum.reused;
    reportProgress(progress, "farm", finished, total);

    // Waiting: 0 not ready yet, 1 ready, -1 a stage it waits for failed.
    auto readiness = [&](const Node& n) {
        bool ready = true;
        for (const std::string& after : n.stage->after)
            for (const Node& d : nodes) {
                if (d.shot != n.shot || d.stage->name != after) continue;
                if (d.state == Node::Failed || d.state == Node::Skipped) return -1;
                if (d.state != Node::Done) ready = false;
            }
        return ready ? 1 : 0;
    };

    int running = 0;
    for (;;) {
        if (progress && progress->cancelled()) {
            for (Node& n : nodes)
                if (n.state == Node::Running) n.child.signal(SIGTERM);
            const auto killAt = std::chrono::steady_clock::now() + std::chrono::seconds(15);
            for (Node& n : nodes) {
                if (n.state != Node::Running) continue;
                ExitStatus es;
                while (!n.child.tryWait(es)) {
                    if (std::chrono::steady_clock::now() > killAt) n.child.signal(SIGKILL);
                    std::this_thread::sleep_for(std::chrono::milliseconds(50));
                }
                n.state = Node::Failed;
            }
            sum.cancelled = true;
            return sum;
        }
        bool changed = false;
        for (Node& n : nodes) {
            if (n.state != Node::Running) continue;
            ExitStatus es;
            if (!n.child.tryWait(es)) continue;
            --running;
            ++finished;
            changed = true;
            if (es.ok() && stepDone(*n.step)) {
                n.state = Node::Done;
                ++sum.done;
                emit(LocalEvent::Done, n.step);
            } else {
                n.state = Node::Failed;
                ++sum.failed;
                sum.failedSteps.push_back(n.step);
                StepState st;
                std::string why = es.describe();
                if (readStepState(*n.step, st) && !st.exit.empty())
                    why = "after " + std::to_string(st.attempt) + " attempt(s), last " + st.exit;
                emit(LocalEvent::Failed, n.step, why);
            }
            reportProgress(progress, "farm", finished, total);
        }
        for (Node& n : nodes) {
            if (n.state != Node::Waiting) continue;
            const int r = readiness(n);
            if (r < 0) {
                n.state = Node::Skipped;
                ++sum.skipped;
                ++finished;
                changed = true;
                emit(LocalEvent::Skipped, n.step, "a stage it waits for failed");
                continue;
            }
            if (r == 0 || running >= jobs) continue;
            const std::vector<std::string> argv = {plan.stepTool.string(), plan.jobDir.string(), n.shot->name,
                                                   n.stage->name, std::to_string(n.step->index)};
            fs::create_directories(n.step->log.parent_path());
            n.child = ChildProcess::start(argv, n.step->log);
            n.state = Node::Running;
            ++running;
            changed = true;
            emit(LocalEvent::Started, n.step);
        }
        if (running == 0 && !changed) {
            bool waiting = false;
            for (const Node& n : nodes) waiting = waiting || n.state == Node::Waiting;
            if (!waiting) break;
            // Waiting nodes with nothing running can only be waiting for failed stages,
            // which the loop above turns into skips; guard against a plan whose `after`
            // names a stage that does not exist.
            for (Node& n : nodes)
                if (n.state == Node::Waiting) {
                    n.state = Node::Skipped;
                    ++sum.skipped;
                    emit(LocalEvent::Skipped, n.step, "waits for a stage that never ran");
                }
            break;
        }
        if (!changed) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return sum;
}

}  // namespace hairsr::farm
