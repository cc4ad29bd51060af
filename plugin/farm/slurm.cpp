// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/farm/slurm.h"

#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/base/error.h"
#include "plugin/farm/process.h"
#include "plugin/farm/step_runner.h"

namespace hairsr::farm {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string trim(const std::string& s) {
    const size_t a = s.find_first_not_of(" \t\r\n");
    if (a == std::string::npos) return "";
    return s.substr(a, s.find_last_not_of(" \t\r\n") - a + 1);
}

std::string lastLine(const std::string& s) {
    std::istringstream in(s);
    std::string line, last;
    while (std::getline(in, line))
        if (!trim(line).empty()) last = trim(line);
    return last;
}

/// "0-3,5,7-9%2" -> 0 1 2 3 5 7 8 9.
std::vector<int> expandArray(std::string spec) {
    std::vector<int> out;
    const size_t pct = spec.find('%');
    if (pct != std::string::npos) spec = spec.substr(0, pct);
    std::istringstream in(spec);
    std::string part;
    while (std::getline(in, part, ',')) {
        try {
            const size_t dash = part.find('-');
            if (dash == std::string::npos) {
                out.push_back(std::stoi(part));
            } else {
                const int a = std::stoi(part.substr(0, dash)), b = std::stoi(part.substr(dash + 1));
                for (int i = a; i <= b && out.size() < 1000000; ++i) out.push_back(i);
            }
        } catch (const std::exception&) {
        }
    }
    return out;
}

/// "1,3,4" for sbatch --array (plain list: what was asked is what the record shows).
std::string arraySpec(const std::vector<int>& indices) {
    std::string s;
    for (int i : indices) s += (s.empty() ? "" : ",") + std::to_string(i);
    return s;
}

json submissionJson(const Submission& s) {
    return {{"shot", s.shot},       {"stage", s.stage},         {"job_id", s.jobId},
            {"array", s.array},     {"indices", s.indices},     {"submitted", s.submitted},
            {"depends_on", s.dependsOn}};
}

void saveSubmissions(const Plan& plan, const std::vector<Submission>& subs) {
    json j = json::array();
    for (const Submission& s : subs) j.push_back(submissionJson(s));
    writeFileAtomic(plan.jobsFile(), j.dump(2) + "\n");
}

}  // namespace

bool SchedulerRecord::active() const {
    static const std::set<std::string> kActive = {"PENDING",    "RUNNING",  "CONFIGURING", "COMPLETING",
                                                  "REQUEUED",   "RESIZING", "SUSPENDED",   "STAGE_OUT",
                                                  "REQUEUE_HOLD", "REQUEUE_FED", "SIGNALING"};
    return kActive.count(state) > 0;
}

std::vector<Submission> loadSubmissions(const Plan& plan) {
    std::vector<Submission> out;
    std::error_code ec;
    if (!fs::is_regular_file(plan.jobsFile(), ec)) return out;
    try {
        for (const json& j : json::parse(readFile(plan.jobsFile()))) {
            Submission s;
            s.shot = j.at("shot").get<std::string>();
            s.stage = j.at("stage").get<std::string>();
            s.jobId = j.at("job_id").get<std::string>();
            s.array = j.at("array").get<bool>();
            s.indices = j.at("indices").get<std::vector<int>>();
            s.submitted = j.value("submitted", "");
            s.dependsOn = j.value("depends_on", std::vector<std::string>{});
            out.push_back(std::move(s));
        }
    } catch (const json::exception& e) {
        throw FormatError(plan.jobsFile().string() + ": damaged job record: " + e.what());
    }
    return out;
}

std::vector<std::string> sbatchCommand(const Plan& plan, const Shot& shot, const Stage& stage,
                                       const std::vector<int>& indices, const std::vector<std::string>& dependsOn,
                                       const SlurmClients& clients) {
    const fs::path slurmLogs = plan.jobDir / "logs" / "slurm";
    std::vector<std::string> a = {clients.sbatch,
                                  "--parsable",
                                  "--job-name=hairsr." + shot.name + "." + stage.name,
                                  "--output=" + (slurmLogs / (shot.name + "." + stage.name +
                                                              (stage.array ? ".%A_%a.out" : ".%j.out")))
                                                    .string(),
                                  "--chdir=" + plan.jobDir.string(),
                                  "--kill-on-invalid-dep=yes",
                                  "--cpus-per-task=" + std::to_string(plan.threadsPerTask)};
    const SlurmSettings& s = plan.slurm;
    if (!s.partition.empty()) a.push_back("--partition=" + s.partition);
    if (!s.account.empty()) a.push_back("--account=" + s.account);
    if (!s.time.empty()) a.push_back("--time=" + s.time);
    if (!s.mem.empty()) a.push_back("--mem=" + s.mem);
    if (stage.array) a.push_back("--array=" + arraySpec(indices));
    if (!dependsOn.empty()) {
        std::string d = "--dependency=afterok";
        for (const std::string& id : dependsOn) d += ":" + id;
        a.push_back(d);
    }
    a.insert(a.end(), s.sbatchArgs.begin(), s.sbatchArgs.end());
    a.push_back(plan.scriptFile(shot, stage).string());
    return a;
}

