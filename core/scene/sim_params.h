// SPDX-License-Identifier: GPL-3.0-or-later
// Parameters of the hair simulator (dynamic follow-the-leader, Mueller, Kim & Chentanez 2012,
// "Fast Simulation of Inextensible Hair and Fur"), with units, defaults and validated ranges.
//
// Physical quantities are in SI units (metres, seconds); the solver converts them to scene
// units with the scene's metres-per-unit. Every field is listed once in visitFields(), which
// the scene-file reader, validate() and the docs generator all use, so adding a parameter is
// one line there.
#pragma once

#include <string>

#include "core/base/vec.h"

namespace hairsr {

/// Seconds: the step in which bend_stiffness, global_shape and hair_friction remove their
/// fraction (1/96 s = 4 substeps at 24 fps, the defaults).
constexpr double kShapeReferenceStep = 1.0 / 96.0;

struct SimParams {
    // Time stepping: the speed/accuracy knob.
    int substeps = 4;                 ///< solver steps per frame [1, 1000]
    int iterations = 2;               ///< shape-constraint sweeps per substep (a substep longer
                                      ///< than kShapeReferenceStep gets proportionally more)
                                      ///< [1, 100]
    int constraintIterations = 4;     ///< Newton iterations of the mass-weighted length
                                      ///< projection before follow-the-leader; 0 = pure DFTL
                                      ///< (the paper: cheaper, but it converges slowly as
                                      ///< substeps grow) [0, 20]
    // DFTL.
    double damping = 0.9;             ///< s_damping: fraction of a particle's velocity relative
                                      ///< to its parent kept per frame (1 = undamped) [0, 1]
    // Shape. Both are compliant constraints (XPBD): the value is the fraction of the deviation
    // from the rest shape removed in one reference step of kShapeReferenceStep seconds, so the
    // hair is equally stiff whatever the substeps (1 = rigid, 0 = off).
    double bendStiffness = 0.5;       ///< local shape (bending) toward the rest shape in the
                                      ///< parent frame [0, 1]
    double globalShape = 0.0;         ///< pull toward the rest shape in the root frame [0, 1]
    double bendDamping = 0.5;         ///< damping ratio of the bend joints at their own
                                      ///< stiffness (XPBD damping); keeps the stiff local modes
                                      ///< from fluttering as the substeps grow [0, 10]
    // Forces.
    Vec3d gravity{0, -9.81, 0};       ///< m/s^2, world frame (a scene's default: -9.81 along
                                      ///< -up_axis, core/scene/scene.h defaultGravity)
    double drag = 0.5;                ///< air drag rate, 1/s [0, 1000]
    Vec3d wind{0, 0, 0};              ///< wind velocity, m/s
    double turbulence = 0.0;          ///< turbulence amplitude, m/s [0, 100]
    double turbulenceFrequency = 1.0; ///< turbulence temporal frequency, Hz [0, 100]
    // Collisions.
    double friction = 0.3;            ///< Coulomb-like friction on collider contact [0, 1]
    double collisionMargin = 0.0005;  ///< distance kept from collider surfaces, m [0, 1]
    double easeInFrames = 4.0;        ///< frames over which a groom started inside a
                                      ///< collider is moved out [0, 1000]
    // Hair-hair interaction (Petrovic, Henne & Anderson 2005). Off unless a scene asks.
    bool hairHair = false;
    double hairFriction = 0.05;       ///< fraction of the velocity difference to the grid
                                      ///< removed per reference step [0, 1]
    double hairRepulsion = 0.0;       ///< repulsion along the density gradient, m/s [0, 100]
    double gridCell = 0.01;           ///< grid cell size, m (0, 10]
    int threads = 0;                  ///< worker threads; 0 = all cores [0, 1024]
    // Safety.
    double maxSpeed = 200.0;          ///< particle speeds are clamped to this, m/s [0.01, 1e5]
    double teleportSpeed = 100.0;     ///< a root or collider moving faster than this in one
                                      ///< frame teleports: the groom is carried rigidly, m/s
                                      ///< [0.01, 1e6]

    /// Calls `v(name, field, unit, min, max)` for every field, in declaration order.
    /// Vec3d fields are passed with min = max = 0 (unbounded); bools with 0, 1.
    template <class Visitor>
    void visitFields(Visitor&& v) {
        v("substeps", substeps, "steps/frame", 1, 1000);
        v("iterations", iterations, "", 1, 100);
        v("constraint_iterations", constraintIterations, "", 0, 20);
        v("damping", damping, "", 0, 1);
        v("bend_stiffness", bendStiffness, "", 0, 1);
        v("bend_damping", bendDamping, "", 0, 10);
        v("global_shape", globalShape, "", 0, 1);
        v("gravity", gravity, "m/s^2", 0, 0);
        v("drag", drag, "1/s", 0, 1000);
        v("wind", wind, "m/s", 0, 0);
        v("turbulence", turbulence, "m/s", 0, 100);
        v("turbulence_frequency", turbulenceFrequency, "Hz", 0, 100);
        v("friction", friction, "", 0, 1);
        v("collision_margin", collisionMargin, "m", 0, 1);
        v("ease_in_frames", easeInFrames, "frames", 0, 1000);
        v("hair_hair", hairHair, "", 0, 1);
        v("hair_friction", hairFriction, "", 0, 1);
        v("hair_repulsion", hairRepulsion, "m/s", 0, 100);
        v("grid_cell", gridCell, "m", 1e-6, 10);
        v("threads", threads, "", 0, 1024);
        v("max_speed", maxSpeed, "m/s", 0.01, 1e5);
        v("teleport_speed", teleportSpeed, "m/s", 0.01, 1e6);
    }
    template <class Visitor>
    void visitFields(Visitor&& v) const { const_cast<SimParams*>(this)->visitFields(v); }

    /// Throws ValueError naming the field, its value, unit and range.
    void validate() const;
};

}  // namespace hairsr
