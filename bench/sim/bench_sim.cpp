// SPDX-License-Identifier: GPL-3.0-or-later
// hairsr_bench_sim: cost per frame of the DFTL solver against strand count, substeps,
// collisions (none, analytic sphere + capsule, OpenVDB mesh level set) and hair-hair
// interaction. Prints a Markdown table of medians over repeats; asserts nothing.
//
//   hairsr_bench_sim [--strands 1000,10000,100000] [--substeps 1,4,16] [--samples 32]
//                    [--frames 3] [--repeats 3] [--threads 0] [--constraint-iterations N]
//                    [--collisions none,sphere,mesh] [--hair-hair off,on]
//
// Besides wall ms per frame and the per-stage milliseconds (the solver's SolverStats) it prints
// the process CPU time per frame (all threads; on a loaded machine the wall time of one run
// includes the time the process waited for a core, its CPU time much less so) and the shape
// stage and the whole frame in nanoseconds per point and substep of wall time.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <time.h>

#include "core/collide/analytic.h"
#include "core/collide/mesh_level_set.h"
#include "core/sim/solver.h"

using namespace hairsr;

namespace {

// Roots spread over the top half of a 0.1 m ball (a head), strands 0.25 m growing outward
// and down.
StrandSet groom(int strands, int samples) {
    StrandSet g;
    std::vector<Vec3f> pts(static_cast<size_t>(samples));
    const double golden = M_PI * (3 - std::sqrt(5.0));
    for (int s = 0; s < strands; ++s) {
        const double y = 1 - (s + 0.5) / strands;  // (0, 1]: upper hemisphere
        const double r = std::sqrt(1 - y * y);
        const Vec3d n(r * std::cos(golden * s), y, r * std::sin(golden * s));
        const Vec3d root = n * 0.1005;
        const Vec3d dir = normalizedOr(n + Vec3d(0, -0.8, 0), Vec3d(0, -1, 0));
        for (int i = 0; i < samples; ++i) pts[size_t(i)] = Vec3f(root + dir * (0.25 * i / (samples - 1)));
        g.addStrand(pts.data(), uint32_t(samples));
    }
    return g;
}

std::vector<int> parseList(const char* s) {
    std::vector<int> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back(std::atoi(item.c_str()));
    return out;
}

// CPU time of the whole process (all threads), milliseconds.
double processCpuMs() {
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

std::vector<std::string> parseWords(const char* s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back(item);
    return out;
}

std::string loadAverage() {
    std::ifstream f("/proc/loadavg");
    std::string a, b, c;
    if (!(f >> a >> b >> c)) return "unknown";
    return a + " " + b + " " + c;
}

std::string cpuModel() {
    std::ifstream f("/proc/cpuinfo");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
    return "unknown";
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<int> strandCounts = {1000, 10000, 100000};
    std::vector<int> substepCounts = {1, 4, 16};
    int samples = 32, frames = 3, repeats = 3, threads = 0, projection = -1;
    std::vector<int> collisionKinds = {0, 1, 2};
    std::vector<int> hairHairModes = {0, 1};
    if (argc == 2 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h"))) {
        std::printf("usage: hairsr_bench_sim [--strands 1000,10000,100000] [--substeps 1,4,16] "
                    "[--samples 32] [--frames 3] [--repeats 3] [--threads 0] "
                    "[--constraint-iterations N (0 = pure DFTL)] "
                    "[--collisions none,sphere,mesh] [--hair-hair off,on]\n");
        return 0;
    }
    if ((argc - 1) % 2) {
        std::fprintf(stderr, "option %s needs a value (--help for usage)\n", argv[argc - 1]);
        return 2;
    }
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--strands")) strandCounts = parseList(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--substeps")) substepCounts = parseList(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--constraint-iterations")) projection = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--samples")) samples = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--frames")) frames = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--repeats")) repeats = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--collisions")) {
            collisionKinds.clear();
            for (const std::string& w : parseWords(argv[i + 1])) {
                if (w == "none") collisionKinds.push_back(0);
                else if (w == "sphere") collisionKinds.push_back(1);
                else if (w == "mesh") collisionKinds.push_back(2);
                else { std::fprintf(stderr, "unknown collision kind %s\n", w.c_str()); return 2; }
            }
        } else if (!std::strcmp(argv[i], "--hair-hair")) {
            hairHairModes.clear();
            for (const std::string& w : parseWords(argv[i + 1])) {
                if (w == "off") hairHairModes.push_back(0);
                else if (w == "on") hairHairModes.push_back(1);
                else { std::fprintf(stderr, "unknown hair-hair mode %s\n", w.c_str()); return 2; }
            }
        } else { std::fprintf(stderr, "unknown option %s\n", argv[i]); return 2; }
    }
    std::printf("Machine: %s, %u hardware threads; threads=%d (0 = all); load average %s\n\n",
                cpuModel().c_str(), std::thread::hardware_concurrency(), threads,
                loadAverage().c_str());
    std::printf("| strands | samples | substeps | collisions | hair-hair | ms/frame (median) | "
                "predict | hair-hair grid | shape | FTL+collide | velocity | shape ns/pt-step | "
                "frame ns/pt-step | CPU ms/frame (median) |\n");
    std::printf("|---:|---:|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    const char* collNames[] = {"none", "sphere+capsule", "mesh (VDB, 2 mm)"};
    TriMesh head = icosphereMesh({}, 0.1, 4);
    head.name = "head";
    for (int strands : strandCounts) {
        const StrandSet g = groom(strands, samples);
        for (int substeps : substepCounts) {
            for (int coll : collisionKinds) {
                for (int hh : hairHairModes) {
                    SimParams p;
                    p.substeps = substeps;
                    p.threads = threads;
                    if (projection >= 0) p.constraintIterations = projection;
                    p.hairHair = hh == 1;
                    p.hairRepulsion = 0.2;
                    p.gridCell = 0.01;
                    std::vector<double> perFrame, cpuPerFrame;
                    SolverStats sum;
                    for (int r = 0; r < repeats; ++r) {
                        ColliderSet cs;
                        if (coll == 1) {
                            cs.add(std::make_unique<SphereCollider>(Vec3d(), 0.1));
                            cs.add(std::make_unique<CapsuleCollider>(Vec3d(0, -0.1, 0),
                                                                     Vec3d(0, -0.3, 0.02), 0.05));
                        } else if (coll == 2) {
                            cs.add(makeMeshCollider(head, 0.002));
                        }
                        Solver sim(g, p, 1.0, 24);
                        if (!cs.empty()) sim.setColliders(&cs);
                        std::vector<RigidTransform> ct(cs.size());
                        auto headAt = [](int f) {
                            return RigidTransform{Quatd::fromAxisAngle({0, 1, 0.2}, 2.0 * f / 24), {}};
                        };
                        sim.stepFrame(headAt(1), std::vector<RigidTransform>(cs.size(), headAt(1)));
                        sim.resetStats();
                        const double cpu0 = processCpuMs();
                        const auto t0 = std::chrono::steady_clock::now();
                        for (int f = 2; f < 2 + frames; ++f)
                            sim.stepFrame(headAt(f), std::vector<RigidTransform>(cs.size(), headAt(f)));
                        const double ms = std::chrono::duration<double, std::milli>(
                                              std::chrono::steady_clock::now() - t0).count();
                        perFrame.push_back(ms / frames);
                        cpuPerFrame.push_back((processCpuMs() - cpu0) / frames);
                        const SolverStats& s = sim.stats();
                        sum.predictMs += s.predictMs / frames / repeats;
                        sum.hairHairMs += s.hairHairMs / frames / repeats;
                        sum.shapeMs += s.shapeMs / frames / repeats;
                        sum.projectMs += s.projectMs / frames / repeats;
                        sum.velocityMs += s.velocityMs / frames / repeats;
                    }
                    // ns per point and substep: ms/frame x 1e6 / (points x substeps).
                    const double perPointStep = 1e6 / (double(strands) * samples * substeps);
                    std::printf("| %d | %d | %d | %s | %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f "
                                "| %.1f | %.1f | %.2f |\n",
                                strands, samples, substeps, collNames[coll], hh ? "on" : "off",
                                median(perFrame), sum.predictMs, sum.hairHairMs, sum.shapeMs,
                                sum.projectMs, sum.velocityMs, sum.shapeMs * perPointStep,
                                median(perFrame) * perPointStep, median(cpuPerFrame));
                    std::fflush(stdout);
                }
            }
        }
    }
    std::printf("\nload average at the end: %s\n", loadAverage().c_str());
    return 0;
}
