// SPDX-License-Identifier: GPL-3.0-or-later
// The extremes matrix (docs/testing.md): every case ends with finite output, lengths kept
// and velocities bounded.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/collide/analytic.h"
#include "tests/core/sim/sim_test_util.h"

using namespace hairsr;
using namespace hairsr::test;

namespace {

struct Case {
    std::string name;
    int substeps = 4;
    double fps = 24;
    double lengthM = 0.25;        // strand length, metres
    int samples = 16;
    double mpu = 1.0;             // metres per scene unit
    double offsetUnits = 0;       // distance of the scene from the origin, scene units
    double spinRadPerS = 2;       // head angular speed
    double speedMPerS = 0.5;      // head linear speed
    bool teleport = false;
    bool degenerate = false;      // duplicate points, zero-length segments, coincident roots
    bool collider = true;
    bool hairHair = false;
};

std::vector<Case> cases() {
    std::vector<Case> c;
    auto add = [&](std::string n, auto&& edit) { Case k; k.name = std::move(n); edit(k); c.push_back(k); };
    add("OneStepPerFrameAt24", [](Case& k) { k.substeps = 1; });
    add("Dt1Over2400", [](Case& k) { k.substeps = 100; });
    add("Strand1mm", [](Case& k) { k.lengthM = 0.001; });
    add("Strand2m", [](Case& k) { k.lengthM = 2.0; k.samples = 32; });
    add("Samples4", [](Case& k) { k.samples = 4; });
    add("Samples128", [](Case& k) { k.samples = 128; });
    add("Spin20RadPerS", [](Case& k) { k.spinRadPerS = 20; });
    add("Move20MPerS", [](Case& k) { k.speedMPerS = 20; });
    add("Spin20AndMove20OneStep", [](Case& k) { k.spinRadPerS = 20; k.speedMPerS = 20; k.substeps = 1; });
    add("Teleport", [](Case& k) { k.teleport = true; });
    add("FarFromOriginCm", [](Case& k) { k.mpu = 0.01; k.offsetUnits = 1e4; });
    add("Millimetres", [](Case& k) { k.mpu = 0.001; });
    add("MillimetresFar", [](Case& k) { k.mpu = 0.001; k.offsetUnits = 1e4; });
    add("BlenderUnitsDecimetre", [](Case& k) { k.mpu = 0.1; });
    add("DegenerateGeometry", [](Case& k) { k.degenerate = true; });
    add("DegenerateOneStepFast", [](Case& k) { k.degenerate = true; k.substeps = 1; k.spinRadPerS = 20; });
    add("HairHairFast", [](Case& k) { k.hairHair = true; k.spinRadPerS = 20; k.speedMPerS = 20; });
    add("HairHairTiny", [](Case& k) { k.hairHair = true; k.lengthM = 0.001; k.mpu = 0.001; });
    return c;
}

class Extremes : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(Extremes, FiniteLengthsKeptVelocitiesBounded) {
    const Case& k = GetParam();
    const double u = 1.0 / k.mpu;                  // scene units per metre
    const Vec3d origin(k.offsetUnits, 0.3 * k.offsetUnits, -0.2 * k.offsetUnits);
    StrandSet g = straightGroom(16, k.samples, k.lengthM * u, {0.4, -1, 0.2}, origin,
                                0.004 * u);
    if (k.degenerate) {
        // Coincident roots (strand 1 copies strand 0), duplicate points inside strands and a
        // strand of zero length.
        for (uint32_t i = g.first(1); i < g.first(2); ++i)
            g.positions[i] = g.positions[g.first(0) + (i - g.first(1))];
        for (size_t s = 2; s < 8; ++s) g.positions[g.first(s) + 2] = g.positions[g.first(s) + 1];
        for (uint32_t i = g.first(8); i < g.first(9); ++i) g.positions[i] = g.positions[g.first(8)];
    }
    SimParams p;
    p.substeps = k.substeps;
    p.hairHair = k.hairHair;
    p.hairRepulsion = 0.5;
    p.gridCell = std::max(0.002, k.lengthM / 8);
    Solver sim(g, p, k.mpu, k.fps);
    ColliderSet cs;
    if (k.collider) {
        // A head-sized ball under the roots that moves with them.
        cs.add(std::make_unique<SphereCollider>(origin + Vec3d(0.02, -0.12, 0.02) * u, 0.08 * u));
        sim.setColliders(&cs);
    }
    const Vec3d pivot = origin;
    for (int f = 1; f <= 24; ++f) {
        const double t = f / k.fps;
        const Quatd q = Quatd::fromAxisAngle({0.2, 1, 0.3}, k.spinRadPerS * t);
        Vec3d move = Vec3d(1, 0, 0.5) * (k.speedMPerS * t * u / std::sqrt(1.25));
        if (k.teleport && f >= 12) move += Vec3d(50, 20, -30) * u;
        const RigidTransform head{q, pivot - q.rotate(pivot) + move};
        if (k.collider) sim.stepFrame(head, {head});
        else sim.stepFrame(head);
        ASSERT_TRUE(allFinite(sim)) << "frame " << f;
        ASSERT_LE(maxLengthError(sim), 1e-5) << "frame " << f;
        ASSERT_LE(maxSpeed(sim) * k.mpu, p.maxSpeed * (1 + 1e-9)) << "frame " << f;
    }
    if (k.teleport) EXPECT_EQ(sim.stats().teleports, 1);
}

INSTANTIATE_TEST_SUITE_P(Matrix, Extremes, ::testing::ValuesIn(cases()),
                         [](const auto& i) { return i.param.name; });
