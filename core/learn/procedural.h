// SPDX-License-Identifier: GPL-3.0-or-later
// A procedural family of hair scenes built in code, the training and evaluation data of the
// SR network (docs/model.md: training pairs from physics). Heads are ellipsoids of
// several sizes (a sphere when the axes agree) with a scalp cap patch of the same surface and
// the head mesh plus a neck capsule as colliders; grooms run from 2 cm to 60 cm, straight to
// curly, with per-strand differences in length, bend and curl phase; gravity, wind with
// turbulence; head motions nod, shake, tilt, turn, walk, jump and random smooth motion with
// amplitude and speed parameters. Everything is deterministic from a seed.
//
// The split is explicit:
//  - grooms/heads: train scenes draw from seed family 1, validation from family 2, benchmark
//    from family 3 (the family is hashed into every scene's seed, so the sets are disjoint);
//  - motions: train and validation use the kinds nod, shake, tilt, walk, random with relative
//    amplitude in [0.2, 0.8] and speed in [0.6, 1.0]; the benchmark adds
//      in-range  the same kinds and ranges (unseen motion instances),
//      edge      amplitude [0.8, 1.0], speed [1.0, 1.25],
//      beyond    amplitude [1.0, 1.5], speed [1.25, 1.6],
//      novel     the kinds turn and jump, never trained on, amplitude in range.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/base/tri_mesh.h"
#include "core/scene/scene.h"
#include "core/strand/strand_set.h"

namespace hairsr {

enum class MotionKind { Nod, Shake, Tilt, Turn, Walk, Jump, Random };
/// "nod", "shake", "tilt", "turn", "walk", "jump", "random".
const char* motionKindName(MotionKind k);
/// Throws ValueError listing the names.
MotionKind parseMotionKind(const std::string& name);

enum class DataSplit { Train, Val, Bench };
const char* splitName(DataSplit s);
/// "train", "val", "bench"; throws ValueError.
DataSplit parseSplit(const std::string& name);

/// Motion range of benchmark scenes (ignored for train / val, which are always in range).
enum class MotionRange { InRange, Edge, Beyond, Novel };
const char* motionRangeName(MotionRange r);
/// "in", "edge", "beyond", "novel"; throws ValueError.
MotionRange parseMotionRange(const std::string& name);

/// One head motion. Amplitude 1 is the edge of the training range: nod 40 deg, shake 60 deg,
/// tilt 35 deg, turn 120 deg, walk 1.4 m/s with a 4 cm bob, jump 0.35 m, random 30 deg and
/// 6 cm. Speed multiplies the motion's base frequency (about 1 Hz).
struct MotionSpec {
    MotionKind kind = MotionKind::Shake;
    double amplitude = 0.5;  ///< relative, >= 0
    double speed = 1.0;      ///< relative, > 0
    uint64_t seed = 1;       ///< phases of the random motion
};

/// One head and groom.
struct GroomSpec {
    Vec3d headRadii{0.09, 0.11, 0.1};  ///< ellipsoid semi-axes x (ear to ear), y (up), z (front), m
    double capAngle = 1.2;             ///< scalp cap: polar angle from +y, radians
    uint32_t strands = 1500;           ///< dense strands
    uint32_t samples = 16;             ///< points per strand
    double length = 0.2;               ///< mean strand length, m
    double lengthJitter = 0.2;         ///< relative per-strand length spread
    double bend = 0.5;                 ///< how much strands bend from the normal toward -y, [0, 1]
    double curl = 0.0;                 ///< curl radius relative to length, [0, 0.1]
    double curlTurns = 2.0;            ///< helix turns along the strand
    uint64_t seed = 1;
};

struct ProceduralSceneSpec {
    std::string name;
    GroomSpec groom;
    MotionSpec motion;
    Vec3d wind;                 ///< m/s
    double turbulence = 0;      ///< m/s
    int frames = 24;            ///< frames 1..frames
    double fps = 24;
    int lrSize = 16, hrSize = 32;
    double guideRatio = 0.1;    ///< guides / dense strands
    bool hairHair = false;      ///< hair-hair interaction in the simulation
    bool body = false;          ///< a shoulders capsule that follows the head's translation
    int substeps = 4;           ///< simulator substeps of the scene (guides and dense strands)
};

/// Sizes shared by a whole data set.
struct ProceduralOptions {
    uint32_t denseStrands = 1500;
    uint32_t samples = 16;
    int frames = 24;
    int lrSize = 16, hrSize = 32;
    /// Varied scenes (the per-strand decoder's data, docs/model.md): per scene the dense count
    /// times 0.5-2, a guide ratio of 0.05-0.2, hair-hair interaction in 30% of the scenes and a
    /// shoulders collider in 50%, drawn from a generator of their own so that every other
    /// parameter of a scene is the same as without (the benchmark's scenes stay as they were).
    bool variety = false;
    /// Simulator substeps of every scene (guides and dense strands; 16 converges, docs/simulator.md).
    int substeps = 4;
    /// Throws ValueError naming the field.
    void validate() const;
};

/// The `index`-th scene of a split (deterministic from seed, split, range and index).
ProceduralSceneSpec sampleSceneSpec(DataSplit split, MotionRange range, int index, uint64_t seed,
                                    const ProceduralOptions& options);
/// A motion of the split's family (used to give a user's groom training motions).
MotionSpec sampleMotion(DataSplit split, MotionRange range, uint64_t seed);
/// A train or val motion whose amplitude and speed span the training range *up to* `upTo`'s
/// upper bounds (in: amplitude 0.2-0.8, speed 0.6-1.0; edge: up to 1.0 / 1.25; beyond: up to
/// 1.5 / 1.6): wider training motions for one groom (`hairsr train --scene --motion-range`).
/// `upTo` = InRange gives exactly sampleMotion(split, InRange, seed). ValueError for Novel
/// (a motion kind, not a range) and for the Bench split (its ranges are fixed).
MotionSpec sampleMotionUpTo(DataSplit split, MotionRange upTo, uint64_t seed);

/// Head centre of every procedural scene (m) and the pivot of its rotations (the neck).
constexpr double kHeadCentreY = 1.6;
constexpr double kNeckPivotY = 1.48;

/// Keyframes (one per frame) of a motion over frames [first, last] at `fps`, rotating about
/// `pivot` (scene units = metres).
RigidMotion makeMotion(const MotionSpec& m, int first, int last, double fps, const Vec3d& pivot);

struct ProceduralScene {
    ProceduralSceneSpec spec;
    SceneDesc desc;                      ///< colliders: head mesh [0], neck capsule [1]
    StrandSet groom;                     ///< rest pose, metres
    TriMesh scalp;                       ///< the cap patch
    std::vector<TriMesh> colliderMeshes; ///< aligned with desc.colliders
};

/// Builds the meshes, groom and scene description. Throws ValueError for a bad spec.
ProceduralScene buildScene(const ProceduralSceneSpec& spec);

/// An ellipsoid mesh (UV sphere about +y) with outward winding; `maxAngle` < pi gives the cap.
TriMesh ellipsoidMesh(const Vec3d& centre, const Vec3d& radii, int rings, int segments, double maxAngle);

}  // namespace hairsr
