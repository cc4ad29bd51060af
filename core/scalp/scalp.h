// SPDX-License-Identifier: GPL-3.0-or-later
// The scalp: a disk-topology patch of the head mesh parameterised onto the unit square with
// CGAL's Surface_mesh_parameterization (LSCM, Levy et al. 2002; or ARAP, Liu et al. 2008), with
// root binding (nearest scalp point: triangle + barycentric), UV lookup and root frames that move
// with the head. Built once, queried many times (thread-safe const queries).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/base/transform.h"
#include "core/base/tri_mesh.h"
#include "core/scalp/disk_param.h"
#include "core/scalp/frame.h"
#include "core/strand/strand_set.h"

namespace hairsr {

class Progress;

struct ScalpOptions {
    ParamMethod method = ParamMethod::Lscm;
    /// Vertices closer than this fraction of the bounding-box diagonal are merged before the
    /// topology check (OBJ files split vertices along texture seams). 0 merges exact duplicates.
    double weldTolerance = 1e-7;

    /// Throws ValueError naming the field when out of range.
    void validate() const;
};

/// How faithful the map is. Angle distortion of a triangle is sigma_max / sigma_min of the
/// Jacobian of the 3D -> UV map (1 = conformal); area ratio is (uv area / 3D area) divided by
/// (total uv area / total 3D area) (1 = area preserving).
struct ParamQuality {
    size_t flippedTriangles = 0;     ///< triangles whose UV orientation is reversed
    size_t degenerateTriangles = 0;  ///< zero UV or 3D area
    double maxAngleDistortion = 1, meanAngleDistortion = 1;
    double minAreaRatio = 1, maxAreaRatio = 1;
    double chartArea = 0;            ///< UV area covered in the unit square, in (0, 1]
    size_t weldedVertices = 0;       ///< vertices merged by the weld
    size_t droppedTriangles = 0;     ///< triangles collapsed by the weld
};

class Scalp {
public:
    Scalp() = default;

    /// Parameterises `patch` (scene units) onto [0,1]^2: the solver's chart is rotated to its
    /// principal axes, scaled uniformly and centred (uniform so that LSCM stays conformal), and
    /// mirrored if needed so that UV orientation agrees with the triangle winding (the normal).
    /// Throws ParameterizationError naming what is wrong when the patch is not a single
    /// manifold disk (closed, several borders/holes, several pieces, handles, non-manifold
    /// edges, inconsistent winding) or CGAL fails; ValueError for empty or non-finite input.
    static Scalp build(const TriMesh& patch, const ScalpOptions& options = {});

    /// The scalp patch of a head mesh: the faces within `radius` (scene units) of any root,
    /// largest edge-connected piece, with enclosed holes filled (a sparse groom leaves gaps).
    /// Vertices are welded first. Throws ParameterizationError when no face is near a root,
    /// ValueError for radius <= 0 or non-finite roots.
    static TriMesh extractPatch(const TriMesh& head, const std::vector<Vec3f>& roots,
                                double radius);

    const TriMesh& mesh() const { return mMesh; }
    /// [vertices] UV in [0,1]^2.
    const std::vector<Vec2f>& uvs() const { return mUV; }
    const ParamQuality& quality() const { return mQuality; }
    ParamMethod method() const { return mMethod; }
    bool empty() const { return mMesh.triangles.empty(); }
    /// Total 3D area, scene units^2.
    double area() const { return mArea; }

    /// Binds a point to the nearest point of the scalp (triangle + barycentric weights).
    RootBinding bind(const Vec3f& p) const;
    /// Binds many points (parallel, deterministic).
    std::vector<RootBinding> bind(const std::vector<Vec3f>& points) const;
    /// Binds every strand's first point: fills `strands.roots` and `strands.rootUVs`.
    void bindRoots(StrandSet& strands) const;

    /// Rest-pose position of a binding, scene units. Throws ValueError when unbound or the
    /// triangle is out of range.
    Vec3d positionOf(const RootBinding& b) const;
    Vec2f uvOf(const RootBinding& b) const;
    /// The root frame in world space: the rest frame carried by `head` (world-from-rest).
    Frame frameOf(const RootBinding& b, const RigidTransform& head = RigidTransform::identity()) const;

    /// The scalp point with a given UV: unbound (triangle -1) when `uv` is outside the chart
    /// (by more than `tolerance` in UV units).
    RootBinding locate(const Vec2f& uv, float tolerance = 1e-5f) const;
    bool inChart(const Vec2f& uv) const { return locate(uv).bound(); }

private:
    struct Accel;
    void finish();
    void checkBinding(const RootBinding& b) const;

    TriMesh mMesh;
    std::vector<Vec2f> mUV;
    std::vector<Vec3d> mVertexNormals, mVertexTangents;
    std::vector<Vec3d> mFaceTangents;  ///< dP/du per triangle (unit)
    ParamQuality mQuality;
    ParamMethod mMethod = ParamMethod::Lscm;
    double mArea = 0;
    std::shared_ptr<const Accel> mAccel;
};

/// Closest point on triangle (a, b, c) to p; writes its barycentric weights.
Vec3d closestPointOnTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c,
                             double bary[3]);

}  // namespace hairsr
