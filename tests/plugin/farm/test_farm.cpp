// SPDX-License-Identifier: GPL-3.0-or-later
// The farm without Slurm: plans, job scripts (quoting, what they run), the scheduler output
// parser, bounded client commands, and whole local runs: a chunk that fails once is retried,
// a chunk that always fails leaves no merged cache and is named with its log, resume redoes
// only what is missing, and the merged cache equals a single bake of the whole shot.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <thread>

#include "core/base/error.h"
#include "plugin/farm/farm_plan.h"
#include "plugin/farm/farm_status.h"
#include "plugin/farm/local_runner.h"
#include "plugin/farm/slurm.h"
#include "tests/plugin/farm/farm_test_util.h"

namespace hairsr {
namespace {

using namespace farm;
using test::FarmDir;
namespace fs = std::filesystem;

PlanRequest request(const std::vector<fs::path>& scenes, const fs::path& jobDir, int chunk) {
    PlanRequest rq;
    rq.scenes = scenes;
    rq.chunkFrames = chunk;
    rq.jobDir = jobDir;
    rq.hairsrTool = test::hairsrBin();
    rq.bakeTool = test::bakeBin();
    rq.stepTool = test::stepBin();
    return rq;
}

TEST(FarmPlan, ChunksEveryShotIntoStagesThatWaitForEachOther) {
    FarmDir dir("scratch_farm");
    const fs::path a = test::writeShot(dir.path, "a", 10, 20);
    const fs::path b = test::writeShot(dir.path, "b", 4, -20);
    PlanRequest rq = request({a, b}, dir / "job", 4);
    rq.retries = 2;
    rq.method = "interp";
    const Plan p = buildPlan(rq);
    ASSERT_EQ(p.shots.size(), 2u);
    EXPECT_EQ(p.shots[0].name, "a");  // SHOT/scene.json is named after its folder
    EXPECT_EQ(p.shots[1].name, "b");
    const Shot& s = p.shots[0];
    ASSERT_EQ(s.stages.size(), 3u);
    EXPECT_EQ(s.stages[0].name, "guides");
    EXPECT_EQ(s.stages[1].name, "chunk");
    EXPECT_EQ(s.stages[1].after, std::vector<std::string>{"guides"});
    EXPECT_TRUE(s.stages[1].array);
    EXPECT_EQ(s.stages[2].after, std::vector<std::string>{"chunk"});
    const auto& chunks = s.stages[1].steps;
    ASSERT_EQ(chunks.size(), 3u);
    EXPECT_EQ(chunks[0].first, 1);
    EXPECT_EQ(chunks[0].last, 4);
    EXPECT_EQ(chunks[2].first, 9);
    EXPECT_EQ(chunks[2].last, 10);
    EXPECT_EQ(s.stages[0].steps[0].argv,
              (std::vector<std::string>{test::hairsrBin(), "sim", a.string(), "--guides", "-o", s.guides.string(),
                                        "--threads", "1", "--progress", "json"}));
    const std::vector<std::string>& bake = chunks[1].argv;
    EXPECT_EQ(bake[0], test::bakeBin());
    EXPECT_EQ(bake[1], a.string());  // the user's scene, baked as it is
    EXPECT_EQ(bake[2], "--frames");
    EXPECT_EQ(bake[3], "5-8");
    EXPECT_EQ(bake.back(), "interp");
    const std::vector<std::string>& merge = s.stages[2].steps[0].argv;
    EXPECT_EQ(merge[1], "merge");
    EXPECT_EQ(merge[2], chunks[0].output.string());
    EXPECT_NE(std::find(merge.begin(), merge.end(), "1-10"), merge.end());
    EXPECT_EQ(p.shots[1].stages[1].steps.size(), 1u);  // 4 frames, one chunk
    EXPECT_FALSE(fs::exists(dir / "job"));  // building writes nothing

    // The plan file round-trips.
    writeJobFolder(p);
    const Plan q = loadPlan(dir / "job");
    EXPECT_EQ(planToJson(q), planToJson(p));
    EXPECT_EQ(q.retries, 2);
    // Every chunk reads the shot's one guide cache.
    const auto g = std::find(bake.begin(), bake.end(), "--guides");
    ASSERT_NE(g, bake.end());
    EXPECT_EQ(*(g + 1), s.guides.string());
    EXPECT_THROW(writeJobFolder(p), IoError);  // never into an existing folder
}

TEST(FarmPlan, ASceneWithItsOwnGuideCacheNeedsNoGuideStage) {
    FarmDir dir("scratch_farm");
    const fs::path a = test::writeShot(dir.path, "a", 6, 20);
    std::string text = test::slurp(a);
    text.insert(text.rfind('}'), ", \"guides\": {\"cache\": \"dcc_guides.abc\"}");
    std::ofstream(a) << text;
    const Plan p = buildPlan(request({a}, dir / "job", 3));
    const Shot& s = p.shots[0];
    EXPECT_EQ(s.stage("guides"), nullptr);
    ASSERT_NE(s.stage("chunk"), nullptr);
    EXPECT_TRUE(s.stage("chunk")->after.empty());
    const std::vector<std::string>& bake = s.stage("chunk")->steps[0].argv;
    EXPECT_EQ(bake[1], a.string());  // baked as it is, reading the scene's own guide cache
    const auto g = std::find(bake.begin(), bake.end(), "--guides");
    ASSERT_NE(g, bake.end());
    EXPECT_EQ(*(g + 1), (dir / "a" / "dcc_guides.abc").string());
    EXPECT_EQ(s.guides, dir / "a" / "dcc_guides.abc");
}

TEST(FarmPlan, MeshCollidersGetAPrepareStageBesideTheGuidesThatEveryChunkReads) {
    FarmDir dir("scratch_farm");
    const fs::path a = test::writeShot(dir.path, "a", 6, 20, "interp-ftl", true);
    const Plan p = buildPlan(request({a}, dir / "job", 3));
    const Shot& s = p.shots[0];
    ASSERT_EQ(s.stages.size(), 4u);
    EXPECT_EQ(s.stages[0].name, "guides");
    EXPECT_EQ(s.stages[1].name, "prepare");
    EXPECT_TRUE(s.stages[1].after.empty()) << "prepare runs beside the guides";
    EXPECT_EQ(s.stages[2].name, "chunk");
    EXPECT_EQ(s.stages[2].after, (std::vector<std::string>{"guides", "prepare"}));
    EXPECT_EQ(s.setupCache, s.dir / "setup.vdb");
    const Step& prep = s.stages[1].steps.at(0);
    EXPECT_EQ(prep.output, s.setupCache);
    EXPECT_EQ(prep.argv, (std::vector<std::string>{test::bakeBin(), a.string(), "--setup-cache", s.setupCache.string(),
                                                   "--setup-only", "--threads", "1", "--progress", "json"}));
    for (const Step& c : s.stages[2].steps) {
        const auto it = std::find(c.argv.begin(), c.argv.end(), "--setup-cache");
        ASSERT_NE(it, c.argv.end());
        EXPECT_EQ(*(it + 1), s.setupCache.string());
    }
    writeJobFolder(p);
    EXPECT_EQ(planToJson(loadPlan(dir / "job")), planToJson(p));
    // Without a mesh collider: no prepare stage, chunks read no set-up cache.
    const Plan q = buildPlan(request({test::writeShot(dir.path, "b", 6, 20)}, dir / "job2", 3));
    EXPECT_EQ(q.shots[0].stage("prepare"), nullptr);
    EXPECT_TRUE(q.shots[0].setupCache.empty());
    const auto& argv = q.shots[0].stage("chunk")->steps[0].argv;
    EXPECT_EQ(std::find(argv.begin(), argv.end(), "--setup-cache"), argv.end());
    // Deforming mesh colliders only (a sphere head, moving shoulders): every chunk rebuilds
    // their level sets per frame, so nothing is prepared (hairsr-bake --setup-only would write
    // no file, and the step would fail for its missing output).
    const fs::path shoulders = test::exampleDir().parent_path() / "03_shoulders" / "scene.json";
    const Plan d = buildPlan(request({shoulders}, dir / "job3", 6));
    EXPECT_EQ(d.shots[0].stage("prepare"), nullptr);
    EXPECT_TRUE(d.shots[0].setupCache.empty());
}

TEST(FarmPlan, RefusesBadRequestsAndNamesTheScene) {
    FarmDir dir("scratch_farm");
    const fs::path a = test::writeShot(dir.path, "a", 4, 20);
    EXPECT_THROW(buildPlan(request({a}, dir / "job", 0)), ValueError);
    EXPECT_THROW(buildPlan(request({}, dir / "job", 2)), ValueError);
    try {
        buildPlan(request({dir / "missing.json"}, dir / "job", 2));
        ADD_FAILURE();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("missing.json"), std::string::npos) << e.what();
    }
    // Two shots that would write the same output.
    PlanRequest rq = request({a, a}, dir / "job", 2);
    rq.outputDir = dir / "out";
    const Plan p = buildPlan(rq);  // same scene twice: distinct names, distinct outputs
    EXPECT_EQ(p.shots[1].name, "a-2");
    std::ofstream(dir / "list.txt") << "# shots\n\n a/scene.json \n";
    EXPECT_EQ(readShotList(dir / "list.txt"), std::vector<fs::path>{a});
    std::ofstream(dir / "bad.txt") << "nothere.json\n";
    EXPECT_THROW(readShotList(dir / "bad.txt"), IoError);
}

TEST(FarmPlan, JobScriptsQuoteEveryPathAndRunTheStepOfTheirArrayTask) {
    // A job folder and tool path with a space, a quote and a dollar: the script must hand
    // them over as single words, unexpanded.
    FarmDir dir("scratch_farm");
    const fs::path odd = dir / "it's $HOME here";
    fs::create_directories(odd);
    const fs::path echoTool = odd / "fake step";
    std::ofstream(echoTool) << "#!/bin/sh\nfor a in \"$@\"; do printf '%s\\n' \"$a\"; done\n";
    ::chmod(echoTool.c_str(), 0755);
    const fs::path a = test::writeShot(dir.path, "a", 4, 20);
    PlanRequest rq = request({a}, odd / "job", 2);
    rq.stepTool = echoTool;
    const Plan p = buildPlan(rq);
    writeJobFolder(p);
    const Shot& s = p.shots[0];
    const fs::path script = p.scriptFile(s, *s.stage("chunk"));
    ASSERT_TRUE(fs::exists(script));
    setenv("SLURM_ARRAY_TASK_ID", "1", 1);
    const Captured c = runCaptured({"/bin/sh", script.string()}, 10);
    unsetenv("SLURM_ARRAY_TASK_ID");
    ASSERT_TRUE(c.status.ok()) << c.err;
    EXPECT_EQ(c.out, p.jobDir.string() + "\na\nchunk\n1\n");
    // The sbatch command: array of the steps asked for, afterok dependency, the settings.
    Plan q = p;
    q.slurm.partition = "gpu";
    q.slurm.mem = "2G";
    q.slurm.sbatchArgs = {"--qos=low"};
    const auto argv = sbatchCommand(q, s, *s.stage("chunk"), {0, 1}, {"41"});
    auto has = [&](const std::string& w) { return std::find(argv.begin(), argv.end(), w) != argv.end(); };
    EXPECT_TRUE(has("--array=0,1"));
    EXPECT_TRUE(has("--dependency=afterok:41"));
    EXPECT_TRUE(has("--kill-on-invalid-dep=yes"));
    EXPECT_TRUE(has("--partition=gpu"));
    EXPECT_TRUE(has("--mem=2G"));
    EXPECT_TRUE(has("--qos=low"));
    EXPECT_EQ(argv.back(), script.string());
}

TEST(FarmSlurm, ParsesScontrolRecordsOfJobsAndArrayTasks) {
    SchedulerView v;
    parseScontrol("JobId=12 JobName=hairsr.a.guides UserId=root(0) JobState=COMPLETED Reason=None ExitCode=0:0\n"
                  "JobId=14 ArrayJobId=13 ArrayTaskId=1 JobState=FAILED Reason=NonZeroExitCode ExitCode=1:0\n"
                  "JobId=13 ArrayJobId=13 ArrayTaskId=0,2-3%2 JobState=PENDING Reason=Dependency ExitCode=0:0\n"
                  "JobId=15 JobState=CANCELLED Reason=DependencyNeverSatisfied ExitCode=0:0 Command=/a b/c.sh\n",
                  v);
    ASSERT_EQ(v.tasks.size(), 6u);
    EXPECT_EQ(v.tasks["12"].state, "COMPLETED");
    EXPECT_EQ(v.tasks["13_1"].state, "FAILED");
    EXPECT_EQ(v.tasks["13_1"].exitCode, "1:0");
    EXPECT_EQ(v.tasks["13_0"].state, "PENDING");
    EXPECT_EQ(v.tasks["13_3"].reason, "Dependency");
    EXPECT_TRUE(v.tasks["13_2"].active());
    EXPECT_FALSE(v.tasks["15"].active());
    EXPECT_EQ(v.tasks["15"].reason, "DependencyNeverSatisfied");
}

TEST(FarmProcess, ClientCommandsAreKilledAtTheirTimeout) {
    const auto t0 = std::chrono::steady_clock::now();
    const Captured c = runCaptured({"sleep", "30"}, 0.3);
    EXPECT_TRUE(c.status.timedOut);
    EXPECT_FALSE(c.status.ok());
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(20));
    const Captured d = runCaptured({"/bin/sh", "-c", "echo out; echo err >&2; exit 3"}, 10);
    EXPECT_EQ(d.status.code, 3);
    EXPECT_EQ(d.out, "out\n");
    EXPECT_EQ(d.err, "err\n");
    EXPECT_THROW(runCaptured({"/nonexistent/tool"}, 1), IoError);
    EXPECT_EQ(commandLine({"a b", "c", "it's"}), "'a b' c 'it'\\''s'");
}

