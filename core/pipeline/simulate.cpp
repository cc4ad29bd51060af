// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/pipeline/simulate.h"

#include <algorithm>
#include <chrono>

#include "core/base/error.h"
#include "core/pipeline/colliders.h"

namespace hairsr {

namespace {
double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

SimRunStats runSimulation(const SceneDesc& scene, const StrandSet& rest, ColliderSet* colliders,
                          int writeFirst, int writeLast, const SimFrameFn& sink, Progress* progress) {
    SimRunStats st;
    writeFirst = std::max(writeFirst, scene.frameStart);
    writeLast = std::min(writeLast, scene.frameEnd);
    if (writeFirst > writeLast)
        throw ValueError("frames " + std::to_string(writeFirst) + "-" + std::to_string(writeLast) +
                         " lie outside the scene's range " + std::to_string(scene.frameStart) + "-" +
                         std::to_string(scene.frameEnd));
    if (colliders && !colliders->empty()) {
        colliders->setFrame(scene.frameStart, progress);
        colliders->setTransforms(colliderTransforms(scene, scene.frameStart));
        colliders->resetPrevious();
    }
    auto t0 = std::chrono::steady_clock::now();
    Solver solver(rest, scene.sim, scene.metresPerUnit, scene.fps, scene.headMotion.at(scene.frameStart));
    solver.setColliders(colliders && !colliders->empty() ? colliders : nullptr);
    st.simMs += msSince(t0);

    std::vector<Vec3f> p, v;
    auto emit = [&](int frame) {
        solver.positionsFloat(p);
        const auto& vd = solver.velocities();
        v.resize(vd.size());
        for (size_t i = 0; i < vd.size(); ++i) v[i] = Vec3f(vd[i]);
        auto ts = std::chrono::steady_clock::now();
        sink(frame, p, v);
        st.sinkMs += msSince(ts);
        ++st.framesWritten;
    };
    const int total = writeLast - scene.frameStart + 1;
    if (writeFirst == scene.frameStart) emit(scene.frameStart);
    reportProgress(progress, "sim", 1, total);
    for (int f = scene.frameStart + 1; f <= writeLast; ++f) {
        checkCancelled(progress);
        auto ts = std::chrono::steady_clock::now();
        // A deforming collider takes frame f's shape for the whole step to f (its surface
        // velocity carries the motion from f - 1).
        if (colliders && !colliders->empty()) colliders->setFrame(f, progress);
        solver.stepFrame(scene.headMotion.at(f),
                         colliders && !colliders->empty() ? colliderTransforms(scene, f)
                                                          : std::vector<RigidTransform>{},
                         progress);
        st.simMs += msSince(ts);
        ++st.framesSimulated;
        if (f >= writeFirst) emit(f);
        reportProgress(progress, "sim", f - scene.frameStart + 1, total);
    }
    st.solver = solver.stats();
    return st;
}

}  // namespace hairsr
