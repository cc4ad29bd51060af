// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr-farm-step JOBDIR SHOT STAGE INDEX`: runs one step of a farm plan with its retries,
// log and state file (plugin/farm/step_runner.h). What every Slurm job script and the local
// runner start for each step. A tool of its own, linked only against the farm module, so a
// step costs no loading of the libraries the bake needs (measured: `hairsr --version` takes
// about 0.6-1 s of CPU here, most of it loading shared libraries).
// Exit codes: 0 the step is done, 1 it failed after its retries or was cancelled (one line
// "hairsr-farm-step: error: ..." naming the step and its log), 2 usage error.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/base/error.h"
#include "core/base/progress.h"
#include "plugin/farm/farm_plan.h"
#include "plugin/farm/step_runner.h"

namespace {

hairsr::Progress gProgress;

extern "C" void onSignal(int) { gProgress.requestCancel(); }

}  // namespace

int main(int argc, char** argv) {
    using namespace hairsr;
    using namespace hairsr::farm;
    if (argc == 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
        std::printf("usage: hairsr-farm-step JOBDIR SHOT STAGE INDEX\n"
                    "Runs one step of the plan in JOBDIR/plan.json (its command, up to 1 + retries times),\n"
                    "appending to the step's log and keeping its state file. Job scripts run it.\n");
        return 0;
    }
    if (argc != 5) {
        std::fprintf(stderr, "hairsr-farm-step: usage error: JOBDIR SHOT STAGE INDEX expected (see --help)\n");
        return 2;
    }
    char* end = nullptr;
    const long index = std::strtol(argv[4], &end, 10);
    if (!*argv[4] || *end || index < 0) {
        std::fprintf(stderr, "hairsr-farm-step: usage error: INDEX '%s' is not a step index\n", argv[4]);
        return 2;
    }
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    try {
        const Plan plan = loadPlan(argv[1]);
        const Step& step = plan.step(argv[2], argv[3], int(index));
        const StepResult r = runStep(plan, step, &gProgress);
        if (r == StepResult::Done) return 0;
        StepState st;
        readStepState(step, st);
        if (r == StepResult::Cancelled)
            std::fprintf(stderr, "hairsr-farm-step: error: %s: cancelled; log %s\n", step.id().c_str(), step.log.c_str());
        else
            std::fprintf(stderr, "hairsr-farm-step: error: %s: failed after %d attempt(s), last %s; log %s\n",
                         step.id().c_str(), st.attempt, st.exit.c_str(), step.log.c_str());
        return 1;
    } catch (const Error& e) {
        std::fprintf(stderr, "hairsr-farm-step: error: %s\n", e.what());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hairsr-farm-step: internal error: %s\n", e.what());
        return 1;
    }
}
