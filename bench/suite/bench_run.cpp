// SPDX-License-Identifier: GPL-3.0-or-later
#include "bench/suite/bench_run.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/pipeline/colliders.h"
#include "core/render/plot_script.h"
#include "io/alembic/curve_cache.h"
#include "io/scene/scene_data.h"
#include "io/scene/scene_file.h"
#include "bench/suite/bench_scenes.h"
#include "core/base/stopwatch.h"
#include "io/image/png.h"
#include "job/bake_options.h"

namespace hairsr {

namespace fs = std::filesystem;

void BenchOptions::validate() const {
    if (sizes.empty()) throw ValueError("bench: --sizes must name at least one strand count");
    for (uint32_t s : sizes)
        if (s < 16 || s > 10000000) throw ValueError("bench: --sizes " + std::to_string(s) + " must be in [16, 1e7] strands");
    if (samples < 4 || samples > 256) throw ValueError("bench: --samples must be in [4, 256] points per strand");
    if (guides < 4) throw ValueError("bench: --guides must be >= 4");
    for (uint32_t s : sizes)
        if (guides > s)
            throw ValueError("bench: --guides " + std::to_string(guides) + " exceeds --sizes " + std::to_string(s));
    if (frames < 3) throw ValueError("bench: --frames " + std::to_string(frames) + " must be >= 3 (the jitter needs three frames)");
    if (scenes < 1 || scenes > 100) throw ValueError("bench: --scenes must be in [1, 100]");
    if (methods.empty()) throw ValueError("bench: --methods must name at least one method");
    if (substepCandidates.empty()) throw ValueError("bench: no substep candidates");
    for (size_t i = 0; i < substepCandidates.size(); ++i)
        if (substepCandidates[i] < 1 || (i && substepCandidates[i] <= substepCandidates[i - 1]))
            throw ValueError("bench: substep candidates must be increasing and >= 1");
    if (!(convergence > 0) || convergence >= 1) throw ValueError("bench: convergence must be in (0, 1) of strand length");
    if (threads < 0) throw ValueError("bench: --threads must be >= 0");
    if (lrSize < 2 || hrSize < lrSize) throw ValueError("bench: grids must be >= 2 and hr >= lr texels");
}

namespace {

struct ChildRun {
    bool ok = false;
    int exitCode = -1;
    double wallMs = 0, peakRssMb = 0;
    /// From the child's --stats: its total and its one-time set-up (scene load, colliders,
    /// scalp and guides, model), ms; negative when the log has none.
    double totalMs = -1, setupMs = -1;
    std::string lastLine;  ///< last line of the child's stderr (its error)
};

/// The value of a `--stats` line "  NAME   123.4 ms" of `log`, or -1.
double statOf(const fs::path& log, const std::string& name) {
    std::ifstream in(log);
    std::string line;
    while (std::getline(in, line)) {
        const size_t b = line.find_first_not_of(' ');
        if (b == std::string::npos || line.compare(b, name.size(), name) != 0) continue;
        const size_t v = line.find_first_not_of(' ', b + name.size());
        if (v == b + name.size() || v == std::string::npos) continue;  // a longer name
        try {
            return std::stod(line.substr(v));
        } catch (const std::exception&) {
            return -1;
        }
    }
    return -1;
}

std::string lastLineOf(const fs::path& log) {
    std::ifstream in(log);
    std::string line, last;
    while (std::getline(in, line))
        if (!line.empty()) last = line;
    return last;
}

// Runs `args` (args[0] the executable) with stdout and stderr into `log`; waits for it.
ChildRun runChild(const std::vector<std::string>& args, const fs::path& log, Progress& progress) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = fork();
    if (pid < 0) throw IoError("bench: cannot start " + args[0] + ": fork failed");
    if (pid == 0) {
        const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) {
            dup2(fd, 1);
            dup2(fd, 2);
            close(fd);
        }
        execv(argv[0], argv.data());
        _exit(127);
    }
    int status = 0;
    struct rusage ru {};
    while (wait4(pid, &status, 0, &ru) < 0) {
        if (errno != EINTR) throw IoError("bench: waiting for " + args[0] + " failed");
        if (progress.cancelled()) kill(pid, SIGTERM);
    }
    ChildRun r;
    r.wallMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    r.peakRssMb = double(ru.ru_maxrss) / 1024.0;  // KiB on Linux
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    r.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!r.ok) r.lastLine = lastLineOf(log);
    if (r.ok) {
        r.totalMs = statOf(log, "total");
        double setup = 0;
        for (const char* stage : {"load", "colliders", "scalp+guides", "model"}) setup += std::max(0.0, statOf(log, stage));
        if (r.totalMs >= 0) r.setupMs = setup;
    }
    if (r.exitCode == 127 && r.lastLine.empty()) r.lastLine = "cannot execute " + args[0];
    checkCancelled(&progress);
    return r;
}

