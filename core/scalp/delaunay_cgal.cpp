// SPDX-License-Identifier: GPL-3.0-or-later
// Leaf: CGAL Delaunay_triangulation_2 of guide roots in UV, used to interpolate guides over any
// root layout (the seed paper's quad-only limit removed). The only file with these headers.
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include "core/scalp/disk_param.h"

namespace hairsr::detail {

std::vector<std::array<int32_t, 3>> delaunay2dCgal(const std::vector<Vec2d>& points) {
    using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
    using Vb = CGAL::Triangulation_vertex_base_with_info_2<int32_t, Kernel>;
    using Tds = CGAL::Triangulation_data_structure_2<Vb>;
    using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, Tds>;

    std::vector<std::pair<Kernel::Point_2, int32_t>> input;
    input.reserve(points.size());
    for (size_t i = 0; i < points.size(); ++i)
        input.emplace_back(Kernel::Point_2(points[i].x, points[i].y), int32_t(i));
    // Inserted in index order so that a duplicate point keeps the first index seen.
    Delaunay dt;
    for (const auto& p : input) {
        const size_t before = dt.number_of_vertices();
        auto v = dt.insert(p.first);
        if (dt.number_of_vertices() > before) v->info() = p.second;
    }
    std::vector<std::array<int32_t, 3>> out;
    if (dt.dimension() < 2) return out;
    out.reserve(dt.number_of_faces());
    for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f)
        out.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
    return out;
}

}  // namespace hairsr::detail
