// SPDX-License-Identifier: GPL-3.0-or-later
// hairsr_bench_frame_loop: a scene's bake with every frame thrown away instead of written, so
// that the frame loop (guide simulation, the method, the post-process) is timed without the
// writer thread and the file system (docs/benchmarks.md, "Where a 100k frame goes"). Prints the
// stages in ms over the run and per frame, and the post-process counters.
//   hairsr_bench_frame_loop SCENE [--method sr] [--threads 2] [--frames A-B] [--repeats 1]
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <exception>
#include <string>

#include <tbb/global_control.h>

#include "core/base/error.h"
#include "core/scene/enums.h"
#include "io/scene/scene_file.h"
#include "job/bake_job.h"
#include "job/bake_options.h"

using namespace hairsr;

namespace {

/// Takes every frame and keeps nothing.
class DiscardSink : public FrameSink {
public:
    void write(int, const std::vector<Vec3f>&, const std::vector<Vec3f>&) override {}
};

int usage(const char* why) {
    if (why) std::fprintf(stderr, "hairsr_bench_frame_loop: %s\n", why);
    std::fprintf(why ? stderr : stdout,
                 "usage: hairsr_bench_frame_loop SCENE [--method sr] [--threads 2] [--frames A-B] [--repeats 1]\n");
    return why ? 2 : 0;
}

}  // namespace

int main(int argc, char** argv) {
    std::string scene, method = "sr", frames;
    int threads = 2, repeats = 1;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--help" || a == "-h") return usage(nullptr);
        auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
        if (a == "--method" || a == "--threads" || a == "--frames" || a == "--repeats") {
            const char* v = value();
            if (!v) return usage(("option " + a + " needs a value").c_str());
            if (a == "--method") method = v;
            if (a == "--threads") threads = std::atoi(v);
            if (a == "--frames") frames = v;
            if (a == "--repeats") repeats = std::atoi(v);
        } else if (!a.empty() && a[0] == '-') {
            return usage(("unknown option " + a).c_str());
        } else {
            scene = a;
        }
    }
    if (scene.empty()) return usage("a scene file is needed");
    if (threads < 1 || repeats < 1) return usage("--threads and --repeats must be >= 1");
    try {
        const SceneDesc desc = loadScene(scene);
        BakeOptions o;
        o.method = parseMethod(method);
        o.threads = threads;
        if (!frames.empty()) o.frames = parseFrameRange(frames);
        const BakePlan plan = planBake(desc, o);
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
        std::printf("%s: method %s, %d threads, frames %d-%d, writing nothing\n", scene.c_str(), method.c_str(),
                    threads, plan.frames.first, plan.frames.last);
        for (int r = 0; r < repeats; ++r) {
            BakeJob job(desc, plan);
            DiscardSink sink;
            const BakeStats s = job.run(sink);
            const double n = std::max(1, s.frames);
            std::printf("run %d: %d frames, frame loop %.1f ms/frame (guides %.1f, upres %.1f, sr %.1f, "
                        "post-process %.1f), %d post-process passes, %zu samples pushed\n",
                        r + 1, s.frames, s.totalMs / n, s.guideMs / n, s.upresMs / n, s.srMs / n, s.postMs / n,
                        s.postRounds, s.samplesPushed);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hairsr_bench_frame_loop: %s\n", e.what());
        return 1;
    }
    return 0;
}
