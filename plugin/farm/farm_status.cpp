// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/farm/farm_status.h"

#include <signal.h>

#include <map>

#include "core/base/error.h"
#include "plugin/farm/local_runner.h"

namespace hairsr::farm {

namespace fs = std::filesystem;

const char* phaseName(StepPhase p) {
    switch (p) {
    case StepPhase::Done: return "done";
    case StepPhase::Running: return "running";
    case StepPhase::Pending: return "pending";
    case StepPhase::Failed: return "failed";
    case StepPhase::Cancelled: return "cancelled";
    case StepPhase::NotRun: return "not run";
    }
    return "?";
}

int ShotStatus::count(const std::string& stage, StepPhase phase) const {
    int n = 0;
    for (const StepStatus& s : steps) n += s.step->stage == stage && s.phase == phase;
    return n;
}

int ShotStatus::total(const std::string& stage) const {
    int n = 0;
    for (const StepStatus& s : steps) n += s.step->stage == stage;
    return n;
}

int JobStatus::active() const {
    int n = 0;
    for (const ShotStatus& s : shots)
        for (const StepStatus& x : s.steps) n += x.phase == StepPhase::Running || x.phase == StepPhase::Pending;
    return n;
}

bool JobStatus::complete() const {
    for (const ShotStatus& s : shots)
        if (!s.merged) return false;
    return true;
}

JobStatus jobStatus(const Plan& plan, const SlurmClients& clients) {
    JobStatus js;
    js.localRunner = localRunnerPid(plan);
    const std::vector<Submission> subs = loadSubmissions(plan);
    std::map<std::string, std::string> latest;  // step id -> task id of its last submission
    std::vector<std::string> ids;
    for (const Submission& s : subs) {
        ids.push_back(s.jobId);
        for (int i : s.indices) latest[s.shot + "/" + s.stage + "/" + std::to_string(i)] = s.taskId(i);
    }
    SchedulerView view;
    if (!ids.empty()) {
        view = querySlurm(ids, clients);
        js.schedulerError = view.error;
    }
    for (const Shot& shot : plan.shots) {
        ShotStatus ss;
        ss.shot = &shot;
        for (const Stage& stage : shot.stages)
            for (const Step& step : stage.steps) {
                StepStatus st;
                st.step = &step;
                StepState file;
                const bool hasFile = readStepState(step, file);
                st.attempt = file.attempt;
                st.attempts = file.attempts;
                if (auto it = latest.find(step.id()); it != latest.end()) st.job = it->second;
                const SchedulerRecord* rec = nullptr;
                if (!st.job.empty())
                    if (auto it = view.tasks.find(st.job); it != view.tasks.end()) rec = &it->second;
                std::error_code ec;
                if (hasFile && file.state == "done" && fs::is_regular_file(step.output, ec)) {
                    st.phase = StepPhase::Done;
                } else if (rec && rec->active()) {
                    st.phase = rec->state == "PENDING" ? StepPhase::Pending : StepPhase::Running;
                    st.detail = rec->state + (rec->reason.empty() || rec->reason == "None" ? "" : " (" + rec->reason + ")");
                    if (st.phase == StepPhase::Running && hasFile && file.state == "running")
                        st.detail += ", attempt " + std::to_string(file.attempt) + " of " + std::to_string(file.attempts);
                } else if (rec && rec->state != "COMPLETED" && rec->state != "CANCELLED" && rec->state != "FAILED") {
                    // The scheduler ended it (time limit, memory, node failure, ...), whatever
                    // the step could still write.
                    st.phase = StepPhase::Failed;
                    st.detail = rec->state + (rec->reason.empty() || rec->reason == "None" ? "" : " (" + rec->reason + ")") +
                                (rec->exitCode.empty() || rec->exitCode == "0:0" ? "" : ", exit " + rec->exitCode) +
                                (hasFile ? " during attempt " + std::to_string(file.attempt) : "");
                } else if (hasFile && file.state == "failed") {
                    st.phase = StepPhase::Failed;
                    st.detail = "failed after " + std::to_string(file.attempt) + " attempt(s), last " + file.exit;
                } else if (hasFile && file.state == "cancelled") {
                    st.phase = StepPhase::Cancelled;
                    st.detail = "cancelled during attempt " + std::to_string(file.attempt);
                } else if (rec && rec->state != "COMPLETED") {
                    // Ended without a state of its own: killed (time limit, memory, node),
                    // cancelled, or never started because what it waits for failed.
                    st.phase = rec->state == "CANCELLED" ? StepPhase::Cancelled : StepPhase::Failed;
                    st.detail = rec->state + (rec->reason.empty() || rec->reason == "None" ? "" : " (" + rec->reason + ")") +
                                (rec->exitCode.empty() || rec->exitCode == "0:0" ? "" : ", exit " + rec->exitCode);
                    if (rec->reason == "DependencyNeverSatisfied") st.detail += ": a step it waits for failed";
                } else if (hasFile && file.state == "running") {
                    if (js.localRunner != 0 || (rec && rec->active())) {
                        st.phase = StepPhase::Running;
                        st.detail = "attempt " + std::to_string(file.attempt) + " of " + std::to_string(file.attempts);
                    } else {
                        st.phase = StepPhase::Failed;
                        st.detail = "interrupted during attempt " + std::to_string(file.attempt) +
                                    " (no scheduler record and no local run)";
                    }
                } else if (hasFile && file.state == "done") {
                    st.phase = StepPhase::Failed;
                    st.detail = "done, but its output " + step.output.string() + " is gone";
                } else if (rec && rec->state == "COMPLETED") {
                    st.phase = StepPhase::Failed;
                    st.detail = "the job completed but left no output";
                } else if (js.localRunner != 0) {
                    st.phase = StepPhase::Pending;
                    st.detail = "waiting in the local run";
                }
                ss.steps.push_back(std::move(st));
            }
        for (const StepStatus& x : ss.steps)
            if (x.step->stage == "merge") ss.merged = x.phase == StepPhase::Done;
        js.shots.push_back(std::move(ss));
    }
    return js;
}

std::vector<std::string> cancelJob(const Plan& plan, const SlurmClients& clients) {
    std::vector<std::string> stopped;
    const std::vector<Submission> subs = loadSubmissions(plan);
    if (!subs.empty()) {
        std::vector<std::string> ids;
        for (const Submission& s : subs) ids.push_back(s.jobId);
        SchedulerView view = querySlurm(ids, clients);
        if (!view.error.empty()) throw IoError(plan.jobDir.string() + ": cannot ask Slurm: " + view.error);
        std::vector<std::string> active;
        for (const Submission& s : subs) {
            bool live = false;
            for (int i : s.indices) {
                auto it = view.tasks.find(s.taskId(i));
                live = live || (it != view.tasks.end() && it->second.active());
            }
            if (live) {
                active.push_back(s.jobId);
                stopped.push_back("slurm job " + s.jobId + " (shot " + s.shot + ", " + s.stage + ")");
            }
        }
        cancelSlurm(active, clients);
    }
    if (const int pid = localRunnerPid(plan); pid != 0) {
        ::kill(pid, SIGTERM);
        stopped.push_back("local run, pid " + std::to_string(pid));
    }
    return stopped;
}

}  // namespace hairsr::farm