TEST(FarmCli, DryRunPrintsThePlanAndWritesNothing) {
    FarmDir dir("scratch_farm");
    const fs::path a = test::writeShot(dir.path, "a", 6, 20);
    const Captured c = test::runTool({test::hairsrBin(), "farm", "submit", a.string(), "--chunk-frames", "2", "--job-dir",
                                      (dir / "job").string(), "--dry-run", "--partition", "short"});
    ASSERT_TRUE(c.status.ok()) << c.err;
    EXPECT_NE(c.out.find("shot a: frames 1-6"), std::string::npos) << c.out;
    EXPECT_NE(c.out.find("chunk (array of 3) after guides"), std::string::npos) << c.out;
    EXPECT_NE(c.out.find("--partition=short"), std::string::npos) << c.out;
    EXPECT_FALSE(fs::exists(dir / "job"));
    const Captured u = test::runTool({test::hairsrBin(), "farm", "submit", a.string(), "--job-dir", (dir / "job").string()});
    EXPECT_EQ(u.status.code, 2) << "--chunk-frames is required";
}

TEST(FarmCli, MergeRefusesAnIncompleteSetInOneLine) {
    FarmDir dir("scratch_farm");
    const fs::path a = test::writeShot(dir.path, "a", 4, 20);
    auto bake = [&](const std::string& frames, const std::string& out) {
        const Captured c = test::runTool({test::bakeBin(), a.string(), "--frames", frames, "-o", (dir / out).string(),
                                          "--threads", "1", "--progress", "none"});
        ASSERT_TRUE(c.status.ok()) << c.err;
    };
    bake("1-2", "c0.abc");
    bake("4-4", "c2.abc");
    Captured c = test::runTool({test::hairsrBin(), "merge", (dir / "c0.abc").string(), (dir / "c2.abc").string(), "-o",
                                (dir / "m.abc").string(), "--progress", "none"});
    EXPECT_EQ(c.status.code, 1);
    EXPECT_NE(c.err.find("frames 3-3 are missing"), std::string::npos) << c.err;
    EXPECT_EQ(std::count(c.err.begin(), c.err.end(), '\n'), 1) << c.err;
    bake("3-3", "c1.abc");
    c = test::runTool({test::hairsrBin(), "merge", (dir / "c0.abc").string(), (dir / "c1.abc").string(), "-o",
                       (dir / "m.abc").string(), "--frames", "1-5", "--progress", "json"});
    EXPECT_EQ(c.status.code, 1);
    EXPECT_NE(c.err.find("expected 1-5"), std::string::npos) << c.err;
    EXPECT_NE(c.err.find("\"event\":\"done\",\"ok\":false"), std::string::npos) << c.err;
    EXPECT_FALSE(fs::exists(dir / "m.abc"));
}

