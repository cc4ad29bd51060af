// SPDX-License-Identifier: GPL-3.0-or-later
// Runs a farm plan on this machine: the same steps as on Slurm (hairsr-farm-step per step,
// so retries, logs and state files are the same), as processes, at most `jobs` at once, each
// when the stages it waits for are done. No scheduler of its own beyond that order.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/base/progress.h"
#include "plugin/farm/farm_plan.h"

namespace hairsr::farm {

struct LocalEvent {
    enum Kind { Started, Done, Failed, Skipped, Reused } kind;
    const Step* step;
    std::string detail;  ///< why it failed or was skipped
};

struct LocalRunSummary {
    int done = 0;       ///< steps run now that succeeded
    int reused = 0;     ///< steps already done (resume), not run again
    int failed = 0;     ///< steps that failed after their retries
    int skipped = 0;    ///< steps not run because a stage they wait for failed
    bool cancelled = false;
    std::vector<const Step*> failedSteps;
    bool ok() const { return failed == 0 && skipped == 0 && !cancelled; }
};

/// Runs every step of `plan` that is not done yet (stepDone) in dependency order, `jobs`
/// steps at once. A failed step's shot stops there (its later stages are skipped); other
/// shots go on. `onEvent` (may be empty) sees each step start and end. `progress` (may be
/// null) sees one "farm" report per finished step and can cancel: running steps get SIGTERM
/// and the summary says cancelled. Records this process in JOBDIR/local.pid while it runs,
/// so `hairsr farm cancel` can stop it. Throws IoError when a step cannot be started.
LocalRunSummary runLocal(const Plan& plan, int jobs, const std::function<void(const LocalEvent&)>& onEvent,
                         Progress* progress = nullptr);

/// The pid in JOBDIR/local.pid when that process still runs (and is a hairsr), else 0.
int localRunnerPid(const Plan& plan);

}  // namespace hairsr::farm