std::string readCpuModel() {
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("model name", 0) == 0) {
            auto p = line.find(':');
            if (p != std::string::npos) {
                std::string s = line.substr(p + 1);
                s.erase(0, s.find_first_not_of(' '));
                return s;
            }
        }
    return "unknown";
}

BenchMachine describeMachine(int threads) {
    BenchMachine m;
    m.cpu = readCpuModel();
    m.nproc = int(std::thread::hardware_concurrency());
    m.threads = threads > 0 ? threads : m.nproc;
    struct utsname u {};
    if (uname(&u) == 0) m.os = std::string(u.sysname) + " " + u.release + " " + u.machine;
    char buf[64];
    const std::time_t t = std::time(nullptr);
    std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M", std::localtime(&t));
    m.date = buf;
    return m;
}

fs::path findBake(const BenchOptions& o) {
    fs::path exe = o.bakeExe;
    if (exe.empty()) {
        std::error_code ec;
        const fs::path self = fs::read_symlink("/proc/self/exe", ec);
        if (ec) throw IoError("bench: cannot read /proc/self/exe to find hairsr-bake: give --bake");
        exe = self.parent_path() / "hairsr-bake";
    }
    if (!fs::exists(exe) || access(exe.c_str(), X_OK) != 0)
        throw IoError("bench: " + exe.string() + ": hairsr-bake not found or not executable (build it, or give --bake)");
    return fs::absolute(exe);
}

uint64_t fileBytes(const fs::path& p) {
    std::error_code ec;
    const auto n = fs::file_size(p, ec);
    return ec ? 0 : uint64_t(n);
}

/// Writes the page cache's dirty pages out (sync(2)) before a timed run, so that what earlier
/// runs wrote (gigabytes of caches at 100k strands) is not flushed during it: the kernel would
/// otherwise throttle the next run's writes and take CPU for them, and the figures would depend
/// on the order the runs happen to take.
void settleDisk() { ::sync(); }

/// Writes of the write-only baseline; its figure is their median.
constexpr int kWriteOnlyRuns = 3;

void removeQuiet(const fs::path& p) {
    std::error_code ec;
    fs::remove(p, ec);
}