/// Step states of one shot from `hairsr farm status --json`.
std::string statusJson(const fs::path& job) {
    const Captured c = test::runTool({test::hairsrBin(), "farm", "status", job.string(), "--json"});
    EXPECT_TRUE(c.status.ok()) << c.err;
    return c.out;
}

TEST(FarmLocal, RetriesReportsTheFailedChunkResumesOnlyWhatIsMissingAndMergesExactly) {
    FarmDir dir("scratch_farm");
    const fs::path a = test::writeShot(dir.path, "a", 8, 30);
    // Chunks 1-3, 4-6, 7-8: 4-6 fails once, 7-8 fails while BROKEN exists.
    const fs::path wrapper = test::writeBakeWrapper(dir.path, "a", "4-6", "a", "7-8");
    std::ofstream(dir / "BROKEN") << "";
    const fs::path job = dir / "job";
    Captured c = test::runTool({test::hairsrBin(), "farm", "submit", a.string(), "--chunk-frames", "3", "--job-dir",
                                job.string(), "--local", "-j", "2", "--retries", "1", "--bake-tool", wrapper.string(),
                                "--output-dir", (dir / "out").string(), "--progress", "plain"},
                               300);
    EXPECT_EQ(c.status.code, 1) << c.err;
    EXPECT_EQ(c.out, job.string() + "\n");  // stdout: the job folder only
    const Plan plan = loadPlan(job);
    const Step& broken = plan.step("a", "chunk", 2);
    EXPECT_NE(c.err.find("a/chunk/2"), std::string::npos) << c.err;
    EXPECT_NE(c.err.find(broken.log.string()), std::string::npos) << c.err;
    EXPECT_FALSE(fs::exists(dir / "out" / "a.abc")) << "the merge ran on an incomplete set";
    EXPECT_EQ(test::callsOf(dir.path, "a", "4-6"), 2) << "the chunk that failed once was retried";
    EXPECT_EQ(test::callsOf(dir.path, "a", "7-8"), 2) << "1 + --retries 1 attempts";
    EXPECT_NE(test::slurp(broken.log).find("injected failure: BROKEN exists"), std::string::npos);

    // status names the failed chunk and its log.
    const std::string js = statusJson(job);
    EXPECT_NE(js.find("\"state\": \"failed\""), std::string::npos) << js;
    EXPECT_NE(js.find(broken.log.string()), std::string::npos) << js;
    c = test::runTool({test::hairsrBin(), "farm", "status", job.string()});
    EXPECT_NE(c.out.find("chunks 2/3 done, 1 failed"), std::string::npos) << c.out;
    EXPECT_NE(c.out.find("failed chunk 2 (frames 7-8): failed after 2 attempt(s), last exit 4; log " + broken.log.string()),
              std::string::npos)
        << c.out;

    // Fix the cause and resume: only chunk 2 and the merge run.
    const auto guidesTime = fs::last_write_time(plan.shots[0].guides);
    const auto chunk0Time = fs::last_write_time(plan.step("a", "chunk", 0).output);
    fs::remove(dir / "BROKEN");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    c = test::runTool({test::hairsrBin(), "farm", "resume", job.string(), "--progress", "plain"}, 300);
    ASSERT_TRUE(c.status.ok()) << c.err;
    EXPECT_EQ(test::callsOf(dir.path, "a", "1-3"), 1);
    EXPECT_EQ(test::callsOf(dir.path, "a", "4-6"), 2);
    EXPECT_EQ(test::callsOf(dir.path, "a", "7-8"), 3);
    EXPECT_EQ(fs::last_write_time(plan.shots[0].guides), guidesTime);
    EXPECT_EQ(fs::last_write_time(plan.step("a", "chunk", 0).output), chunk0Time);
    ASSERT_TRUE(fs::exists(dir / "out" / "a.abc"));
    c = test::runTool({test::hairsrBin(), "farm", "resume", job.string()});
    EXPECT_TRUE(c.status.ok());
    EXPECT_NE(c.err.find("merged already"), std::string::npos) << c.err;

    // The merged cache is the whole bake, sample for sample.
    c = test::runTool({test::bakeBin(), a.string(), "-o", (dir / "whole.abc").string(), "--threads", "1", "--progress",
                       "none"});
    ASSERT_TRUE(c.status.ok()) << c.err;
    test::expectSameCache(dir / "out" / "a.abc", dir / "whole.abc", {3, 6});
}

