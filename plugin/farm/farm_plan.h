// SPDX-License-Identifier: GPL-3.0-or-later
// The plan of a farm bake: per shot, stages of steps that a scheduler (Slurm) or the local
// runner executes in dependency order, and the job folder that holds it.
//
// A shot is baked as
//   guides   one step: `hairsr sim SCENE --guides -o GUIDES.abc` (the guides' motion is
//            sequential; left out when the scene already names a guide cache)
//   prepare  one step, beside guides: `hairsr-bake SCENE --setup-cache SETUP.vdb --setup-only`
//            (the mesh colliders' level sets, built once per shot; left out without mesh
//            colliders)
//   chunk    one step per frame range: `hairsr-bake SCENE --frames A-B --guides GUIDES.abc
//            --setup-cache SETUP.vdb -o CHUNK.abc`, all reading the shared guide cache and
//            set-up cache; waits for guides and prepare; an array job on Slurm
//   merge    `hairsr merge CHUNK... -o SHOT.abc --frames FIRST-LAST`
// Each stage names the stages it waits for (`after`); the back ends, status and resume handle
// any stage list.
//
// Job folder layout (every path in plan.json is absolute; the folder must be on a filesystem
// that every node sees at the same path):
//   plan.json                         this plan
//   jobs.json                         scheduler submissions (job ids), appended by submit/resume
//   scripts/SHOT.STAGE.sh             the sbatch script of each stage (Slurm only)
//   logs/SHOT.STAGE.INDEX.log         every attempt of a step: a header line, then the tool's
//                                     stdout and stderr
//   logs/slurm/                       what Slurm itself writes for each job
//   state/SHOT.STAGE.INDEX.json       a step's state: running/done/failed, attempts, exit
//   shots/SHOT/                       the guide cache, the set-up cache, the chunk caches
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace hairsr::farm {

enum class Backend { Slurm, Local };

/// `sbatch` settings shared by every job of a plan.
struct SlurmSettings {
    std::string partition, account, time, mem;  ///< passed as --partition= etc. when not empty
    std::vector<std::string> sbatchArgs;        ///< extra arguments, each one argv word
    std::filesystem::path envScript;            ///< sourced by every job script (modules)
};

/// What `hairsr farm submit` was asked for.
struct PlanRequest {
    std::vector<std::filesystem::path> scenes;  ///< one scene per shot
    int chunkFrames = 0;                        ///< frames per chunk (>= 1)
    int retries = 1;                            ///< extra attempts of a failed step
    int threadsPerTask = 0;                     ///< 0: 1 on Slurm, cores / jobs locally
    int localJobs = 1;                          ///< steps at once in local mode
    std::string method;                         ///< bake --method; empty: the scene's
    std::filesystem::path jobDir;               ///< the job folder (must not exist yet)
    std::filesystem::path outputDir;            ///< SHOT.abc here; empty: the scene's output,
                                                ///< else the job folder
    std::filesystem::path hairsrTool, bakeTool; ///< executables the steps run (absolute)
    std::filesystem::path stepTool;             ///< hairsr-farm-step, what runs a step (absolute)
    Backend backend = Backend::Slurm;
    SlurmSettings slurm;
};

struct Step {
    std::string shot, stage;
    int index = 0;
    int first = 0, last = 0;             ///< scene frames the step produces (inclusive)
    std::vector<std::string> argv;       ///< argv[0] an absolute path
    std::filesystem::path output, log, state;
    /// "SHOT/STAGE/INDEX", unique in a plan.
    std::string id() const { return shot + "/" + stage + "/" + std::to_string(index); }
};

struct Stage {
    std::string name;
    std::vector<std::string> after;      ///< stages of the same shot that must succeed first
    bool array = false;                  ///< one Slurm array job (task id = step index)
    std::vector<Step> steps;
};

struct Shot {
    std::string name;                    ///< [A-Za-z0-9._-], unique in a plan
    std::filesystem::path scene;         ///< the user's scene
    std::filesystem::path guides;        ///< the guide cache
    std::filesystem::path setupCache;    ///< the shot's set-up cache (mesh level sets); empty:
                                         ///< no mesh collider, no prepare stage
    std::filesystem::path output;        ///< the merged cache
    std::filesystem::path dir;           ///< job folder / shots / name
    int first = 0, last = 0;             ///< the shot's frames
    std::vector<Stage> stages;           ///< in an order that respects `after`
    const Stage* stage(const std::string& name) const;
};

struct Plan {
    static constexpr int kVersion = 1;
    std::filesystem::path jobDir;
    std::string created;                 ///< local time of submit
    Backend backend = Backend::Slurm;
    int chunkFrames = 0, retries = 1, threadsPerTask = 1, localJobs = 1;
    std::string method;
    std::filesystem::path hairsrTool, bakeTool, stepTool;
    SlurmSettings slurm;
    std::vector<Shot> shots;

    const Shot* shot(const std::string& name) const;
    /// The step with this shot/stage/index; throws ValueError naming what is not in the plan.
    const Step& step(const std::string& shot, const std::string& stage, int index) const;
    std::filesystem::path planFile() const { return jobDir / "plan.json"; }
    std::filesystem::path jobsFile() const { return jobDir / "jobs.json"; }
    std::filesystem::path scriptFile(const Shot& s, const Stage& st) const;
};

/// Builds the plan: reads every scene (frames, output, guide cache), chunks each shot's
/// frames into ranges of `chunkFrames`, names shots after their scenes. Writes nothing.
/// Throws ValueError/SceneError naming the scene or option that is wrong.
Plan buildPlan(const PlanRequest& request);

/// Creates the job folder: plan.json, the bake scenes, and the sbatch scripts (Slurm).
/// Throws IoError when the folder exists already or cannot be written.
void writeJobFolder(const Plan& plan);

/// Reads JOBDIR/plan.json (FormatError naming the file and key when it is not a plan).
Plan loadPlan(const std::filesystem::path& jobDir);

std::string planToJson(const Plan& plan);
/// The plan for people (what --dry-run prints): per shot, each step's command and what it
/// waits for.
std::string describePlan(const Plan& plan);

/// Scene paths from a shot list file: one per line, relative to the file's folder; blank
/// lines and lines starting with '#' are skipped.
std::vector<std::filesystem::path> readShotList(const std::filesystem::path& file);

/// The body of the sbatch script that runs the steps of `stage` (exec of hairsr-farm-step,
/// every word quoted for the shell).
std::string jobScript(const Plan& plan, const Shot& shot, const Stage& stage);

/// Writes `text` to `path` through a temporary name and rename (IoError on failure).
void writeFileAtomic(const std::filesystem::path& path, const std::string& text);
std::string readFile(const std::filesystem::path& path);
/// Local time as "2026-01-31 12:00:00".
std::string localTimeNow();

}  // namespace hairsr::farm
