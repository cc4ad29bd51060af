// SPDX-License-Identifier: GPL-3.0-or-later
// The Slurm back end of a farm plan: `sbatch` per shot and stage (an array job for the
// chunks) with `afterok` dependencies, job ids recorded in JOBDIR/jobs.json, the scheduler's
// view of them from `scontrol show job -o ID`, and `scancel`. Every client runs from an
// argument vector with a timeout (a client whose daemons died would hang forever).
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "plugin/farm/farm_plan.h"

namespace hairsr::farm {

/// One sbatch call: the job id and the step indices it runs (the array task ids).
struct Submission {
    std::string shot, stage, jobId;
    bool array = false;
    std::vector<int> indices;
    std::string submitted;  ///< local time
    std::vector<std::string> dependsOn;  ///< job ids (afterok)
    /// The scheduler's id of step `index`: "JOB_INDEX" for an array, "JOB" otherwise.
    std::string taskId(int index) const {
        return array ? jobId + "_" + std::to_string(index) : jobId;
    }
};

/// Where the Slurm clients are and how long one may take (seconds).
struct SlurmClients {
    std::string sbatch = "sbatch", scontrol = "scontrol", scancel = "scancel";
    double timeoutSeconds = 60;
};

std::vector<Submission> loadSubmissions(const Plan& plan);

/// The sbatch argument vector for `stage` of `shot`, running `indices`, after `dependsOn`.
std::vector<std::string> sbatchCommand(const Plan& plan, const Shot& shot, const Stage& stage,
                                       const std::vector<int>& indices, const std::vector<std::string>& dependsOn,
                                       const SlurmClients& clients = {});

/// Submits every step of `plan` that is not done (stepDone): per shot, each stage that has
/// steps left as one job (an array job for array stages, task id = step index) depending
/// (afterok, --kill-on-invalid-dep=yes) on the jobs submitted now for the stages it waits
/// for. Each submission is appended to jobs.json as soon as sbatch answers, so a failure
/// midway leaves a record that `cancel` and `status` use. Throws IoError with sbatch's
/// message when a submission fails.
std::vector<Submission> submitSlurm(const Plan& plan, const std::function<void(const Submission&)>& onSubmit,
                                    const SlurmClients& clients = {});

/// What the scheduler says about one job or array task.
struct SchedulerRecord {
    std::string state;     ///< JobState: PENDING, RUNNING, COMPLETED, FAILED, CANCELLED, TIMEOUT, ...
    std::string reason;    ///< Reason (why pending, or DependencyNeverSatisfied)
    std::string exitCode;  ///< ExitCode "1:0" (code:signal)
    bool active() const;   ///< still queued or running
};

struct SchedulerView {
    std::map<std::string, SchedulerRecord> tasks;  ///< by task id ("123" or "123_4")
    std::string error;  ///< why the scheduler could not be asked (empty: it answered)
};

/// Asks `scontrol show job -o ID` for each job id (an unknown id, e.g. purged after
/// MinJobAge, is simply absent). Pending array remainders ("ArrayTaskId=2-3,5") are
/// expanded to their tasks. Never throws for scheduler failures: they land in `error`.
SchedulerView querySlurm(const std::vector<std::string>& jobIds, const SlurmClients& clients = {});

/// Parses `scontrol show job -o` output into `view` (exposed for tests).
void parseScontrol(const std::string& text, SchedulerView& view);

/// `scancel` of `jobIds`; throws IoError with scancel's message when it fails.
void cancelSlurm(const std::vector<std::string>& jobIds, const SlurmClients& clients = {});

}  // namespace hairsr::farm
