// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr farm submit|status|cancel|resume`: batch baking of shots on a Slurm farm (or on
// this machine with --local) through the plan of plugin/farm/farm_plan.h. stdout carries
// data only: the job folder of a submit, the plan of a dry run, the status table or JSON.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/base/error.h"
#include "plugin/cli/cli_progress.h"
#include "plugin/cli/commands.h"
#include "plugin/farm/farm_plan.h"
#include "plugin/farm/farm_status.h"
#include "plugin/farm/local_runner.h"
#include "plugin/farm/process.h"
#include "plugin/farm/slurm.h"
#include "plugin/farm/step_runner.h"

namespace hairsr::cli {

namespace fs = std::filesystem;
using namespace hairsr::farm;

namespace {

/// --progress, -q, -v (a farm command's threads are those of its steps: --threads-per-task).
void addFarmOptions(CLI::App& cmd, GlobalOptions& g) {
    cmd.add_option("--progress", g.progress, "auto, bar, plain, json or none")
        ->check(CLI::IsMember({"auto", "bar", "plain", "json", "none"}))
        ->capture_default_str();
    cmd.add_flag("-q,--quiet", g.quiet, "print nothing but errors");
    cmd.add_flag("-v,--verbose", g.verbose, "print more");
}

struct SubmitArgs {
    std::vector<std::string> scenes;
    std::string shotsFile, jobDir, outputDir, method, bakeTool, envScript;
    std::string partition, account, time, mem;
    std::vector<std::string> sbatchArgs;
    int chunkFrames = 0, retries = 1, threadsPerTask = 0, jobs = 1;
    bool dryRun = false, local = false, json = false;
};

struct JobArgs {
    std::string jobDir;
    bool json = false, local = false;
    int jobs = 0;
};


fs::path selfExe() {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw IoError("farm: cannot read /proc/self/exe to find the hairsr tools");
    return self;
}

void jsonLine(const nlohmann::json& j) {
    std::fprintf(stderr, "%s\n", j.dump().c_str());
    std::fflush(stderr);
}

std::string tasksText(const Submission& s) {
    if (!s.array) return "";
    return " (array tasks " + std::to_string(s.indices.size()) + ")";
}

void reportSubmission(CliProgress& progress, const Submission& s) {
    if (progress.mode() == ProgressMode::Json) {
        jsonLine({{"event", "submitted"}, {"shot", s.shot}, {"stage", s.stage}, {"job_id", s.jobId},
                  {"tasks", s.indices}, {"depends_on", s.dependsOn}});
        return;
    }
    std::string deps;
    for (const auto& d : s.dependsOn) deps += (deps.empty() ? " after " : ", ") + d;
    progress.info("submitted shot " + s.shot + " " + s.stage + ": slurm job " + s.jobId + tasksText(s) + deps);
}

/// Runs the plan here and turns a failed step into one error naming it and its log.
int runHere(const Plan& plan, int jobs, CliProgress& progress) {
    const LocalRunSummary sum = runLocal(
        plan, jobs,
        [&](const LocalEvent& e) {
            static const char* kNames[] = {"started", "done", "failed", "skipped", "reused"};
            if (progress.mode() == ProgressMode::Json) {
                nlohmann::json j = {{"event", "step"}, {"step", e.step->id()}, {"state", kNames[e.kind]},
                                    {"log", e.step->log.string()}};
                if (!e.detail.empty()) j["detail"] = e.detail;
                jsonLine(j);
            } else if (e.kind == LocalEvent::Failed) {
                progress.info("step " + e.step->id() + " failed " + e.detail + "; log " + e.step->log.string());
            } else if (e.kind != LocalEvent::Started) {
                progress.info("step " + e.step->id() + " " + kNames[e.kind] +
                              (e.detail.empty() ? "" : " (" + e.detail + ")"));
            }
        },
        &progress);
    if (sum.cancelled) {
        progress.info("farm: the local run of " + plan.jobDir.string() + " was cancelled; `hairsr farm resume` goes on");
        throw Cancelled();
    }
    if (!sum.ok()) {
        std::string what;
        for (const Step* s : sum.failedSteps)
            what += (what.empty() ? "" : "; ") + s->id() + " (frames " + std::to_string(s->first) + "-" +
                    std::to_string(s->last) + ", log " + s->log.string() + ")";
        throw Error(std::to_string(sum.failed) + " step(s) failed after their retries, " + std::to_string(sum.skipped) +
                    " not run: " + what + "; fix the cause and run `hairsr farm resume " + plan.jobDir.string() + "`");
    }
    progress.info("farm: " + std::to_string(sum.done) + " step(s) run, " + std::to_string(sum.reused) +
                  " reused; every shot is merged");
    return 0;
}

int submitBody(const SubmitArgs& a, CliProgress& progress) {
    PlanRequest rq;
    for (const auto& s : a.scenes) rq.scenes.push_back(s);
    if (!a.shotsFile.empty())
        for (const fs::path& p : readShotList(a.shotsFile)) rq.scenes.push_back(p);
    rq.chunkFrames = a.chunkFrames;
    rq.retries = a.retries;
    rq.threadsPerTask = a.threadsPerTask;
    rq.localJobs = a.jobs;
    rq.method = a.method;
    rq.backend = a.local ? Backend::Local : Backend::Slurm;
    if (!a.jobDir.empty()) {
        rq.jobDir = a.jobDir;
    } else {
        char buf[64];
        const std::time_t t = std::time(nullptr);
        std::tm tm{};
        localtime_r(&t, &tm);
        std::strftime(buf, sizeof buf, "hairsr-farm-%Y%m%d-%H%M%S", &tm);
        rq.jobDir = buf;
    }
    rq.outputDir = a.outputDir;
    const fs::path self = selfExe();
    rq.hairsrTool = self;
    rq.stepTool = self.parent_path() / "hairsr-farm-step";
    if (access(rq.stepTool.c_str(), X_OK) != 0)
        throw IoError(rq.stepTool.string() + ": hairsr-farm-step is missing beside hairsr (build it)");
    rq.bakeTool = a.bakeTool.empty() ? self.parent_path() / "hairsr-bake" : fs::absolute(a.bakeTool);
    if (access(rq.bakeTool.c_str(), X_OK) != 0)
        throw IoError(rq.bakeTool.string() + ": the bake tool is not an executable (give --bake-tool)");
    rq.slurm.partition = a.partition;
    rq.slurm.account = a.account;
    rq.slurm.time = a.time;
    rq.slurm.mem = a.mem;
    for (const std::string& arg : a.sbatchArgs)
        if (arg.empty())
            throw UsageError("--sbatch-arg: an empty value is not an sbatch argument (write --sbatch-arg=--qos=low)");
    rq.slurm.sbatchArgs = a.sbatchArgs;
    rq.slurm.envScript = a.envScript;
    const Plan plan = buildPlan(rq);

    if (a.dryRun) {
        // The sbatch command of every stage, as the argument vector submit would run (each
        // element one argv word) and, in text, quoted for a POSIX shell.
        nlohmann::json sbatch = nlohmann::json::array();
        if (plan.backend == Backend::Slurm)
            for (const Shot& s : plan.shots)
                for (const Stage& st : s.stages) {
                    std::vector<int> all;
                    for (const Step& x : st.steps) all.push_back(x.index);
                    std::vector<std::string> deps;
                    for (const std::string& after : st.after) deps.push_back("<job of " + after + ">");
                    sbatch.push_back({{"shot", s.name}, {"stage", st.name}, {"argv", sbatchCommand(plan, s, st, all, deps)}});
                }
        if (a.json) {
            nlohmann::json j = nlohmann::json::parse(planToJson(plan));
            if (plan.backend == Backend::Slurm) j["sbatch"] = sbatch;
            std::printf("%s\n", j.dump(2).c_str());
        } else {
            std::fputs(describePlan(plan).c_str(), stdout);
            for (const nlohmann::json& x : sbatch)
                std::printf("  sbatch (%s %s): %s\n", x["shot"].get<std::string>().c_str(),
                            x["stage"].get<std::string>().c_str(),
                            commandLine(x["argv"].get<std::vector<std::string>>()).c_str());
        }
        progress.finish(true, "");
        return 0;
    }
    writeJobFolder(plan);
    std::printf("%s\n", plan.jobDir.c_str());
    std::fflush(stdout);
    if (plan.backend == Backend::Local) {
        runHere(plan, plan.localJobs, progress);
    } else {
        const auto subs = submitSlurm(plan, [&](const Submission& s) { reportSubmission(progress, s); });
        progress.info("farm: " + std::to_string(subs.size()) + " job(s) submitted; follow them with `hairsr farm status " +
                      plan.jobDir.string() + "`");
    }
    progress.finish(true, plan.jobDir.string());
    return 0;
}

nlohmann::json statusJson(const Plan& plan, const JobStatus& js) {
    nlohmann::json shots = nlohmann::json::array();
    for (const ShotStatus& ss : js.shots) {
        nlohmann::json steps = nlohmann::json::array();
        for (const StepStatus& st : ss.steps)
            steps.push_back({{"step", st.step->id()}, {"stage", st.step->stage}, {"index", st.step->index},
                             {"frames", {st.step->first, st.step->last}}, {"state", phaseName(st.phase)},
                             {"detail", st.detail}, {"job", st.job}, {"attempt", st.attempt},
                             {"attempts", st.attempts}, {"log", st.step->log.string()},
                             {"output", st.step->output.string()}});
        nlohmann::json counts;
        for (StepPhase p : {StepPhase::Done, StepPhase::Running, StepPhase::Pending, StepPhase::Failed,
                            StepPhase::Cancelled, StepPhase::NotRun})
            counts[phaseName(p)] = ss.count("chunk", p);
        shots.push_back({{"shot", ss.shot->name}, {"output", ss.shot->output.string()}, {"merged", ss.merged},
                         {"chunks", ss.total("chunk")}, {"chunk_states", counts}, {"steps", steps}});
    }
    return {{"job_dir", plan.jobDir.string()},
            {"backend", plan.backend == Backend::Slurm ? "slurm" : "local"},
            {"complete", js.complete()},
            {"active", js.active()},
            {"scheduler_error", js.schedulerError},
            {"local_runner_pid", js.localRunner},
            {"shots", shots}};
}

std::string stageSummary(const ShotStatus& ss, const std::string& stage) {
    const int total = ss.total(stage);
    if (total == 0) return "";
    std::string s = std::to_string(ss.count(stage, StepPhase::Done)) + "/" + std::to_string(total) + " done";
    for (StepPhase p : {StepPhase::Running, StepPhase::Pending, StepPhase::Failed, StepPhase::Cancelled})
        if (int n = ss.count(stage, p)) s += ", " + std::to_string(n) + " " + phaseName(p);
    return s;
}

int runStatus(const JobArgs& a, const GlobalOptions& g) {
    const Plan plan = loadPlan(a.jobDir);
    const JobStatus js = jobStatus(plan);
    if (a.json) {
        std::printf("%s\n", statusJson(plan, js).dump(2).c_str());
        return 0;
    }
    int merged = 0;
    for (const ShotStatus& ss : js.shots) merged += ss.merged;
    std::printf("job %s (%s, submitted %s): %d of %zu shot(s) merged, %d step(s) queued or running\n",
                plan.jobDir.c_str(), plan.backend == Backend::Slurm ? "slurm" : "local", plan.created.c_str(), merged,
                js.shots.size(), js.active());
    if (!js.schedulerError.empty())
        std::printf("  (Slurm did not answer: %s; from the job folder only)\n", js.schedulerError.c_str());
    if (js.localRunner) std::printf("  (a local run is going on: pid %d)\n", js.localRunner);
    for (const ShotStatus& ss : js.shots) {
        std::printf("shot %s: ", ss.shot->name.c_str());
        std::string parts;
        for (const Stage& stage : ss.shot->stages) {
            const std::string s = stageSummary(ss, stage.name);
            if (!s.empty()) parts += (parts.empty() ? "" : "; ") + (stage.name == "chunk" ? std::string("chunks") : stage.name) + " " + s;
        }
        std::printf("%s%s\n", parts.c_str(), ss.merged ? (" -> " + ss.shot->output.string()).c_str() : "");
        for (const StepStatus& st : ss.steps) {
            if (st.phase == StepPhase::Done || st.phase == StepPhase::NotRun) continue;
            std::error_code ec;
            const std::string log = fs::exists(st.step->log, ec) ? "; log " + st.step->log.string() : "";
            std::printf("  %s %s %d (frames %d-%d): %s%s%s%s\n", phaseName(st.phase), st.step->stage.c_str(),
                        st.step->index, st.step->first, st.step->last, st.detail.c_str(),
                        st.job.empty() ? "" : ", slurm ", st.job.c_str(), log.c_str());
        }
    }
    (void)g;
    return 0;
}

int cancelBody(const JobArgs& a, CliProgress& progress) {
    const Plan plan = loadPlan(a.jobDir);
    const auto stopped = cancelJob(plan);
    if (stopped.empty()) progress.info("farm cancel: nothing of " + plan.jobDir.string() + " is queued or running");
    for (const auto& s : stopped) {
        if (progress.mode() == ProgressMode::Json) jsonLine({{"event", "cancelled"}, {"what", s}});
        else progress.info("cancelled " + s);
    }
    progress.finish(true, plan.jobDir.string());
    return 0;
}

int resumeBody(const JobArgs& a, CliProgress& progress) {
    const Plan plan = loadPlan(a.jobDir);
    const JobStatus js = jobStatus(plan);
    if (!js.schedulerError.empty())
        throw IoError(plan.jobDir.string() + ": cannot tell what is still running: Slurm did not answer: " +
                      js.schedulerError);
    for (const ShotStatus& ss : js.shots)
        for (const StepStatus& st : ss.steps)
            if (st.phase == StepPhase::Running || (st.phase == StepPhase::Pending && !st.job.empty()))
                throw ValueError(plan.jobDir.string() + ": " + st.step->id() + " is still " + phaseName(st.phase) +
                                 (st.job.empty() ? "" : " (slurm " + st.job + ")") +
                                 ": wait for it, or stop everything with `hairsr farm cancel` first");
    if (js.localRunner) throw ValueError(plan.jobDir.string() + ": a local run is going on (pid " +
                                         std::to_string(js.localRunner) + ")");
    if (js.complete()) {
        progress.info("farm resume: every shot of " + plan.jobDir.string() + " is merged already");
        progress.finish(true, plan.jobDir.string());
        return 0;
    }
    int todo = 0;
    for (const ShotStatus& ss : js.shots)
        for (const StepStatus& st : ss.steps) todo += st.phase != StepPhase::Done;
    progress.info("farm resume: " + std::to_string(todo) + " step(s) to do, the rest is reused");
    if (a.local || plan.backend == Backend::Local) {
        runHere(plan, a.jobs > 0 ? a.jobs : plan.localJobs, progress);
    } else {
        const auto subs = submitSlurm(plan, [&](const Submission& s) { reportSubmission(progress, s); });
        progress.info("farm: " + std::to_string(subs.size()) + " job(s) submitted");
    }
    progress.finish(true, plan.jobDir.string());
    return 0;
}

/// Runs `body` with a progress channel that ends with a `done` event in JSON mode, also when
/// the command fails (hosts such as the Blender add-on wait for it).
template <typename Args, typename Body>
int withProgress(const Args& a, const GlobalOptions& g, Body body) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    try {
        return body(a, progress);
    } catch (const Cancelled&) {
        progress.finish(false, "", "cancelled");
        throw;
    } catch (const Error& e) {
        progress.finish(false, "", e.what());
        throw;
    }
}

int runSubmit(const SubmitArgs& a, const GlobalOptions& g) { return withProgress(a, g, submitBody); }
int runCancel(const JobArgs& a, const GlobalOptions& g) { return withProgress(a, g, cancelBody); }
int runResume(const JobArgs& a, const GlobalOptions& g) { return withProgress(a, g, resumeBody); }

}  // namespace

