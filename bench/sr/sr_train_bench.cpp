// SPDX-License-Identifier: GPL-3.0-or-later
// Trains the three model sizes (small / default / large) on one synthetic SR problem and
// prints validation error against the bilinear baseline, training time and model-file size.
// The problem: a smooth analytic deformation field sampled at LR and HR texel centres plus a
// per-texel detail that only a static channel reveals (as a dense strand's own rest shape
// does). It checks the training machinery and compares capacity; it is not hair data.
//   sr_train_bench [--steps N] [--grid G] [--threads T] [--lr L] [--warmup W]
//                  [--sizes small,default,large]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/base/error.h"
#include "core/learn/sr_dataset.h"
#include "core/learn/sr_train.h"

using namespace hairsr;

namespace {

SrSample synthetic(uint64_t index, int g, int C) {
    std::mt19937_64 rng(7000 + index);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    SrSample s;
    s.h = s.w = g;
    s.factor = 2;
    s.channels = C;
    s.staticChannels = 3;
    const int H = 2 * g;
    std::vector<float> ph(C), ph2(C), amp(C), k(C);
    for (int c = 0; c < C; ++c) {
        ph[c] = uni(rng);
        ph2[c] = uni(rng);
        amp[c] = 0.05f * (0.5f + uni(rng));
        k[c] = 0.15f * g * (0.5f + uni(rng));  // a few LR texels per period
    }
    auto field = [&](int c, float u, float v) {
        return amp[c] * std::sin(6.2831853f * (k[c] * u + ph[c])) * std::cos(6.2831853f * (k[c] * v + ph2[c]));
    };
    s.lr.resize(size_t(C) * g * g);
    for (int c = 0; c < C; ++c)
        for (int i = 0; i < g; ++i)
            for (int j = 0; j < g; ++j) s.lr[(size_t(c) * g + i) * g + j] = field(c, (j + 0.5f) / g, (i + 0.5f) / g);
    const size_t hw = size_t(H) * H;
    s.stat.resize(3 * hw);
    s.hr.resize(C * hw);
    s.mask.resize(hw);
    for (int i = 0; i < H; ++i)
        for (int j = 0; j < H; ++j) {
            const size_t t = size_t(i) * H + j;
            const float u = (j + 0.5f) / H, v = (i + 0.5f) / H, d = 2 * uni(rng) - 1;
            s.stat[t] = d;
            s.stat[hw + t] = u;
            s.stat[2 * hw + t] = v;
            s.mask[t] = (u - 0.5f) * (u - 0.5f) + (v - 0.5f) * (v - 0.5f) < 0.2f ? 1.0f : 0.0f;
            for (int c = 0; c < C; ++c) s.hr[c * hw + t] = field(c, u, v) + 0.01f * d * float(c + 1) / float(C);
        }
    return s;
}

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string x; std::getline(ss, x, ',');) out.push_back(x);
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    int steps = 300, grid = 16, threads = 2, C = 12;
    double lr = 2e-3;
    int warmup = -1;
    std::vector<std::string> sizes = {"small", "default", "large"};
    for (int i = 1; i + 1 < argc; i += 2) {
        std::string a = argv[i], v = argv[i + 1];
        if (a == "--steps") steps = std::atoi(v.c_str());
        else if (a == "--grid") grid = std::atoi(v.c_str());
        else if (a == "--threads") threads = std::atoi(v.c_str());
        else if (a == "--sizes") sizes = split(v);
        else if (a == "--lr") lr = std::atof(v.c_str());
        else if (a == "--warmup") warmup = std::atoi(v.c_str());
        else {
            std::fprintf(stderr, "sr_train_bench: unknown argument %s\n", a.c_str());
            return 2;
        }
    }
    try {
        SrDataset train, val;
        for (int i = 0; i < 32; ++i) train.append(synthetic(uint64_t(i), grid, C));
        for (int i = 0; i < 8; ++i) val.append(synthetic(uint64_t(1000 + i), grid, C));
        std::printf("synthetic problem: %d train / %d val samples, %dx%d -> %dx%d, C = %d, S = 3; "
                    "%d steps, batch 8, patch %d, Adam %g cosine, warm-up %d, %d threads\n\n",
                    int(train.size()), int(val.size()), grid, grid, 2 * grid, 2 * grid, C, steps, grid, lr, warmup, threads);
        std::printf("| model | params | file KiB | first / last train loss | val RMS / bilinear | train s |\n|---|---|---|---|---|---|\n");
        for (const std::string& size : sizes) {
            SrConfig c = SrConfig::preset(size);
            TrainOptions o;
            o.steps = steps;
            o.batch = 8;
            o.patch = grid;  // HR patch = half the image edge
            o.learningRate = lr;
            o.warmupSteps = warmup;
            o.threads = threads;
            o.validateEvery = 0;
            const std::filesystem::path file = std::filesystem::temp_directory_path() / ("sr_train_bench_" + size + ".hsrm");
            TrainReport r = trainSrModel(c, train, &val, o, file);
            SrModel m = SrModel::load(file);
            std::printf("| %s | %lld | %.0f | %.3g / %.3g | %.3f | %.1f |\n", size.c_str(), static_cast<long long>(m.parameterCount()),
                        double(std::filesystem::file_size(file)) / 1024.0, r.trainLoss.front(), r.trainLoss.back(),
                        r.valRms.back() / r.baselineValRms, r.seconds);
            std::fflush(stdout);
            std::filesystem::remove(file);
        }
    } catch (const Error& e) {
        std::fprintf(stderr, "sr_train_bench: %s\n", e.what());
        return 1;
    }
    return 0;
}
