// SPDX-License-Identifier: GPL-3.0-or-later
// The farm against a real Slurm (run through with_slurm.sh, which sets SLURM_CONF): two shots
// in 4 chunks each, a chunk that fails once and is retried, a chunk that always fails (no
// merged cache, status names it and its log), resume after the fix (finished chunks and the
// guide cache reused), merged caches equal in every sample to whole bakes; and cancel.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "plugin/farm/farm_plan.h"
#include "plugin/farm/farm_status.h"
#include "tests/plugin/farm/farm_test_util.h"

namespace hairsr {
namespace {

using namespace farm;
using test::FarmDir;
namespace fs = std::filesystem;

void requireSlurm() {
    if (!std::getenv("SLURM_CONF")) GTEST_SKIP() << "no SLURM_CONF: run through tests/plugin/farm/with_slurm.sh";
}

/// Polls the job folder until nothing is queued or running (bounded: a dead daemon fails the
/// test instead of hanging it).
JobStatus waitIdle(const Plan& plan, double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(int64_t(seconds * 1000));
    JobStatus js;
    for (;;) {
        js = jobStatus(plan);
        if (!js.schedulerError.empty()) {
            ADD_FAILURE() << "Slurm did not answer: " << js.schedulerError;
            return js;
        }
        if (js.active() == 0) return js;
        if (std::chrono::steady_clock::now() > end) {
            ADD_FAILURE() << plan.jobDir << ": still " << js.active() << " step(s) active after " << seconds << " s";
            return js;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
}

const StepStatus& statusOf(const JobStatus& js, const std::string& id) {
    for (const ShotStatus& s : js.shots)
        for (const StepStatus& x : s.steps)
            if (x.step->id() == id) return x;
    throw std::runtime_error("no step " + id);
}

TEST(FarmSlurm, TwoShotsInFourChunksRetryFailResumeAndMergeExactly) {
    requireSlurm();
    FarmDir dir("scratch_farm_slurm");
    const fs::path a = test::writeShot(dir.path, "a", 8, 30);
    const fs::path b = test::writeShot(dir.path, "b", 8, -25, "sr");  // the main job's method
    // Chunks 1-2, 3-4, 5-6, 7-8. Shot a's chunk 3-4 fails once; shot b's chunk 5-6 fails
    // while BROKEN exists.
    const fs::path wrapper = test::writeBakeWrapper(dir.path, "a", "3-4", "b", "5-6");
    std::ofstream(dir / "BROKEN") << "";
    const fs::path job = dir / "job";
    const auto t0 = std::chrono::steady_clock::now();
    Captured c = test::runTool({test::hairsrBin(), "farm", "submit", a.string(), b.string(), "--chunk-frames", "2",
                                "--job-dir", job.string(), "--retries", "1", "--bake-tool", wrapper.string(),
                                "--output-dir", (dir / "out").string(), "--time", "10:00", "--mem", "500M",
                                "--progress", "json"});
    ASSERT_TRUE(c.status.ok()) << c.err;
    EXPECT_EQ(c.out, job.string() + "\n");
    EXPECT_NE(c.err.find("\"event\":\"submitted\""), std::string::npos) << c.err;
    const Plan plan = loadPlan(job);
    JobStatus js = waitIdle(plan, 150);
    std::printf("[farm slurm] submit to idle with one failing shot: %.1f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());

    // Shot a: its flaky chunk was retried inside its job, the shot is merged.
    EXPECT_TRUE(js.shots[0].merged) << test::slurp(plan.step("a", "chunk", 1).log);
    EXPECT_EQ(test::callsOf(dir.path, "a", "3-4"), 2);
    StepState st;
    ASSERT_TRUE(readStepState(plan.step("a", "chunk", 1), st));
    EXPECT_EQ(st.attempt, 2);
    EXPECT_FALSE(st.job.empty()) << "the state names its Slurm job";
    // Shot b: chunk 2 failed after its retries, the merge never ran, and status says so.
    const Step& broken = plan.step("b", "chunk", 2);
    EXPECT_FALSE(js.shots[1].merged);
    EXPECT_FALSE(fs::exists(dir / "out" / "b.abc")) << "the merge ran on an incomplete set";
    EXPECT_EQ(statusOf(js, "b/chunk/2").phase, StepPhase::Failed);
    EXPECT_EQ(statusOf(js, "b/merge/0").phase, StepPhase::Cancelled) << statusOf(js, "b/merge/0").detail;
    EXPECT_EQ(test::callsOf(dir.path, "b", "5-6"), 2);
    c = test::runTool({test::hairsrBin(), "farm", "status", job.string()});
    ASSERT_TRUE(c.status.ok()) << c.err;
    EXPECT_NE(c.out.find("shot b: guides 1/1 done; chunks 3/4 done, 1 failed"), std::string::npos) << c.out;
    EXPECT_NE(c.out.find("failed chunk 2 (frames 5-6): failed after 2 attempt(s), last exit 4"), std::string::npos)
        << c.out;
    EXPECT_NE(c.out.find("log " + broken.log.string()), std::string::npos) << c.out;
    EXPECT_NE(test::slurp(broken.log).find("injected failure: BROKEN exists"), std::string::npos);

    // Fix the cause; resume submits only b's chunk 2 and b's merge.
    const auto guidesTime = fs::last_write_time(plan.shots[1].guides);
    const auto chunkTime = fs::last_write_time(plan.step("b", "chunk", 0).output);
    fs::remove(dir / "BROKEN");
    c = test::runTool({test::hairsrBin(), "farm", "resume", job.string(), "--progress", "json"});
    ASSERT_TRUE(c.status.ok()) << c.err;
    EXPECT_NE(c.err.find("\"stage\":\"chunk\""), std::string::npos) << c.err;
    EXPECT_NE(c.err.find("\"tasks\":[2]"), std::string::npos) << c.err;
    EXPECT_EQ(c.err.find("\"stage\":\"guides\""), std::string::npos) << c.err;
    js = waitIdle(plan, 120);
    EXPECT_TRUE(js.complete());
    for (const char* frames : {"1-2", "3-4", "7-8"}) EXPECT_EQ(test::callsOf(dir.path, "b", frames), 1) << frames;
    EXPECT_EQ(test::callsOf(dir.path, "b", "5-6"), 3);
    EXPECT_EQ(fs::last_write_time(plan.shots[1].guides), guidesTime);
    EXPECT_EQ(fs::last_write_time(plan.step("b", "chunk", 0).output), chunkTime);

    // Both merged caches equal single bakes of the whole shots, sample for sample.
    for (const auto& [shot, scene] : {std::pair<std::string, fs::path>{"a", a}, {"b", b}}) {
        const fs::path whole = dir / (shot + "-whole.abc");
        c = test::runTool({test::bakeBin(), scene.string(), "-o", whole.string(), "--threads", "1", "--progress", "none"});
        ASSERT_TRUE(c.status.ok()) << c.err;
        SCOPED_TRACE("shot " + shot);
        test::expectSameCache(dir / "out" / (shot + ".abc"), whole, {2, 4, 6});
    }
}

TEST(FarmSlurm, CancelStopsEveryJobOfTheFolder) {
    requireSlurm();
    FarmDir dir("scratch_farm_slurm");
    const fs::path a = test::writeShot(dir.path, "a", 4, 30);
    // A bake tool that hangs: the chunks run until cancelled.
    const fs::path hang = dir / "hang.sh";
    std::ofstream(hang) << "#!/bin/sh\nsleep 120\n";
    ::chmod(hang.c_str(), 0755);
    const fs::path job = dir / "job";
    Captured c = test::runTool({test::hairsrBin(), "farm", "submit", a.string(), "--chunk-frames", "2", "--job-dir",
                                job.string(), "--bake-tool", hang.string(), "--retries", "0", "--progress", "none"});
    ASSERT_TRUE(c.status.ok()) << c.err;
    const Plan plan = loadPlan(job);
    // Wait (bounded) until the chunks run.
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    JobStatus js;
    do {
        std::this_thread::sleep_for(std::chrono::milliseconds(250));
        js = jobStatus(plan);
        ASSERT_TRUE(js.schedulerError.empty()) << js.schedulerError;
    } while (js.shots[0].count("chunk", StepPhase::Running) < 2 && std::chrono::steady_clock::now() < end);
    ASSERT_EQ(js.shots[0].count("chunk", StepPhase::Running), 2);
    c = test::runTool({test::hairsrBin(), "farm", "cancel", job.string()});
    ASSERT_TRUE(c.status.ok()) << c.err;
    EXPECT_NE(c.err.find("cancelled slurm job"), std::string::npos) << c.err;
    js = waitIdle(plan, 60);
    EXPECT_EQ(js.shots[0].count("chunk", StepPhase::Cancelled), 2);
    EXPECT_EQ(statusOf(js, "a/merge/0").phase, StepPhase::Cancelled);
    EXPECT_FALSE(js.shots[0].merged);
    c = test::runTool({test::hairsrBin(), "farm", "cancel", job.string()});
    EXPECT_NE(c.err.find("nothing"), std::string::npos) << c.err;
}

}  // namespace
}  // namespace hairsr
