// SPDX-License-Identifier: GPL-3.0-or-later
// Leaf: CGAL Surface_mesh_parameterization (LSCM: Levy, Petitjean, Ray, Maillot 2002,
// "Least Squares Conformal Maps"; ARAP: Liu, Zhang, Xu, Gotsman, Gortler 2008, "A Local/Global
// Approach to Mesh Parameterization") of a disk-topology mesh. The only file with these headers.
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Surface_mesh_parameterization/ARAP_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/LSCM_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include <iostream>
#include <sstream>

#include "core/base/error.h"
#include "core/scalp/disk_param.h"

namespace hairsr::detail {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
using VertexIndex = Mesh::Vertex_index;
namespace SMP = CGAL::Surface_mesh_parameterization;

/// Swaps std::cerr into a string for the lifetime of the object: CGAL reports to std::cerr
/// and the library must never print.
class CerrCapture {
public:
    CerrCapture() : mOld(std::cerr.rdbuf(mBuffer.rdbuf())) {}
    ~CerrCapture() { std::cerr.rdbuf(mOld); }
    std::string text() const { return mBuffer.str(); }

private:
    std::ostringstream mBuffer;
    std::streambuf* mOld;
};

}  // namespace

std::vector<Vec2d> parameterizeDiskCgal(const std::vector<Vec3d>& vertices,
                                        const std::vector<std::array<int32_t, 3>>& triangles,
                                        ParamMethod method) {
    CerrCapture capture;
    Mesh mesh;
    std::vector<VertexIndex> vids;
    vids.reserve(vertices.size());
    for (const Vec3d& v : vertices) vids.push_back(mesh.add_vertex(Kernel::Point_3(v.x, v.y, v.z)));
    for (size_t t = 0; t < triangles.size(); ++t) {
        const auto& tri = triangles[t];
        if (mesh.add_face(vids[tri[0]], vids[tri[1]], vids[tri[2]]) == Mesh::null_face())
            throw ParameterizationError("scalp: triangle " + std::to_string(t) +
                                        " makes the mesh non-manifold (CGAL add_face failed)");
    }
    auto border = CGAL::Polygon_mesh_processing::longest_border(mesh).first;
    if (border == Mesh::null_halfedge())
        throw ParameterizationError("scalp: the mesh has no border (a closed surface is not a disk)");
    auto uvMap = mesh.add_property_map<VertexIndex, Kernel::Point_2>("v:uv").first;

    SMP::Error_code err = SMP::OK;
    try {
        if (method == ParamMethod::Lscm) {
            SMP::LSCM_parameterizer_3<Mesh> solver;
            err = SMP::parameterize(mesh, solver, border, uvMap);
        } else {
            SMP::ARAP_parameterizer_3<Mesh> solver;
            err = SMP::parameterize(mesh, solver, border, uvMap);
        }
    } catch (const std::exception& e) {
        throw ParameterizationError(std::string("scalp: CGAL parameterisation failed: ") + e.what());
    }
    if (err != SMP::OK) {
        std::string msg = std::string("scalp: CGAL ") +
                          (method == ParamMethod::Lscm ? "LSCM" : "ARAP") +
                          " parameterisation failed: " + SMP::get_error_message(err);
        std::string extra = capture.text();
        if (!extra.empty()) msg += " (" + extra.substr(0, 200) + ")";
        throw ParameterizationError(msg);
    }
    std::vector<Vec2d> uv(vertices.size());
    for (size_t i = 0; i < vids.size(); ++i) {
        const auto& p = uvMap[vids[i]];
        uv[i] = {p.x(), p.y()};
    }
    return uv;
}

}  // namespace hairsr::detail