TEST(FarmLocal, PrepareBuildsTheSetupCacheOnceChunksReadItAndResumeReusesIt) {
    FarmDir dir("scratch_farm");
    const fs::path a = test::writeShot(dir.path, "a", 6, 30, "interp-ftl", true);
    const fs::path wrapper = test::writeBakeWrapper(dir.path, "-", "-", "-", "-");
    const fs::path job = dir / "job";
    Captured c = test::runTool({test::hairsrBin(), "farm", "submit", a.string(), "--chunk-frames", "2", "--job-dir",
                                job.string(), "--local", "-j", "2", "--bake-tool", wrapper.string(), "--output-dir",
                                (dir / "out").string(), "--progress", "json"},
                               300);
    ASSERT_TRUE(c.status.ok()) << c.err;
    EXPECT_NE(c.err.find("\"state\":\"done\",\"step\":\"a/prepare/0\""), std::string::npos) << c.err;
    const Plan plan = loadPlan(job);
    const fs::path setup = plan.shots[0].setupCache;
    ASSERT_TRUE(fs::is_regular_file(setup));
    // The prepare step ran once (the wrapper logs "SHOT $3": $3 is the cache file for it) and
    // every chunk read its level set instead of building one (its --stats table in its log).
    EXPECT_EQ(test::callsOf(dir.path, "a", setup.string()), 1);
    for (const Step& st : plan.shots[0].stage("chunk")->steps) {
        const std::string log = test::slurp(st.log);
        auto stat = [&](const std::string& key) {  // the value of a --stats row
            const size_t at = log.find(key);
            if (at == std::string::npos) return -1.0;
            return std::stod(log.substr(at + key.size(), log.find('\n', at) - at - key.size()));
        };
        EXPECT_EQ(stat("level sets from the set-up cache"), 1.0) << log;
        EXPECT_EQ(stat("level sets built"), 0.0) << log;
    }
    // status shows the prepare stage.
    c = test::runTool({test::hairsrBin(), "farm", "status", job.string()});
    EXPECT_NE(c.out.find("prepare 1/1 done"), std::string::npos) << c.out;
    EXPECT_NE(statusJson(job).find("\"stage\": \"prepare\""), std::string::npos);

    // The merged cache is the whole bake without any set-up cache, sample for sample.
    c = test::runTool({test::bakeBin(), a.string(), "-o", (dir / "whole.abc").string(), "--threads", "1", "--progress",
                       "none"});
    ASSERT_TRUE(c.status.ok()) << c.err;
    test::expectSameCache(dir / "out" / "a.abc", dir / "whole.abc", {2, 4});

    // Lose a chunk and the merged cache: resume redoes them, not the prepare step.
    const auto setupTime = fs::last_write_time(setup);
    fs::remove(plan.step("a", "chunk", 1).output);
    fs::remove(dir / "out" / "a.abc");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    c = test::runTool({test::hairsrBin(), "farm", "resume", job.string(), "--progress", "plain"}, 300);
    ASSERT_TRUE(c.status.ok()) << c.err;
    EXPECT_EQ(test::callsOf(dir.path, "a", setup.string()), 1) << "the finished prepare step is reused";
    EXPECT_EQ(fs::last_write_time(setup), setupTime);
    EXPECT_EQ(test::callsOf(dir.path, "a", "3-4"), 2);
    EXPECT_EQ(test::callsOf(dir.path, "a", "1-2"), 1);
    test::expectSameCache(dir / "out" / "a.abc", dir / "whole.abc", {2, 4});
}