std::string fmt(const char* f, double v) {
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

// Everything a run of one size needs.
struct SizeContext {
    BenchScene scene;
    SceneData data;
    ColliderSet colliders;
    std::vector<double> restLengths;
    fs::path dir;
};

struct Runner {
    const BenchOptions& o;
    Progress& progress;
    BenchReport& report;
    fs::path bake;
    int runsDone = 0;

    std::vector<std::string> bakeArgs(const fs::path& scene, const fs::path& out, Method method,
                                      const fs::path& model) const {
        std::vector<std::string> a{bake.string(), scene.string(), "-o", out.string(), "--method", methodName(method),
                                   "--progress", "none", "--stats"};
        if (!model.empty()) {
            a.push_back("--model");
            a.push_back(model.string());
        }
        if (o.threads > 0) {
            a.push_back("--threads");
            a.push_back(std::to_string(o.threads));
        }
        if (o.cachedWrites) a.push_back("--cached-writes");
        return a;
    }

    ChildRun bakeOnce(SizeContext& c, const fs::path& scene, const fs::path& out, Method method,
                      const std::string& variant, const fs::path& model = {}) {
        const fs::path log = out.parent_path() / (out.stem().string() + ".log");
        progress.info("bench: " + c.scene.name + ", " + std::to_string(c.scene.spec.strands) + " strands: " +
                      methodName(method) + " (" + variant + ") ...");
        settleDisk();
        ChildRun r = runChild(bakeArgs(scene, out, method, model), log, progress);
        ++runsDone;
        if (r.ok)
            progress.info("bench:   " + fmt("%.1f", r.wallMs / 1000) + " s, " +
                          fmt("%.1f", r.wallMs / c.scene.spec.frames) + " ms/frame, peak RSS " +
                          fmt("%.0f", r.peakRssMb) + " MB");
        else
            progress.info("bench:   failed (exit " + std::to_string(r.exitCode) + "): " + r.lastLine);
        return r;
    }

    BenchRecord record(SizeContext& c, Method method, const std::string& variant, const ChildRun& run,
                       const fs::path& cache, const fs::path& gt, double gtJitter, int substeps, int iterations) {
        BenchRecord r;
        r.scene = c.scene.name;
        r.strands = c.scene.spec.strands;
        r.guides = method == Method::Sim ? 0 : c.scene.spec.guides;
        r.method = method;
        r.variant = variant;
        r.frames = c.scene.spec.frames;
        r.substeps = substeps;
        r.iterations = iterations;
        r.m = compareCaches(cache, gt, c.restLengths, &c.data.desc, &c.colliders, o.metrics, &progress);
        r.jitterRatio = gtJitter > 0 ? r.m.jitter / gtJitter : (r.m.jitter == 0 ? 1.0 : 0.0);
        r.msPerFrame = run.wallMs / std::max(1, r.frames);
        if (run.totalMs >= 0) {
            r.setupMs = run.setupMs;
            r.loopMsPerFrame = (run.totalMs - run.setupMs) / std::max(1, r.frames);
        }
        r.wallS = run.wallMs / 1000;
        r.peakRssMb = run.peakRssMb;
        r.bytesWritten = fileBytes(cache);
        return r;
    }

    void skip(SizeContext& c, Method method, const std::string& variant, const std::string& why) {
        BenchSkip k;
        k.scene = c.scene.name;
        k.method = method;
        k.variant = variant;
        k.reason = why;
        k.strands = c.scene.spec.strands;
        report.skipped.push_back(k);
    }

    std::vector<std::pair<std::string, fs::path>> srVariants() const {
        if (!o.models.empty()) return o.models;
        std::vector<std::pair<std::string, fs::path>> v{{"default", fs::path()}};
        for (const char* name : {"small", "large"})
            for (const fs::path& p : shippedModelCandidates(std::string(name) + ".hsrm"))
                if (fs::is_regular_file(p)) {
                    v.emplace_back(name, p);
                    break;
                }
        return v;
    }

    void writeOnly(SizeContext& c, const fs::path& gtCache) {
        CurveCacheReader rd(gtCache);
        std::vector<Vec3f> base, frame, velocity;
        rd.readPositions(0, base);
        const fs::path out = c.dir / "write_only.abc";
        CurveCacheOptions opt;
        opt.fps = c.data.desc.fps;
        opt.dateWritten = "bench";
        opt.bypassPageCache = !o.cachedWrites;
        std::vector<int32_t> counts(rd.info().nVertices);
        // The file system's cost of the same bytes varies from one write to the next on a
        // shared machine (twice as much has been seen): the median of a few writes.
        std::vector<double> runs;
        uint64_t bytes = 0;
        for (int run = 0; run < kWriteOnlyRuns; ++run) {
            double ms = 0;
            settleDisk();
            {
                Stopwatch sw;
                CurveCacheWriter w(out, counts, c.data.groom.widths, opt);
                ms += sw.ms();
                for (int f = 0; f < c.scene.spec.frames; ++f) {
                    // Distinct frames (identical samples would be stored as links); made untimed.
                    frame = base;
                    const float d = 1e-5f * float(f);
                    for (auto& p : frame) p.y += d;
                    // Velocities too, as every bake writes them: the same frames, not half of them.
                    velocity.assign(frame.size(), Vec3f(0.0f, 1e-5f * float(c.data.desc.fps), 0.0f));
                    for (size_t i = 0; i < velocity.size(); i += 7) velocity[i].x = d;
                    sw.restart();
                    w.writeFrame(frame.data(), velocity.data());
                    ms += sw.ms();
                }
                sw.restart();
                w.finish();
                ms += sw.ms();
            }
            runs.push_back(ms / c.scene.spec.frames);
            bytes = fileBytes(out);
            removeQuiet(out);
        }
        std::vector<double> sorted = runs;
        std::sort(sorted.begin(), sorted.end());
        BenchWriteOnly wo;
        wo.strands = c.scene.spec.strands;
        wo.frames = c.scene.spec.frames;
        wo.msPerFrame = sorted[sorted.size() / 2];
        wo.runsMsPerFrame = runs;
        wo.bytesWritten = bytes;
        report.writeOnly.push_back(wo);
        std::string each;
        for (double r : runs) each += (each.empty() ? "" : ", ") + fmt("%.1f", r);
        progress.info("bench:   just writing the frames: " + fmt("%.1f", wo.msPerFrame) + " ms/frame (median of " +
                      each + ")");
    }

    void runSize(int sceneIndex, uint32_t strands, bool first, const fs::path& sceneRoot, BenchGroundTruth& gtChoice) {
        SizeContext c;
        BenchSceneSpec spec;
        spec.strands = strands;
        spec.samples = o.samples;
        spec.guides = o.guides;
        spec.frames = o.frames;
        spec.lrSize = o.lrSize;
        spec.hrSize = o.hrSize;
        c.dir = sceneRoot / ("n" + std::to_string(strands));
        c.scene = writeBenchScene(spec, sceneIndex, c.dir);
        // The groom as every bake sees it (loaded, resampled), for the rest lengths.
        c.data = loadSceneData(loadScene(c.scene.file), nullptr);
        c.colliders = buildColliders(c.data.desc, c.data.colliderMeshes, nullptr);
        c.restLengths.resize(c.data.groom.strandCount());
        for (size_t s = 0; s < c.restLengths.size(); ++s) c.restLengths[s] = c.data.groom.strandLength(s);
        const std::string& name = c.scene.name;
        const int iters = c.data.desc.sim.iterations;

        // Full simulations: (substeps, iterations) -> run, cache.
        std::map<std::pair<int, int>, std::pair<ChildRun, fs::path>> sims;
        auto sim = [&](int s, int it) -> std::pair<ChildRun, fs::path>& {
            auto key = std::make_pair(s, it);
            auto f = sims.find(key);
            if (f != sims.end()) return f->second;
            const std::string tag = "sim_s" + std::to_string(s) + "_i" + std::to_string(it);
            const fs::path scene = writeSceneVariant(c.scene, s, it, c.dir / (tag + ".json"));
            const fs::path out = c.dir / (tag + ".abc");
            ChildRun r = bakeOnce(c, scene, out, Method::Sim, "substeps=" + std::to_string(s) + ",iterations=" + std::to_string(it));
            if (!r.ok) throw SceneError("bench: the full simulation of " + name + " at " + std::to_string(strands) +
                                        " strands failed: " + r.lastLine);
            return sims.emplace(key, std::make_pair(r, out)).first->second;
        };
        if (first) {
            gtChoice.scene = name;
            gtChoice.strands = strands;
            gtChoice.iterations = iters;
            gtChoice.substeps = 0;
            for (size_t i = 0; i < o.substepCandidates.size(); ++i) {
                const int s = o.substepCandidates[i];
                auto& a = sim(s, iters);
                auto& b = sim(2 * s, iters);
                const CacheMetrics d = compareCaches(a.second, b.second, c.restLengths, nullptr, nullptr, o.metrics, &progress);
                gtChoice.sweep.emplace_back(s, d.posErrMeanRel);
                progress.info("bench:   substeps " + std::to_string(s) + " -> " + std::to_string(2 * s) + ": moves " +
                              fmt("%.3f", 100 * d.posErrMeanRel) + "% of strand length");
                if (d.posErrMeanRel < o.convergence) {
                    gtChoice.substeps = s;
                    gtChoice.converged = true;
                    break;
                }
            }
            if (!gtChoice.converged) {
                gtChoice.substeps = 2 * o.substepCandidates.back();
                progress.warn("bench: " + name + ": no substep count up to " + std::to_string(gtChoice.substeps / 2) +
                              " moved less than " + fmt("%.1f", 100 * o.convergence) +
                              "% when doubled; the ground truth uses " + std::to_string(gtChoice.substeps));
            }
        }
        const int S = gtChoice.substeps;
        const bool wantSim = std::find(o.methods.begin(), o.methods.end(), Method::Sim) != o.methods.end();
        auto& gt = sim(S, iters);
        const fs::path gtCache = gt.second;
        BenchRecord gtRec = record(c, Method::Sim, "gt", gt.first, gtCache, gtCache, 0, S, iters);
        gtRec.jitterRatio = 1;
        const double gtJitter = gtRec.m.jitter;
        const double gtMs = gtRec.msPerFrame;
        report.results.push_back(gtRec);

        if (wantSim) {
            // Cheaper settings of the full simulation: fewer substeps, and one of everything.
            std::vector<std::pair<int, int>> cheap;
            for (int s = S / 2; s >= 1; s /= 2) cheap.emplace_back(s, iters);
            if (iters > 1) cheap.emplace_back(1, 1);
            for (auto [s, it] : cheap) {
                auto& r = sim(s, it);
                report.results.push_back(record(c, Method::Sim, "substeps=" + std::to_string(s) +
                                                              (it != iters ? ",iterations=" + std::to_string(it) : ""),
                                                r.first, r.second, gtCache, gtJitter, s, it));
            }
        }
        // Sweep caches other than the ground truth are not needed any more.
        for (auto& [k, v] : sims)
            if (v.second != gtCache && !o.keep) removeQuiet(v.second);

        // Every guide method runs on converged guides: the scene's guides.substeps is the
        // ground truth's count, so the guide strands move as they do in the ground truth and
        // the error left is the synthesis's. One more row keeps field on the scene's cheap
        // guides (sim.substeps) so that what converged guides buy stays visible.
        const int cheap = c.data.desc.sim.substeps;
        gtChoice.cheapGuideSubsteps = cheap;
        const fs::path convergedScene =
            writeGuideVariant(c.scene, S, c.dir / ("guides_s" + std::to_string(S) + ".json"));
        struct GuideRun {
            Method method;
            std::string variant, file;
            fs::path model, scene;
            int guideSubsteps;
        };
        std::vector<GuideRun> runs;
        const std::string guides = "guides=" + std::to_string(c.scene.spec.guides);
        for (Method m : o.methods) {
            if (m == Method::Sim) continue;
            if (m == Method::Sr) {
                for (auto& [variant, model] : srVariants())
                    runs.push_back({m, variant, "sr_" + variant, model, convergedScene, S});
                continue;
            }
            runs.push_back({m, guides, methodName(m), {}, convergedScene, S});
            if (m == Method::Field && cheap != S)
                runs.push_back({m, guides + ",substeps=" + std::to_string(cheap), "field_cheap_guides", {},
                                writeGuideVariant(c.scene, cheap, c.dir / ("guides_s" + std::to_string(cheap) + ".json")),
                                cheap});
        }
        for (const GuideRun& g : runs) {
            {
                const Method m = g.method;
                const std::string& variant = g.variant;
                const fs::path out = c.dir / (g.file + ".abc");
                ChildRun r = bakeOnce(c, g.scene, out, m, variant, g.model);
                if (!r.ok) {
                    skip(c, m, variant, r.lastLine.empty() ? "exit " + std::to_string(r.exitCode) : r.lastLine);
                    continue;
                }
                BenchRecord rec = record(c, m, variant, r, out, gtCache, gtJitter, g.guideSubsteps,
                                         c.data.desc.sim.iterations);
                progress.info("bench:   pos err " + fmt("%.3f", 1000 * rec.m.posErrMean) + " mm (" +
                              fmt("%.2f", 100 * rec.m.posErrMeanRel) + "%), " + fmt("%.1f", gtMs / rec.msPerFrame) +
                              "x faster than the ground truth");
                report.results.push_back(rec);
                if (!o.keep) removeQuiet(out);
            }
        }
        if (o.writeOnly) writeOnly(c, gtCache);
        if (!o.keep) removeQuiet(gtCache);
    }
};

}  // namespace

