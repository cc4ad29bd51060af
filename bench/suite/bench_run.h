// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr bench`: every method against the full simulation on held-out scenes, side by side in
// one run (docs/benchmarks.md). Each method runs as a child `hairsr-bake` process, so that its
// time is end to end (set-up, guide simulation, dense frames, cache writing) and its peak RSS
// is its own (wait4 rusage); its cache is then read back frame by frame against the ground
// truth's (bench_metrics.h). The ground truth is the full simulation of every dense strand at
// the cheapest substep count whose result moves by less than 1% of strand length (mean over
// samples and frames) when the substeps double, found on the smallest size of each scene. Every
// guide method simulates its guides at that same count (converged guides: the error left is the
// synthesis's), and `field` runs once more on the scene's cheap guides (sim.substeps).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "bench/suite/bench_metrics.h"
#include "core/base/progress.h"
#include "core/render/plot_script.h"
#include "core/scene/enums.h"

namespace hairsr {

struct BenchOptions {
    std::vector<uint32_t> sizes{4000, 16000, 100000};  ///< dense strand counts
    uint32_t samples = 32;           ///< points per strand
    uint32_t guides = 256;           ///< guides chosen from each dense groom
    int frames = 24;                 ///< frames per scene (>= 3)
    int scenes = 1;                  ///< held-out scenes of the procedural family's bench split
    int lrSize = 16, hrSize = 32;    ///< geometry-image grids
    /// Methods to run; Method::Sim is the full simulation's cheaper settings (the ground truth
    /// always runs).
    std::vector<Method> methods{Method::Sim,   Method::Interp,   Method::InterpFtl, Method::Follow, Method::Paper,
                                Method::PaperTri, Method::Delaunay, Method::Field,     Method::Sr};
    std::vector<int> substepCandidates{2, 4, 8, 16, 32};  ///< ground-truth search, increasing
    double convergence = 0.01;       ///< fraction of strand length
    /// SR models as (variant, file); empty = "default" (the shipped model) plus models/small
    /// and models/large when present.
    std::vector<std::pair<std::string, std::filesystem::path>> models;
    std::filesystem::path work;      ///< empty: a temporary folder
    bool keep = false;               ///< keep the work folder (scenes, caches, logs)
    int threads = 0;                 ///< passed to every hairsr-bake (0 = all cores)
    bool writeOnly = true;           ///< also time just writing the frames (per size)
    /// Every write through the page cache, in the bakes (hairsr-bake --cached-writes) and in the
    /// write-only baseline; default: their samples go around it (CurveCacheOptions).
    bool cachedWrites = false;
    std::filesystem::path bakeExe;   ///< empty: hairsr-bake beside the running executable
    MetricsOptions metrics;
    std::string command;             ///< the command line, for the report
    /// Throws ValueError naming the option.
    void validate() const;
};

/// One (scene, size, method, variant) measurement. Lengths in scene units (metres here).
struct BenchRecord {
    std::string scene, variant;
    Method method = Method::Sim;
    uint32_t strands = 0, guides = 0;
    int frames = 0, substeps = 0, iterations = 0;  ///< solver settings (sim; guide sim otherwise)
    CacheMetrics m;
    double jitterRatio = 0;          ///< jitter / the ground truth's jitter
    double msPerFrame = 0;           ///< child wall time / frames, end to end
    /// The frame loop alone: the child's --stats total less its one-time set-up (scene load,
    /// colliders, scalp and guides, model: `setupMs`), / frames; 0 when the child gave none.
    double loopMsPerFrame = 0;
    double setupMs = 0;
    double wallS = 0;
    double peakRssMb = 0;            ///< child's ru_maxrss
    uint64_t bytesWritten = 0;       ///< the cache's size
};

/// A method that could not run (e.g. sr without a model): why, in one line.
struct BenchSkip {
    std::string scene, variant, reason;
    Method method = Method::Sim;
    uint32_t strands = 0;
};

/// Ground-truth choice of one scene.
struct BenchGroundTruth {
    std::string scene;
    uint32_t strands = 0;            ///< the size the search ran on
    int substeps = 0, iterations = 0;
    bool converged = false;
    std::vector<std::pair<int, double>> sweep;  ///< (substeps S, mean move S -> 2S / strand length)
    /// Guide methods simulate their guides at `substeps` (converged, guides.substeps of the scene
    /// they bake); one field row at the scene's cheap sim.substeps (`cheapGuideSubsteps`).
    int cheapGuideSubsteps = 0;
};

/// Cost of just writing the frames of a size (a CurveCacheWriter fed precomputed frames,
/// positions and velocities, as a bake writes them).
struct BenchWriteOnly {
    uint32_t strands = 0;
    int frames = 0;
    double msPerFrame = 0;               ///< the median of runsMsPerFrame
    std::vector<double> runsMsPerFrame;  ///< each write of the same frames (after sync(2))
    uint64_t bytesWritten = 0;
};

struct BenchMachine {
    std::string cpu, os;
    int nproc = 0, threads = 0;
    std::string date;
};

struct BenchReport {
    BenchMachine machine;
    BenchOptions options;
    std::vector<BenchGroundTruth> groundTruth;
    std::vector<BenchRecord> results;
    std::vector<BenchSkip> skipped;
    std::vector<BenchWriteOnly> writeOnly;
    double totalS = 0;
};

/// Runs the benchmark. Progress lines go to `progress` (stderr). Throws ValueError for bad
/// options, IoError when hairsr-bake cannot be found or the work folder not written, and
/// hairsr::Error when the ground truth itself fails (a failing method is a BenchSkip instead).
BenchReport runBench(const BenchOptions& options, Progress& progress);

/// `{"machine": ..., "config": ..., "ground_truth": [...], "results": [...], "skipped": [...],
/// "write_only": [...], "units": {...}}`.
std::string benchJson(const BenchReport& report);
/// The Markdown tables (one per scene), the ground-truth settings and the targets.
std::string benchMarkdown(const BenchReport& report);
/// Header of benchCsv: the columns scripts/plot_bench.py documents.
inline constexpr const char* kBenchCsvHeader =
    "scene,strands,method,variant,pos_err_mean_mm,pos_err_mean_pct,pos_err_p95_mm,len_err_mean,len_err_max,"
    "penetration_pct,jitter_ratio,ms_per_frame,peak_rss_mb,bytes_written";
/// The records as CSV, one row per result in report order: lengths in mm, errors and
/// penetration in % (of strand length, of samples), length errors relative, time in ms per
/// frame, memory in MB, the cache size in bytes (the Markdown table's columns, unrounded).
std::string benchCsv(const BenchReport& report);

/// What writeBenchPlot wrote.
struct BenchPlot {
    std::filesystem::path csv;  ///< the records (benchCsv), always written
    PlotScriptRun run;          ///< the picture: drawn, or the command that would draw it
};
/// Speed/accuracy plot: writes benchCsv to `png` with the extension .csv (atomically), then
/// runs scripts/plot_bench.py on it when a Python with matplotlib is found
/// (core/render/plot_script.h): one panel per size, ms per frame (log) against mean position
/// error in % of strand length, one colour per method, the Pareto front drawn. Throws
/// ValueError when `png` ends in .csv, IoError when a file cannot be written or the script fails.
BenchPlot writeBenchPlot(const BenchReport& report, const std::filesystem::path& png);

}  // namespace hairsr