std::vector<Submission> submitSlurm(const Plan& plan, const std::function<void(const Submission&)>& onSubmit,
                                    const SlurmClients& clients) {
    std::vector<Submission> all = loadSubmissions(plan), made;
    for (const Shot& shot : plan.shots) {
        std::map<std::string, std::string> submittedNow;  // stage -> job id
        for (const Stage& stage : shot.stages) {
            std::vector<int> todo;
            for (const Step& s : stage.steps)
                if (!stepDone(s)) todo.push_back(s.index);
            if (todo.empty()) continue;
            std::vector<std::string> deps;
            for (const std::string& after : stage.after)
                if (auto it = submittedNow.find(after); it != submittedNow.end()) deps.push_back(it->second);
            const std::vector<std::string> argv = sbatchCommand(plan, shot, stage, todo, deps, clients);
            const Captured c = runCaptured(argv, clients.timeoutSeconds);
            std::string id = trim(c.out);
            if (const size_t semi = id.find(';'); semi != std::string::npos) id = id.substr(0, semi);
            const bool numeric = !id.empty() && id.find_first_not_of("0123456789") == std::string::npos;
            if (!c.status.ok() || !numeric)
                throw IoError("sbatch failed for shot " + shot.name + " stage " + stage.name + " (" +
                              c.status.describe() + "): " +
                              (lastLine(c.err).empty() ? "answered '" + trim(c.out) + "'" : lastLine(c.err)) +
                              (made.empty() ? "" : "; the jobs submitted before it are recorded in " +
                                                       plan.jobsFile().string()));
            Submission sub;
            sub.shot = shot.name;
            sub.stage = stage.name;
            sub.jobId = id;
            sub.array = stage.array;
            sub.indices = todo;
            sub.submitted = localTimeNow();
            sub.dependsOn = deps;
            submittedNow[stage.name] = id;
            all.push_back(sub);
            made.push_back(sub);
            saveSubmissions(plan, all);
            if (onSubmit) onSubmit(sub);
        }
    }
    return made;
}

void parseScontrol(const std::string& text, SchedulerView& view) {
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        std::map<std::string, std::string> kv;
        std::istringstream words(line);
        std::string w;
        while (words >> w) {
            const size_t eq = w.find('=');
            if (eq != std::string::npos && !kv.count(w.substr(0, eq))) kv[w.substr(0, eq)] = w.substr(eq + 1);
        }
        if (!kv.count("JobId") || !kv.count("JobState")) continue;
        SchedulerRecord r;
        r.state = kv["JobState"];
        r.reason = kv["Reason"];
        r.exitCode = kv["ExitCode"];
        const std::string array = kv["ArrayJobId"], task = kv["ArrayTaskId"];
        if (!array.empty() && !task.empty()) {
            for (int i : expandArray(task)) view.tasks[array + "_" + std::to_string(i)] = r;
        } else {
            view.tasks[kv["JobId"]] = r;
        }
    }
}

SchedulerView querySlurm(const std::vector<std::string>& jobIds, const SlurmClients& clients) {
    SchedulerView view;
    for (const std::string& id : std::set<std::string>(jobIds.begin(), jobIds.end())) {
        Captured c;
        try {
            c = runCaptured({clients.scontrol, "show", "job", "-o", id}, clients.timeoutSeconds);
        } catch (const Error& e) {
            view.error = e.what();
            return view;
        }
        if (c.status.timedOut) {
            view.error = "scontrol timed out after " + std::to_string(int(clients.timeoutSeconds)) +
                         " s (is slurmctld running?)";
            return view;
        }
        if (!c.status.ok()) {
            // A purged job is "Invalid job id specified"; anything else means no answer.
            if (c.err.find("Invalid job id") != std::string::npos) continue;
            view.error = "scontrol " + c.status.describe() + ": " + lastLine(c.err);
            return view;
        }
        parseScontrol(c.out, view);
    }
    return view;
}

void cancelSlurm(const std::vector<std::string>& jobIds, const SlurmClients& clients) {
    if (jobIds.empty()) return;
    std::vector<std::string> argv = {clients.scancel};
    argv.insert(argv.end(), jobIds.begin(), jobIds.end());
    const Captured c = runCaptured(argv, clients.timeoutSeconds);
    if (!c.status.ok()) throw IoError("scancel " + c.status.describe() + ": " + lastLine(c.err));
}

}  // namespace hairsr::farm