BenchReport runBench(const BenchOptions& options, Progress& progress) {
    options.validate();
    Stopwatch total;
    BenchReport report;
    report.options = options;
    report.machine = describeMachine(options.threads);
    Runner run{options, progress, report, findBake(options)};

    bool tempWork = options.work.empty();
    fs::path work = options.work;
    if (tempWork) work = fs::temp_directory_path() / ("hairsr-bench-" + std::to_string(getpid()));
    std::error_code ec;
    fs::create_directories(work, ec);
    if (ec) throw IoError(work.string() + ": cannot create the bench work folder: " + ec.message());
    work = fs::absolute(work);
    struct Cleanup {
        fs::path dir;
        bool active;
        ~Cleanup() {
            std::error_code e;
            if (active) fs::remove_all(dir, e);
        }
    } cleanup{work, tempWork && !options.keep};
    progress.info("bench: work folder " + work.string() + (cleanup.active ? " (removed at the end)" : ""));

    std::vector<uint32_t> sizes = options.sizes;
    std::sort(sizes.begin(), sizes.end());
    sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
    for (int s = 0; s < options.scenes; ++s) {
        BenchGroundTruth gt;
        const fs::path root = work / ("scene" + std::to_string(s));
        for (size_t i = 0; i < sizes.size(); ++i) run.runSize(s, sizes[i], i == 0, root, gt);
        report.groundTruth.push_back(gt);
    }
    report.totalS = total.ms() / 1000;
    return report;
}

