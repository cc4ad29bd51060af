// SPDX-License-Identifier: GPL-3.0-or-later
// Inference cost of the strand SR network: median milliseconds per frame for several LR grid
// sizes, the three model sizes (small / default / large) and 1 and 2 threads, batch 1 and a
// batch of frames. Weights are random (cost does not depend on them). Prints a Markdown table
// on stdout.
//   sr_bench [--samples P] [--repeats N] [--batch B] [--grids 16,32,64] [--sizes small,default,large]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/base/error.h"
#include "core/sr/sr_model.h"

using namespace hairsr;

namespace {

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back(item);
    return out;
}

SrSample frame(int grid, int C, int S, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> n(0.0f, 0.01f);
    SrSample s;
    s.h = s.w = grid;
    s.factor = 2;
    s.channels = C;
    s.staticChannels = S;
    s.lr.resize(size_t(C) * grid * grid);
    for (float& v : s.lr) v = n(rng);
    s.stat.resize(size_t(S) * 4 * grid * grid);
    for (float& v : s.stat) v = n(rng);
    return s;
}

double medianMs(const SrModel& m, const std::vector<const SrSample*>& batch, int repeats) {
    std::vector<std::vector<float>> out;
    m.predict(batch, out);  // warm-up (allocations, kernel selection)
    std::vector<double> t;
    for (int r = 0; r < repeats; ++r) {
        auto a = std::chrono::steady_clock::now();
        m.predict(batch, out);
        auto b = std::chrono::steady_clock::now();
        t.push_back(std::chrono::duration<double, std::milli>(b - a).count() / double(batch.size()));
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    int samples = 16, repeats = 5, batch = 4;
    std::vector<std::string> grids = {"16", "32", "64"}, sizes = {"small", "default", "large"};
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "sr_bench: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--samples") samples = std::atoi(next().c_str());
        else if (a == "--repeats") repeats = std::atoi(next().c_str());
        else if (a == "--batch") batch = std::atoi(next().c_str());
        else if (a == "--grids") grids = split(next());
        else if (a == "--sizes") sizes = split(next());
        else if (a == "--help" || a == "-h") {
            std::printf("usage: sr_bench [--samples P] [--repeats N] [--batch B] [--grids 16,32,64] "
                        "[--sizes small,default,large]\n");
            return 0;
        } else {
            std::fprintf(stderr, "sr_bench: unknown argument %s\n", a.c_str());
            return 2;
        }
    }
    if (samples < 1 || repeats < 1 || batch < 1) {
        std::fprintf(stderr, "sr_bench: --samples, --repeats and --batch must be >= 1\n");
        return 2;
    }
    const int C = 3 * samples, S = 3 * samples + 5;  // rest-shape diff, rest length, u, v, mask, is-guide
    try {
        std::printf("C = %d deformation channels (%d samples/strand), S = %d static channels, x2, "
                    "median of %d runs after one warm-up, ms per frame; hardware threads %u\n\n",
                    C, samples, S, repeats, std::thread::hardware_concurrency());
        std::printf("| model | params | LR -> HR | 1 thread, batch 1 | 2 threads, batch 1 | "
                    "1 thread, batch %d | 2 threads, batch %d |\n|---|---|---|---|---|---|---|\n",
                    batch, batch);
        for (const std::string& size : sizes) {
            SrConfig c = SrConfig::preset(size);
            c.channels = C;
            c.staticChannels = S;
            c.zeroInitLast = false;
            SrModel m = SrModel::create(c, 1);
            for (const std::string& g : grids) {
                const int grid = std::atoi(g.c_str());
                std::vector<SrSample> frames;
                for (int b = 0; b < batch; ++b) frames.push_back(frame(grid, C, S, uint64_t(b + 1)));
                std::vector<const SrSample*> one{&frames[0]}, many;
                for (auto& f : frames) many.push_back(&f);
                double t[4];
                int k = 0;
                for (const auto* set : {&one, &many})
                    for (int threads : {1, 2}) {
                        m.setThreads(threads);
                        m.setBatchSize(int(set->size()));
                        t[k++] = medianMs(m, *set, repeats);
                    }
                std::printf("| %s | %lld | %dx%d -> %dx%d | %.1f | %.1f | %.1f | %.1f |\n", size.c_str(),
                            static_cast<long long>(m.parameterCount()), grid, grid, 2 * grid, 2 * grid,
                            t[0], t[1], t[2], t[3]);
                std::fflush(stdout);
            }
        }
    } catch (const Error& e) {
        std::fprintf(stderr, "sr_bench: %s\n", e.what());
        return 1;
    }
    return 0;
}