TEST(FarmLocal, RunsAnyStageListInDependencyOrder) {
    // A per-shot stage added to the plan (as a set-up cache would be) needs nothing from the
    // runner: chunks wait for both guides and prepare, the merge for the chunks.
    FarmDir dir("scratch_farm");
    const fs::path a = test::writeShot(dir.path, "a", 6, 20);
    Plan p = buildPlan(request({a}, dir / "job", 2));
    Shot& s = p.shots[0];
    Stage prepare;
    prepare.name = "prepare";
    Step ps = s.stages[0].steps[0];
    ps.stage = "prepare";
    ps.output = s.dir / "setup.bin";
    ps.log = p.jobDir / "logs" / "a.prepare.000.log";
    ps.state = p.jobDir / "state" / "a.prepare.000.json";
    prepare.steps.push_back(ps);
    s.stages.insert(s.stages.begin() + 1, prepare);
    s.stages[2].after = {"guides", "prepare"};
    const fs::path order = dir / "ORDER";
    for (Stage& st : s.stages)
        for (Step& x : st.steps)
            x.argv = {"/bin/sh", "-c", "echo \"$0\" >> \"$1\"; sleep 0.2; : > \"$2\"", x.id(), order.string(),
                      x.output.string()};
    writeJobFolder(p);
    std::vector<std::string> events;
    const LocalRunSummary sum =
        runLocal(p, 3, [&](const LocalEvent& e) { if (e.kind == LocalEvent::Done) events.push_back(e.step->id()); });
    ASSERT_TRUE(sum.ok()) << test::slurp(order);
    EXPECT_EQ(sum.done, 6);
    std::istringstream in(test::slurp(order));
    std::vector<std::string> ran;
    for (std::string l; std::getline(in, l);) ran.push_back(l);
    ASSERT_EQ(ran.size(), 6u);
    auto pos = [&](const std::string& id) { return std::find(ran.begin(), ran.end(), id) - ran.begin(); };
    for (int i = 0; i < 3; ++i) {
        const std::string c = "a/chunk/" + std::to_string(i);
        EXPECT_GT(pos(c), pos("a/guides/0"));
        EXPECT_GT(pos(c), pos("a/prepare/0"));
        EXPECT_LT(pos(c), pos("a/merge/0"));
    }
    EXPECT_EQ(ran.back(), "a/merge/0");
    // Run again: everything is reused.
    const LocalRunSummary again = runLocal(p, 3, {});
    EXPECT_EQ(again.reused, 6);
    EXPECT_EQ(again.done, 0);
}

