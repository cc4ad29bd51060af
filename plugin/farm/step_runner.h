// SPDX-License-Identifier: GPL-3.0-or-later
// One step of a farm plan, run where the scheduler put it (hairsr-farm-step, what every job
// script runs) or by the local runner: the step's command up to 1 + retries times, each
// attempt appended to the step's log, its state kept in the step's state file.
#pragma once

#include <string>

#include "core/base/progress.h"
#include "plugin/farm/farm_plan.h"

namespace hairsr::farm {

/// What the state file of a step says (state/SHOT.STAGE.INDEX.json).
struct StepState {
    std::string state;      ///< "running", "done", "failed" or "cancelled"
    int attempt = 0;        ///< the attempt running or last run (1-based)
    int attempts = 0;       ///< attempts allowed (1 + retries)
    std::string exit;       ///< the last attempt's end ("exit 1", "killed by signal 9")
    std::string host;       ///< where it ran
    std::string job;        ///< the Slurm job ("123_4" for array task 4), empty locally
    std::string started, finished;  ///< local times
    double seconds = 0;     ///< wall time of the last attempt
};

/// Reads a step's state file; false when there is none (the step never started).
/// Throws FormatError when the file is damaged.
bool readStepState(const Step& step, StepState& out);
void writeStepState(const Step& step, const StepState& state);

/// True when the step's state file says done and its output exists: the step is reused by
/// resume and never run again.
bool stepDone(const Step& step);

enum class StepResult { Done, Failed, Cancelled };

/// Runs `step` (see the file comment). Retries while an attempt fails (non-zero exit, a
/// signal, or no output file afterwards), at most `plan.retries` times. `progress` (may be
/// null) is polled for cancellation: the running attempt gets SIGTERM (SIGKILL 10 s later)
/// and the step ends Cancelled. Throws IoError when the log or the state cannot be written.
StepResult runStep(const Plan& plan, const Step& step, Progress* progress = nullptr);

}  // namespace hairsr::farm