void registerFarm(CLI::App& app, GlobalOptions& g) {
    auto* farm = app.add_subcommand("farm", "Bake shots on a Slurm farm (or here with --local): submit, status, cancel, resume");
    farm->require_subcommand(1);

    auto* submit = farm->add_subcommand("submit", "Plan and submit shots: guides, chunk array (afterok), merge");
    auto s = std::make_shared<SubmitArgs>();
    submit->add_option("SHOT", s->scenes, "scene .json of each shot");
    submit->add_option("--shots", s->shotsFile, "a file of scene paths, one per line (relative to the file; # comments)");
    submit->add_option("--chunk-frames", s->chunkFrames, "frames per dense chunk")->required()->check(CLI::PositiveNumber);
    submit->add_option("--job-dir", s->jobDir, "the job folder to create (default hairsr-farm-DATE-TIME here; on a farm, on the shared filesystem)");
    submit->add_option("--output-dir", s->outputDir, "write SHOT.abc here (default: the scene's output, else the job folder)");
    submit->add_option("--method", s->method, "bake --method of the chunks (default: the scene's)");
    submit->add_option("--partition", s->partition, "sbatch --partition");
    submit->add_option("--account", s->account, "sbatch --account");
    submit->add_option("--time", s->time, "sbatch --time, per job (e.g. 2:00:00)");
    submit->add_option("--mem", s->mem, "sbatch --mem, per job (e.g. 8G)");
    submit->add_option("--threads-per-task", s->threadsPerTask,
                       "threads of each step: sbatch --cpus-per-task and the tools' --threads (default 1 on Slurm, cores / -j locally)")
        ->check(CLI::NonNegativeNumber);
    submit->add_option("--sbatch-arg", s->sbatchArgs, "one more sbatch argument, passed as one word exactly as given (repeat it; write --sbatch-arg=VALUE, "
                       "e.g. --sbatch-arg=--qos=low, for a value that starts with '-')")
        ->expected(1)
        ->take_all();
    submit->add_option("--env-script", s->envScript, "a shell file every job sources first (module load ...)");
    submit->add_option("--retries", s->retries, "extra attempts of a failed step")->capture_default_str()->check(CLI::NonNegativeNumber);
    submit->add_option("--bake-tool", s->bakeTool, "the hairsr-bake the chunks run (default: the one beside this hairsr)");
    submit->add_flag("--dry-run", s->dryRun, "print the plan (and the sbatch commands); write and submit nothing");
    submit->add_flag("--json", s->json, "with --dry-run: the plan as JSON");
    submit->add_flag("--local", s->local, "run the plan on this machine instead of Slurm");
    submit->add_option("-j,--jobs", s->jobs, "with --local: steps at once")->capture_default_str()->check(CLI::PositiveNumber);
    addFarmOptions(*submit, g);
    submit->callback([s, &g] { g.run = [s, &g] { return runSubmit(*s, g); }; });

    auto* status = farm->add_subcommand("status", "Per shot: chunks done / running / failed, from Slurm and the job folder");
    auto st = std::make_shared<JobArgs>();
    status->add_option("JOBDIR", st->jobDir, "job folder")->required();
    status->add_flag("--json", st->json, "JSON on stdout");
    addFarmOptions(*status, g);
    status->callback([st, &g] { g.run = [st, &g] { return runStatus(*st, g); }; });

    auto* cancel = farm->add_subcommand("cancel", "Stop every queued or running job of a job folder");
    auto c = std::make_shared<JobArgs>();
    cancel->add_option("JOBDIR", c->jobDir, "job folder")->required();
    addFarmOptions(*cancel, g);
    cancel->callback([c, &g] { g.run = [c, &g] { return runCancel(*c, g); }; });

    auto* resume = farm->add_subcommand("resume", "Run or submit only what is missing (finished chunks and guides are reused)");
    auto r = std::make_shared<JobArgs>();
    resume->add_option("JOBDIR", r->jobDir, "job folder")->required();
    resume->add_flag("--local", r->local, "run the rest on this machine even if the plan was for Slurm");
    resume->add_option("-j,--jobs", r->jobs, "with a local run: steps at once (default: the plan's)")->check(CLI::PositiveNumber);
    addFarmOptions(*resume, g);
    resume->callback([r, &g] { g.run = [r, &g] { return runResume(*r, g); }; });

}

}  // namespace hairsr::cli