TEST(FarmLocal, CancelStopsALocalRun) {
    FarmDir dir("scratch_farm");
    const fs::path a = test::writeShot(dir.path, "a", 4, 30);
    const fs::path hang = dir / "hang.sh";
    std::ofstream(hang) << "#!/bin/sh\nexec sleep 120\n";
    ::chmod(hang.c_str(), 0755);
    const fs::path job = dir / "job";
    ChildProcess run = ChildProcess::start({test::hairsrBin(), "farm", "submit", a.string(), "--chunk-frames", "2",
                                            "--job-dir", job.string(), "--local", "-j", "2", "--retries", "0",
                                            "--bake-tool", hang.string(), "--progress", "none"},
                                           dir / "run.log");
    // Wait (bounded) until both chunks run.
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    JobStatus js;
    bool running = false;
    while (!running && std::chrono::steady_clock::now() < end) {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        if (!fs::exists(job / "plan.json")) continue;
        js = jobStatus(loadPlan(job));
        running = !js.shots.empty() && js.shots[0].count("chunk", StepPhase::Running) == 2;
    }
    if (!running) {
        run.signal(SIGKILL);
        run.wait();
        FAIL() << "the chunks never ran: " << test::slurp(dir / "run.log");
    }
    EXPECT_NE(js.localRunner, 0);
    const Captured c = test::runTool({test::hairsrBin(), "farm", "cancel", job.string()});
    ASSERT_TRUE(c.status.ok()) << c.err;
    EXPECT_NE(c.err.find("cancelled local run, pid"), std::string::npos) << c.err;
    const ExitStatus es = run.wait();
    EXPECT_EQ(es.code, 1) << test::slurp(dir / "run.log");
    js = jobStatus(loadPlan(job));
    EXPECT_EQ(js.localRunner, 0);
    EXPECT_EQ(js.shots[0].count("chunk", StepPhase::Cancelled), 2);
    EXPECT_FALSE(js.shots[0].merged);
    EXPECT_EQ(js.active(), 0);
}

}  // namespace
}  // namespace hairsr