// ---------------------------------------------------------------------------------------------
// Reports

namespace {

std::vector<std::string> methodNames(const std::vector<Method>& methods) {
    std::vector<std::string> out;
    for (Method m : methods) out.push_back(methodName(m));
    return out;
}

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

const BenchRecord* findRecord(const BenchReport& r, const std::string& scene, uint32_t strands, Method method,
                              const std::string& variant = "") {
    for (auto& x : r.results)
        if (x.scene == scene && x.strands == strands && x.method == method && (variant.empty() || x.variant == variant))
            return &x;
    return nullptr;
}

const BenchWriteOnly* findWrite(const BenchReport& r, uint32_t strands) {
    for (auto& w : r.writeOnly)
        if (w.strands == strands) return &w;
    return nullptr;
}

}  // namespace

std::string benchJson(const BenchReport& rep) {
    using nlohmann::json;
    json j;
    j["machine"] = {{"cpu", rep.machine.cpu}, {"nproc", rep.machine.nproc}, {"threads", rep.machine.threads},
                    {"os", rep.machine.os}, {"date", rep.machine.date}};
    const BenchOptions& o = rep.options;
    j["config"] = {{"sizes", o.sizes}, {"samples", o.samples}, {"guides", o.guides}, {"frames", o.frames},
                   {"scenes", o.scenes}, {"methods", methodNames(o.methods)},
                   {"lr_size", o.lrSize}, {"hr_size", o.hrSize}, {"substep_candidates", o.substepCandidates},
                   {"convergence", o.convergence}, {"penetration_tolerance", o.metrics.penetrationTolerance},
                   {"command", o.command}, {"total_s", rep.totalS}};
    j["ground_truth"] = json::array();
    for (auto& g : rep.groundTruth) {
        json sw = json::array();
        for (auto& [s, mv] : g.sweep) sw.push_back({{"substeps", s}, {"doubled", 2 * s}, {"moved_rel", num(mv)}});
        j["ground_truth"].push_back({{"scene", g.scene}, {"strands", g.strands}, {"substeps", g.substeps},
                                     {"iterations", g.iterations}, {"converged", g.converged}, {"sweep", sw},
                                     {"guide_substeps", g.substeps}, {"cheap_guide_substeps", g.cheapGuideSubsteps}});
    }
    j["results"] = json::array();
    for (auto& r : rep.results) {
        const BenchRecord* gt = findRecord(rep, r.scene, r.strands, Method::Sim, "gt");
        j["results"].push_back({{"scene", r.scene}, {"strands", r.strands}, {"method", methodName(r.method)}, {"variant", r.variant},
                                {"pos_err_mean", num(r.m.posErrMean)}, {"pos_err_mean_rel", num(r.m.posErrMeanRel)},
                                {"pos_err_p95", num(r.m.posErrP95)}, {"len_err_mean", num(r.m.lenErrMean)},
                                {"len_err_max", num(r.m.lenErrMax)}, {"penetration", num(r.m.penetration)},
                                {"jitter_ratio", num(r.jitterRatio)}, {"ms_per_frame", num(r.msPerFrame)},
                                {"peak_rss_mb", num(r.peakRssMb)}, {"pos_err_max", num(r.m.posErrMax)},
                                {"penetration_strands", num(r.m.penetrationStrands)}, {"jitter", num(r.m.jitter)},
                                {"guides", r.guides}, {"frames", r.frames}, {"substeps", r.substeps},
                                {"iterations", r.iterations}, {"wall_s", num(r.wallS)},
                                {"bytes_written", r.bytesWritten}, {"setup_ms", num(r.setupMs)},
                                {"loop_ms_per_frame", num(r.loopMsPerFrame)},
                                {"speedup_vs_gt", gt ? num(gt->msPerFrame / r.msPerFrame) : json()}});
    }
    j["skipped"] = json::array();
    for (auto& s : rep.skipped)
        j["skipped"].push_back({{"scene", s.scene}, {"strands", s.strands}, {"method", methodName(s.method)},
                                {"variant", s.variant}, {"reason", s.reason}});
    j["write_only"] = json::array();
    for (auto& w : rep.writeOnly)
    {
        json runs = json::array();
        for (double r : w.runsMsPerFrame) runs.push_back(num(r));
        j["write_only"].push_back({{"strands", w.strands}, {"frames", w.frames}, {"ms_per_frame", num(w.msPerFrame)},
                                   {"runs_ms_per_frame", runs}, {"bytes_written", w.bytesWritten}});
    }
    j["units"] = {{"pos_err_mean", "scene units (m)"}, {"pos_err_p95", "scene units (m)"},
                  {"pos_err_mean_rel", "fraction of the strand's rest length"},
                  {"len_err_mean", "fraction |L - L0| / L0"}, {"len_err_max", "fraction |L - L0| / L0"},
                  {"penetration", "fraction of samples with SDF < -penetration_tolerance"},
                  {"penetration_strands", "fraction of strands with > 30% of samples inside"},
                  {"jitter", "m per frame^2, mean |x(t+1) - 2x(t) + x(t-1)|"},
                  {"jitter_ratio", "jitter / the ground truth's"},
                  {"ms_per_frame", "end-to-end wall time of hairsr-bake / frames"},
                  {"loop_ms_per_frame", "hairsr-bake's --stats total less its one-time set-up (setup_ms: load, "
                                        "colliders, scalp+guides, model) / frames"},
                  {"peak_rss_mb", "MiB, the child's ru_maxrss"}};
    return j.dump(2) + "\n";
}

