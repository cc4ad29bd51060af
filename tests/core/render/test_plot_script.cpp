// SPDX-License-Identifier: GPL-3.0-or-later
// The matplotlib scripts (scripts/plot_bench.py, plot_scaling.py, plot_loss.py) on small CSVs in a
// temporary folder: a PNG of the expected pixel size, and a bad CSV refused with one clear line
// and a non-zero exit (no picture left behind); and the runner of core/render/plot_script.h.
// Needs Debian's python3-matplotlib (scripts/setup.sh installs it).
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/base/error.h"
#include "core/render/plot_script.h"

namespace fs = std::filesystem;
using namespace hairsr;

namespace {

const fs::path kScripts = fs::path(HAIRSR_SOURCE_DIR) / "scripts";

bool haveMatplotlib() {
    return std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0;
}

#define NEED_MATPLOTLIB()                                                                              \
    if (!haveMatplotlib()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib "               \
                                           "(apt-get install python3-matplotlib; scripts/setup.sh does)"

fs::path tempDir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("hairsr_plot_script_" + name + "_" + std::to_string(getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

void writeFile(const fs::path& p, const std::string& text) {
    std::ofstream(p, std::ios::binary) << text;
}

// Runs a command; returns the exit status, its stderr in `err`.
int run(const std::string& cmd, std::string* err = nullptr) {
    const std::string errFile = (fs::temp_directory_path() / ("hairsr_plot_err_" + std::to_string(getpid()))).string();
    const int rc = std::system((cmd + " >/dev/null 2>" + errFile).c_str());
    if (err) {
        std::ifstream in(errFile);
        std::stringstream ss;
        ss << in.rdbuf();
        *err = ss.str();
    }
    fs::remove(errFile);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

struct PngSize {
    bool ok = false;
    uint32_t width = 0, height = 0;
};

// The PNG signature and the IHDR chunk's width and height.
PngSize pngSize(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    unsigned char b[24] = {};
    in.read(reinterpret_cast<char*>(b), 24);
    PngSize s;
    const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (!in || std::equal(sig, sig + 8, b) == false || std::string(reinterpret_cast<char*>(b + 12), 4) != "IHDR")
        return s;
    s.ok = true;
    s.width = (uint32_t(b[16]) << 24) | (uint32_t(b[17]) << 16) | (uint32_t(b[18]) << 8) | b[19];
    s.height = (uint32_t(b[20]) << 24) | (uint32_t(b[21]) << 16) | (uint32_t(b[22]) << 8) | b[23];
    return s;
}

std::string script(const char* name) {
    return "/usr/bin/python3 " + (kScripts / name).string();
}

const char* kBenchCsv =
    "scene,strands,method,variant,pos_err_mean_mm,pos_err_mean_pct,pos_err_p95_mm,len_err_mean,len_err_max,"
    "penetration_pct,jitter_ratio,ms_per_frame,peak_rss_mb,bytes_written\n"
    "s0,200,sim,gt,0,0,0,1e-07,1e-06,0,1,500,100,1000\n"
    "s0,200,sim,substeps=2,4,1.5,9,1e-07,1e-06,0,0.9,300,100,1000\n"
    "s0,200,sim,\"substeps=1,iterations=1\",8,3.1,12,1e-07,1e-06,0,0.8,200,100,1000\n"
    "s0,200,interp,guides=24,9,3.3,20,0.01,0.1,2,0.8,120,90,1000\n"
    "s0,200,field,guides=24,6,2.2,15,1e-07,1e-06,0,0.8,130,90,1000\n"
    "s0,800,sim,gt,0,0,0,1e-07,1e-06,0,1,2000,100,4000\n"
    "s0,800,interp,guides=24,9,3.4,20,0.01,0.1,2,0.8,150,90,4000\n"
    "s0,800,field,guides=24,6,2.3,15,1e-07,1e-06,0,0.8,160,90,4000\n";

}  // namespace

TEST(PlotBenchScript, DrawsAPanelPerSizeAtTheDefaultAndTheRequestedSize) {
    NEED_MATPLOTLIB();
    const fs::path d = tempDir("bench");
    writeFile(d / "b.csv", kBenchCsv);
    std::string err;
    ASSERT_EQ(run(script("plot_bench.py") + " " + (d / "b.csv").string() + " -o " + (d / "b.png").string(), &err), 0)
        << err;
    PngSize s = pngSize(d / "b.png");
    ASSERT_TRUE(s.ok);
    EXPECT_EQ(s.width, 260u + 440u * 2);  // two sizes: two panels
    EXPECT_EQ(s.height, 120u + 480u);     // one scene
    ASSERT_EQ(run(script("plot_bench.py") + " " + (d / "b.csv").string() + " -o " + (d / "c.png").string() +
                      " --size 900x500 --title 'a title'",
                  &err),
              0)
        << err;
    s = pngSize(d / "c.png");
    ASSERT_TRUE(s.ok);
    EXPECT_EQ(s.width, 900u);
    EXPECT_EQ(s.height, 500u);
    fs::remove_all(d);
}

TEST(PlotBenchScript, BadCsvIsRefusedWithOneLineAndNoPicture) {
    NEED_MATPLOTLIB();
    const fs::path d = tempDir("bench_bad");
    const std::string png = (d / "x.png").string();
    struct Case {
        const char* csv;
        const char* says;
    } cases[] = {
        {"strands,method,variant\n200,sim,gt\n", "missing column(s) pos_err_mean_pct, ms_per_frame"},
        {"strands,method,variant,pos_err_mean_pct,ms_per_frame\n200,interp,g,abc,10\n",
         "column pos_err_mean_pct: 'abc' is not a number"},
        {"strands,method,variant,pos_err_mean_pct,ms_per_frame\n200,interp,g,3,0\n", "must be > 0 (log axis)"},
        {"strands,method,variant,pos_err_mean_pct,ms_per_frame\n200,interp,g,3\n", "4 cells, the header has 5"},
        {"strands,method,variant,pos_err_mean_pct,ms_per_frame\n", "no data rows"},
        {"", "empty"},
        {"strands,method,variant,pos_err_mean_pct,ms_per_frame\n200,sim,gt,0,10\n", "only ground-truth rows"},
    };
    for (const Case& c : cases) {
        writeFile(d / "x.csv", c.csv);
        std::string err;
        EXPECT_EQ(run(script("plot_bench.py") + " " + (d / "x.csv").string() + " -o " + png, &err), 1) << c.csv;
        EXPECT_NE(err.find("plot_bench.py: "), std::string::npos) << err;
        EXPECT_NE(err.find("x.csv"), std::string::npos) << err;  // names the file
        EXPECT_NE(err.find(c.says), std::string::npos) << err;
        EXPECT_EQ(err.find("Traceback"), std::string::npos) << err;
        EXPECT_FALSE(fs::exists(png));
    }
    std::string err;
    EXPECT_NE(run(script("plot_bench.py") + " " + (d / "missing.csv").string() + " -o " + png, &err), 0);
    EXPECT_NE(err.find("cannot read"), std::string::npos) << err;
    fs::remove_all(d);
}

TEST(PlotScalingScript, LogLogPngWithAndWithoutMemoryAndEmptyCells) {
    NEED_MATPLOTLIB();
    const fs::path d = tempDir("scaling");
    writeFile(d / "t.csv", "strands,bake_ms_per_frame,sim_ms_per_frame\n1000,50,200\n10000,120,\n100000,900,\n");
    std::string err;
    ASSERT_EQ(run(script("plot_scaling.py") + " " + (d / "t.csv").string() + " -o " + (d / "t.png").string(), &err), 0)
        << err;
    PngSize s = pngSize(d / "t.png");
    ASSERT_TRUE(s.ok);
    EXPECT_EQ(s.width, 800u);
    EXPECT_EQ(s.height, 560u);
    // Memory columns (in another order, one empty cell) add a second panel.
    writeFile(d / "m.csv",
              "sim_rss_mb,strands,sim_ms_per_frame,bake_ms_per_frame,bake_rss_mb\n300,1000,200,50,250\n,10000,,120,400\n");
    ASSERT_EQ(run(script("plot_scaling.py") + " " + (d / "m.csv").string() + " -o " + (d / "m.png").string(), &err), 0)
        << err;
    s = pngSize(d / "m.png");
    ASSERT_TRUE(s.ok);
    EXPECT_EQ(s.width, 1400u);
    EXPECT_EQ(s.height, 560u);
    ASSERT_EQ(run(script("plot_scaling.py") + " " + (d / "m.csv").string() + " -o " + (d / "n.png").string() +
                      " --size 640x400",
                  &err),
              0)
        << err;
    s = pngSize(d / "n.png");
    EXPECT_EQ(s.width, 640u);
    EXPECT_EQ(s.height, 400u);
    fs::remove_all(d);
}

TEST(PlotScalingScript, BadCsvIsRefusedWithOneLineAndNoPicture) {
    NEED_MATPLOTLIB();
    const fs::path d = tempDir("scaling_bad");
    const std::string png = (d / "x.png").string();
    struct Case {
        const char* csv;
        const char* says;
    } cases[] = {
        {"strands,bake_ms_per_frame\n1000,5\n", "missing column(s) sim_ms_per_frame"},
        {"strands,bake_ms_per_frame,sim_ms_per_frame\n1000,fast,5\n", "'fast' is not a number"},
        {"strands,bake_ms_per_frame,sim_ms_per_frame\n0,5,5\n", "must be > 0"},
        {"strands,bake_ms_per_frame,sim_ms_per_frame\n1000,5,5\n1000,6,6\n", "appears twice"},
        {"strands,bake_ms_per_frame,sim_ms_per_frame\n1000,,\n", "no measured ms per frame"},
        {"strands,bake_ms_per_frame,sim_ms_per_frame\n,5,5\n", "column strands is empty"},
    };
    for (const Case& c : cases) {
        writeFile(d / "x.csv", c.csv);
        std::string err;
        EXPECT_EQ(run(script("plot_scaling.py") + " " + (d / "x.csv").string() + " -o " + png, &err), 1) << c.csv;
        EXPECT_NE(err.find("plot_scaling.py: "), std::string::npos) << err;
        EXPECT_NE(err.find(c.says), std::string::npos) << err;
        EXPECT_EQ(err.find("Traceback"), std::string::npos) << err;
        EXPECT_FALSE(fs::exists(png));
    }
    writeFile(d / "x.csv", "strands,bake_ms_per_frame,sim_ms_per_frame\n1000,5,5\n");
    std::string err;
    EXPECT_NE(run(script("plot_scaling.py") + " " + (d / "x.csv").string() + " -o " + png + " --size 3x3", &err), 0);
    EXPECT_NE(err.find("--size"), std::string::npos) << err;
    fs::remove_all(d);
}

TEST(PlotLossScript, TwoLogsAndABaselineGiveThePngAndBadLogsAreRefused) {
    NEED_MATPLOTLIB();
    const fs::path d = tempDir("loss");
    std::string log = "step,train_loss,learning_rate,val_rms,kept\n0,,,0.02,\n";
    for (int i = 1; i <= 60; ++i)
        log += std::to_string(i) + "," + std::to_string(0.02 / i) + ",1e-4," + (i % 20 == 0 ? "0.015" : "") + ",\n";
    writeFile(d / "small.hsrm.loss.csv", log);
    writeFile(d / "old.loss.csv", "step,train_loss,learning_rate,val_rms\n1,0.5,1e-4,0.03\n2,0.4,1e-4,\n3,0.3,1e-4,0.02\n");
    std::string err;
    ASSERT_EQ(run(script("plot_loss.py") + " " + (d / "small.hsrm.loss.csv").string() + " " + (d / "old.loss.csv").string() +
                      " -o " + (d / "l.png").string() + " --baseline-mm 19.3",
                  &err),
              0)
        << err;
    PngSize s = pngSize(d / "l.png");
    ASSERT_TRUE(s.ok);
    EXPECT_EQ(s.width, 900u);
    EXPECT_EQ(s.height, 840u);
    const std::string png = (d / "x.png").string();
    writeFile(d / "bad.csv", "step,train_loss,learning_rate,val_rms\n1,,1e-4,0.03\n");
    EXPECT_EQ(run(script("plot_loss.py") + " " + (d / "bad.csv").string() + " -o " + png, &err), 1);
    EXPECT_NE(err.find("no training steps"), std::string::npos) << err;
    writeFile(d / "bad.csv", "step,loss\n1,2\n");
    EXPECT_EQ(run(script("plot_loss.py") + " " + (d / "bad.csv").string() + " -o " + png, &err), 1);
    EXPECT_NE(err.find("missing column(s) train_loss, val_rms"), std::string::npos) << err;
    EXPECT_EQ(err.find("Traceback"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(png));
    fs::remove_all(d);
}

TEST(PlotScript, RunnerDrawsOrSaysWhatToInstall) {
    NEED_MATPLOTLIB();
    const fs::path d = tempDir("runner");
    writeFile(d / "b.csv", kBenchCsv);
    const std::string png = (d / "b.png").string();
    ASSERT_FALSE(findPlotScript("plot_bench.py").empty());
    EXPECT_TRUE(findPlotScript("no_such_script.py").empty());
    EXPECT_THROW(runPlotScript("no_such_script.py", {}), IoError);

    unsetenv("HAIRSR_PLOT_PYTHON");
    EXPECT_FALSE(findPlotPython().empty());
    PlotScriptRun r = runPlotScript("plot_bench.py", {(d / "b.csv").string(), "-o", png});
    EXPECT_TRUE(r.drawn);
    EXPECT_TRUE(r.reason.empty());
    EXPECT_TRUE(pngSize(png).ok);
    fs::remove(png);

    // No interpreter: nothing drawn, no error, the command to run and what to install.
    setenv("HAIRSR_PLOT_PYTHON", "none", 1);
    EXPECT_EQ(findPlotPython(), "");
    r = runPlotScript("plot_bench.py", {(d / "b.csv").string(), "-o", png});
    EXPECT_FALSE(r.drawn);
    EXPECT_NE(r.reason.find("python3-matplotlib"), std::string::npos);
    EXPECT_NE(r.command.find("plot_bench.py"), std::string::npos);
    EXPECT_NE(r.command.find(png), std::string::npos);
    EXPECT_FALSE(fs::exists(png));
    setenv("HAIRSR_PLOT_PYTHON", "/no/such/python3", 1);
    EXPECT_EQ(findPlotPython(), "");
    unsetenv("HAIRSR_PLOT_PYTHON");

    // A CSV the script refuses: IoError quoting the script's line.
    writeFile(d / "bad.csv", "strands\n1\n");
    try {
        runPlotScript("plot_bench.py", {(d / "bad.csv").string(), "-o", png});
        ADD_FAILURE() << "no error";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("missing column(s)"), std::string::npos) << e.what();
    }
    fs::remove_all(d);
}
