// SPDX-License-Identifier: GPL-3.0-or-later
// Where a job folder stands, step by step, from its outputs and state files and from the
// scheduler (Slurm) or the local runner; and stopping everything of a job folder.
#pragma once

#include <string>
#include <vector>

#include "plugin/farm/farm_plan.h"
#include "plugin/farm/slurm.h"
#include "plugin/farm/step_runner.h"

namespace hairsr::farm {

enum class StepPhase { Done, Running, Pending, Failed, Cancelled, NotRun };
const char* phaseName(StepPhase p);

struct StepStatus {
    const Step* step = nullptr;
    StepPhase phase = StepPhase::NotRun;
    std::string detail;   ///< the scheduler's state and reason, the last exit, ...
    std::string job;      ///< scheduler task id of its latest submission, empty if none
    int attempt = 0, attempts = 0;
};

struct ShotStatus {
    const Shot* shot = nullptr;
    std::vector<StepStatus> steps;  ///< every step of the shot, in plan order
    bool merged = false;            ///< the merge step is done (the shot's cache exists)
    /// Steps of `stage` in `phase`.
    int count(const std::string& stage, StepPhase phase) const;
    int total(const std::string& stage) const;
};

struct JobStatus {
    std::vector<ShotStatus> shots;
    std::string schedulerError;  ///< why the scheduler could not be asked (state files only)
    int localRunner = 0;         ///< pid of a local run going on, 0 when none
    /// Steps still queued or running anywhere.
    int active() const;
    bool complete() const;
};

/// The status of every step. A step is Done when its state file says so and its output
/// exists; otherwise the scheduler's record of its latest submission decides while the job
/// is queued or running, then the step's state file (failed after its retries, cancelled),
/// then the scheduler's end state (a time limit or a node failure that killed the step before
/// it could write its state). Slurm is asked only for plans with submissions.
JobStatus jobStatus(const Plan& plan, const SlurmClients& clients = {});

/// Stops everything of the job folder: `scancel` of every recorded job the scheduler still
/// holds, and SIGTERM to a local run going on. Returns what it stopped, for people.
std::vector<std::string> cancelJob(const Plan& plan, const SlurmClients& clients = {});

}  // namespace hairsr::farm