std::string benchMarkdown(const BenchReport& rep) {
    std::ostringstream md;
    const BenchMachine& mc = rep.machine;
    md << "Machine: " << mc.cpu << ", nproc " << mc.nproc << ", " << mc.threads << " threads, " << mc.os << ", "
       << mc.date << ". " << rep.options.frames << " frames of " << rep.options.samples << " samples per strand, "
       << rep.options.guides << " guides, LR " << rep.options.lrSize << " / HR " << rep.options.hrSize
       << " grids; total " << fmt("%.0f", rep.totalS) << " s.\n\n";
    for (auto& g : rep.groundTruth) {
        md << "Ground truth of " << g.scene << ": full simulation at " << g.substeps << " substeps, " << g.iterations
           << " iterations (" << (g.converged ? "" : "NOT converged; ") << "chosen on " << g.strands
           << " strands; mean move when substeps double:";
        for (auto& [s, mv] : g.sweep) md << " " << s << "->" << 2 * s << " " << fmt("%.2f", 100 * mv) << "%";
        md << "). Guide methods simulate their guides at the same " << g.substeps
           << " substeps (converged guides; their time includes it)";
        if (g.cheapGuideSubsteps > 0 && g.cheapGuideSubsteps != g.substeps)
            md << "; the `field` row of variant `...,substeps=" << g.cheapGuideSubsteps << "` uses the scene's cheap "
               << g.cheapGuideSubsteps << "-substep guides";
        md << ".\n\n";
    }
    std::vector<std::string> scenes;
    for (auto& r : rep.results)
        if (std::find(scenes.begin(), scenes.end(), r.scene) == scenes.end()) scenes.push_back(r.scene);
    for (auto& sc : scenes) {
        md << "| scene | strands | method | variant | pos err mean (mm) | pos err mean (% L) | pos err p95 (mm) | "
              "len err mean | len err max | penetration (%) | jitter ratio | ms/frame | x faster than gt | peak RSS (MB) |\n";
        md << "|---|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
        for (auto& r : rep.results) {
            if (r.scene != sc) continue;
            const BenchRecord* gt = findRecord(rep, r.scene, r.strands, Method::Sim, "gt");
            md << "| " << r.scene << " | " << r.strands << " | " << methodName(r.method) << " | " << r.variant << " | "
               << fmt("%.3f", 1000 * r.m.posErrMean) << " | " << fmt("%.2f", 100 * r.m.posErrMeanRel) << " | "
               << fmt("%.3f", 1000 * r.m.posErrP95) << " | " << fmt("%.1e", r.m.lenErrMean) << " | "
               << fmt("%.1e", r.m.lenErrMax) << " | " << fmt("%.3f", 100 * r.m.penetration) << " | "
               << fmt("%.2f", r.jitterRatio) << " | " << fmt("%.1f", r.msPerFrame) << " | "
               << (gt ? fmt("%.1f", gt->msPerFrame / r.msPerFrame) : std::string("-")) << " | "
               << fmt("%.0f", r.peakRssMb) << " |\n";
        }
        md << "\n";
    }
    if (!rep.writeOnly.empty()) {
        md << "Just writing the frames (CurveCacheWriter fed precomputed positions and velocities, same disk; every "
              "timed run starts after sync(2); the median of "
           << kWriteOnlyRuns << " writes):";
        for (auto& w : rep.writeOnly) {
            std::string each;
            for (double r : w.runsMsPerFrame) each += (each.empty() ? "" : ", ") + fmt("%.1f", r);
            md << " " << w.strands << " strands " << fmt("%.1f", w.msPerFrame) << " ms/frame (" << each << "; "
               << fmt("%.1f", double(w.bytesWritten) / w.frames / 1e6) << " MB/frame);";
        }
        md << "\n\n";
    }
    for (auto& s : rep.skipped)
        md << "Not measured: " << methodName(s.method) << " (" << s.variant << ") on " << s.scene << " at " << s.strands
           << " strands: " << s.reason << "\n";
    if (!rep.skipped.empty()) md << "\n";

    // Targets (issue 6): for sr when it ran, else for field (the network-free full mode).
    md << "Targets:\n\n";
    for (auto& sc : scenes)
        for (uint32_t n : rep.options.sizes) {
            const BenchRecord* gt = findRecord(rep, sc, n, Method::Sim, "gt");
            if (!gt) continue;
            const BenchRecord* h = findRecord(rep, sc, n, Method::Sr, "default");
            std::string hn = "sr (default)";
            if (!h) {
                h = findRecord(rep, sc, n, Method::Sr);
                if (h) hn = "sr (" + h->variant + ")";
            }
            if (!h) {
                h = findRecord(rep, sc, n, Method::Field);
                hn = "field (sr not available)";
            }
            if (!h) continue;
            md << "- " << sc << ", " << n << " strands, " << hn << ":";
            if (const BenchRecord* f = findRecord(rep, sc, n, Method::InterpFtl))
                md << " pos err / interp-ftl = " << fmt("%.2f", h->m.posErrMean / f->m.posErrMean) << " (target <= 0.7);";
            md << " penetration " << fmt("%.3f", 100 * h->m.penetration) << "% vs gt "
               << fmt("%.3f", 100 * gt->m.penetration) << "%;";
            md << " len err max " << fmt("%.1e", h->m.lenErrMax) << " (<= 1e-4);";
            md << " jitter ratio " << fmt("%.2f", h->jitterRatio) << " (0.8-1.25);";
            md << " " << fmt("%.1f", gt->msPerFrame / h->msPerFrame) << "x faster than gt (>= 10 at 16k, 100k);";
            md << " peak RSS " << fmt("%.0f", h->peakRssMb) << " MB (<= 2048 at 100k)";
            if (const BenchWriteOnly* w = findWrite(rep, n)) {
                md << "; " << fmt("%.2f", h->msPerFrame / w->msPerFrame) << "x the cost of just writing end to end";
                if (h->loopMsPerFrame > 0)
                    md << ", frame loop " << fmt("%.1f", h->loopMsPerFrame) << " ms/frame (set-up "
                       << fmt("%.1f", h->setupMs / 1000) << " s excluded) = " << fmt("%.2f", h->loopMsPerFrame / w->msPerFrame)
                       << "x writing (<= 3 at 100k)";
                if (gt->loopMsPerFrame > 0 && h->loopMsPerFrame > 0)
                    md << ", frame loop " << fmt("%.1f", gt->loopMsPerFrame / h->loopMsPerFrame) << "x faster than gt's";
            }
            md << "\n";
        }
    return md.str();
}

