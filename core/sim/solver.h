// SPDX-License-Identifier: GPL-3.0-or-later
// The hair simulator: dynamic follow-the-leader (Mueller, Kim & Chentanez 2012, "Fast
// Simulation of Inextensible Hair and Fur"), preceded by a mass-weighted length projection
// (the fast projection of Goldenthal et al. 2007, "Efficient Simulation of Inextensible Cloth",
// on a chain), with compliant local and global shape constraints (XPBD, Macklin, Mueller &
// Chentanez 2016, "XPBD: Position-Based Simulation of Compliant Constrained Dynamics"),
// gravity, air drag, wind and turbulence, kinematic roots that follow the scalp's rigid
// motion, collisions with a ColliderSet (friction, contacts that never launch hair), and an
// optional hair-hair interaction through a velocity/density grid (Petrovic, Henne & Anderson
// 2005, "Volumetric Methods for Simulation and Rendering of Hair").
//
// Build once, step many: a Solver is made from the rest groom and the parameters, then
// stepFrame() advances one frame at a time. State is double precision (scenes sit up to 10^4
// units from the origin). Work is parallel over strands only (in fixed groups of eight, whose
// shape stage runs in SIMD lanes, one strand per lane), and the hair-hair grid is summed in
// fixed point, so results are bit-identical for any thread count and instruction set.
//
// One substep of length dt, per strand (root = point 0, kinematic):
//  1. root to its interpolated transform (translation linearly, rotation by slerp);
//  2. v += dt g; implicit drag toward wind + turbulence; hair-hair friction and repulsion;
//     speed clamp; p = x + dt v;
//  3. global shape pull toward the rest pose carried by the root transform, then
//     `iterations` sweeps (more when dt exceeds kShapeReferenceStep) of local shape
//     constraints toward the rest shape in the parent segment's frame, each sweep followed by
//     the mass-weighted length projection of the whole chain (Newton steps on the segment
//     constraints, a tridiagonal solve per step). Both shape terms are compliant (XPBD)
//     constraints whose stiffness is defined per unit of time, and the local one carries
//     stiffness-proportional damping, so refining the substeps converges (first order: the
//     head-shake example moves 2.4%, 1.3%, 0.7% of strand length for 4->8, 8->16, 16->32);
//  4. follow-the-leader root to tip, every segment exactly at rest length, with collision
//     response inside the sweep (a point inside is moved onto the
//     cap of the length sphere about the parent that lies outside the collider's tangent
//     plane), so lengths and non-penetration hold together; during the first
//     params.easeInFrames frames the push is scaled down so a groom that starts inside a
//     collider is eased out, and contacts never gain normal speed from the push;
//  5. v = (p - x)/dt. With constraint_iterations = 0 (pure DFTL, the paper's scheme) the
//     length projection of step 3 is skipped and v -= d(child)/dt, d(child) the child's FTL
//     correction (Mueller's s_damping < 1 on this term gains energy, more so as dt shrinks);
//     that scheme leaves an along-strand velocity error of about (samples x g x dt) and
//     converges slowly. Damping acts on each particle's velocity relative to its parent,
//     which keeps the fraction params.damping per frame, whatever the substeps. Contacts move
//     with the collider surface in the normal direction and lose tangential speed by Coulomb
//     friction, bounded by mu times the normal speed the push removed.
// The reported velocities are the true ones, (x_new - x_old)/dt of the last substep, so a
// strand at rest reports exactly zero.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/base/progress.h"
#include "core/base/transform.h"
#include "core/collide/collider_set.h"
#include "core/scene/sim_params.h"
#include "core/strand/strand_set.h"

namespace hairsr {

/// Cumulative wall times (milliseconds) and counters since construction or resetStats().
/// Prediction, shape, follow-the-leader and velocities run in one parallel pass per substep
/// (strand by strand groups); their times are measured per group and thread and scaled so
/// that the four add up to the wall time of that pass.
struct SolverStats {
    double rootsMs = 0;        ///< roots, colliders, teleport checks
    double predictMs = 0;      ///< forces, drag, wind, prediction (and the hair-hair blend)
    double hairHairMs = 0;     ///< building the velocity/density grid
    double shapeMs = 0;        ///< global and local shape constraints, length projection
    double projectMs = 0;      ///< follow-the-leader projection including collision queries
    double velocityMs = 0;     ///< velocity update, contact friction
    double totalMs = 0;        ///< all of stepFrame()
    int64_t frames = 0;        ///< frames stepped
    int64_t steps = 0;         ///< substeps taken
    int64_t contacts = 0;      ///< particle-substeps in contact with a collider
    int64_t teleports = 0;     ///< frames in which the groom was carried rigidly
    int64_t gridCells = 0;     ///< cells of the last hair-hair grid (0 when off)
};

class Solver {
public:
    /// `rest`: the groom at its rest pose (the frame in which root transforms are given),
    /// positions in scene units; point 0 of each strand is its root and is kinematic. Any point
    /// counts (>= 1 each). `metresPerUnit` converts the SI parameters; `fps` (frames per
    /// second) sets the frame time. The groom starts at `initialRoot` applied to the rest pose,
    /// at rest. Throws ValueError for invalid params, a non-finite point (naming the strand and
    /// point), an empty strand, or non-positive metresPerUnit / fps.
    Solver(const StrandSet& rest, const SimParams& params, double metresPerUnit, double fps,
           const RigidTransform& initialRoot = RigidTransform::identity());
    ~Solver();
    Solver(const Solver&) = delete;
    Solver& operator=(const Solver&) = delete;

    /// Colliders to collide with (not owned; may be null). Their current transforms are the
    /// start of the next frame.
    void setColliders(ColliderSet* colliders);

    /// Advances one frame (1/fps seconds, params.substeps substeps). Roots move from the current
    /// root transform to `rootTransform` (world-from-rest), colliders from their current
    /// transforms to `colliderTransforms` (one per collider, or empty to keep them still), both
    /// interpolated per substep. A jump faster than params.teleportSpeed is a teleport: the
    /// groom (or that collider) is moved rigidly at once, with no velocity. Throws ValueError
    /// for non-finite transforms or a wrong count (naming the frame and collider), Cancelled
    /// when `progress` asks (polled every substep; the state is then mid-frame).
    void stepFrame(const RigidTransform& rootTransform,
                   const std::vector<RigidTransform>& colliderTransforms = {},
                   Progress* progress = nullptr);

    /// [points] world positions, scene units (double state).
    const std::vector<Vec3d>& positions() const;
    /// [points] world velocities, scene units / s: (x - x_prev)/dt over the last substep.
    const std::vector<Vec3d>& velocities() const;
    /// Float copy of positions() for writing, [points] scene units.
    void positionsFloat(std::vector<Vec3f>& out) const;
    /// Offsets of the strands ([strands + 1]), as in the rest StrandSet.
    const std::vector<uint32_t>& offsets() const;
    size_t strandCount() const;
    size_t pointCount() const;
    /// Rest length of the segment ending at each point, scene units ([points], 0 at roots).
    const std::vector<double>& restLengths() const;

    const RigidTransform& rootTransform() const;
    int64_t frame() const;      ///< frames stepped so far
    double time() const;        ///< seconds simulated so far
    const SimParams& params() const;
    const SolverStats& stats() const;
    void resetStats();

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

}  // namespace hairsr