namespace {

// A CSV cell: quoted when it holds a comma, a quote or a line break (RFC 4180).
std::string csvCell(const std::string& s) {
    if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

}  // namespace

std::string benchCsv(const BenchReport& rep) {
    std::ostringstream csv;
    csv << kBenchCsvHeader << "\n";
    for (auto& r : rep.results) {
        csv << csvCell(r.scene) << "," << r.strands << "," << methodName(r.method) << "," << csvCell(r.variant) << ","
            << fmt("%.6g", 1000 * r.m.posErrMean) << "," << fmt("%.6g", 100 * r.m.posErrMeanRel) << ","
            << fmt("%.6g", 1000 * r.m.posErrP95) << "," << fmt("%.6g", r.m.lenErrMean) << ","
            << fmt("%.6g", r.m.lenErrMax) << "," << fmt("%.6g", 100 * r.m.penetration) << ","
            << fmt("%.6g", r.jitterRatio) << "," << fmt("%.6g", r.msPerFrame) << "," << fmt("%.6g", r.peakRssMb)
            << "," << r.bytesWritten << "\n";
    }
    return csv.str();
}

BenchPlot writeBenchPlot(const BenchReport& rep, const fs::path& png) {
    BenchPlot out;
    out.csv = fs::path(png).replace_extension(".csv");
    if (out.csv == png) throw ValueError("bench: --plot " + png.string() + ": give a .png name (its CSV goes beside it)");
    {
        AtomicFile f(out.csv);
        std::ofstream o(f.tempPath(), std::ios::binary);
        const std::string text = benchCsv(rep);
        o << text;
        o.close();
        if (!o) throw IoError(out.csv.string() + ": write failed");
        f.commit();
    }
    out.run = runPlotScript("plot_bench.py", {out.csv.string(), "-o", png.string()});
    return out;
}

}  // namespace hairsr
