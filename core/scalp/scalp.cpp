// SPDX-License-Identifier: GPL-3.0-or-later
// Scalp: topology checks, welding, patch extraction, normalisation of the CGAL chart, binding
// (uniform-grid nearest-triangle search) and UV location (uniform grid over the chart).
#include "core/scalp/scalp.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <unordered_map>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/base/error.h"

namespace hairsr {

// ----------------------------------------------------------------------------------------------
// Geometry helpers

Vec3d closestPointOnTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c,
                             double bary[3]) {
    // Region tests on the Voronoi regions of the triangle's features.
    Vec3d ab = b - a, ac = c - a, ap = p - a;
    double d1 = dot(ab, ap), d2 = dot(ac, ap);
    auto set = [&](double u, double v, double w) { bary[0] = u; bary[1] = v; bary[2] = w; };
    if (d1 <= 0 && d2 <= 0) { set(1, 0, 0); return a; }
    Vec3d bp = p - b;
    double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) { set(0, 1, 0); return b; }
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        double v = d1 / (d1 - d3);
        set(1 - v, v, 0);
        return a + ab * v;
    }
    Vec3d cp = p - c;
    double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) { set(0, 0, 1); return c; }
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        double w = d2 / (d2 - d6);
        set(1 - w, 0, w);
        return a + ac * w;
    }
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        set(0, 1 - w, w);
        return b + (c - b) * w;
    }
    double denom = 1.0 / (va + vb + vc);
    double v = vb * denom, w = vc * denom;
    if (!(std::isfinite(v) && std::isfinite(w))) {  // degenerate triangle: nearest vertex
        double da = lengthSquared(p - a), db = lengthSquared(p - b), dc = lengthSquared(p - c);
        if (da <= db && da <= dc) { set(1, 0, 0); return a; }
        if (db <= dc) { set(0, 1, 0); return b; }
        set(0, 0, 1);
        return c;
    }
    set(1 - v - w, v, w);
    return a + ab * v + ac * w;
}

namespace {

Vec3d vd(const Vec3f& v) { return Vec3d(v); }

/// Uniform grid of boxes (3D) for nearest-triangle queries.
struct Grid3 {
    Vec3d origin;
    double cell = 1;
    int nx = 1, ny = 1, nz = 1;
    std::vector<uint32_t> start;   // [cells + 1]
    std::vector<int32_t> items;

    int clampi(int v, int n) const { return v < 0 ? 0 : (v >= n ? n - 1 : v); }
    void cellOf(const Vec3d& p, int& x, int& y, int& z) const {
        x = clampi(int(std::floor((p.x - origin.x) / cell)), nx);
        y = clampi(int(std::floor((p.y - origin.y) / cell)), ny);
        z = clampi(int(std::floor((p.z - origin.z) / cell)), nz);
    }
    size_t index(int x, int y, int z) const { return (size_t(z) * ny + y) * nx + x; }

    void build(const std::vector<Box3d>& boxes, const Box3d& bounds) {
        Vec3d size = bounds.size();
        double volume = std::max(size.x, 1e-12) * std::max(size.y, 1e-12) * std::max(size.z, 1e-12);
        double target = std::max<double>(8.0, 2.0 * double(boxes.size()));
        cell = std::cbrt(volume / target);
        double maxSide = std::max({size.x, size.y, size.z, 1e-12});
        cell = std::max(cell, maxSide / 256.0);
        origin = bounds.min;
        nx = std::max(1, int(std::ceil(size.x / cell)));
        ny = std::max(1, int(std::ceil(size.y / cell)));
        nz = std::max(1, int(std::ceil(size.z / cell)));
        std::vector<uint32_t> counts(size_t(nx) * ny * nz + 1, 0);
        auto forCells = [&](const Box3d& b, auto&& fn) {
            int x0, y0, z0, x1, y1, z1;
            cellOf(b.min, x0, y0, z0);
            cellOf(b.max, x1, y1, z1);
            for (int z = z0; z <= z1; ++z)
                for (int y = y0; y <= y1; ++y)
                    for (int x = x0; x <= x1; ++x) fn(index(x, y, z));
        };
        for (const Box3d& b : boxes) forCells(b, [&](size_t c) { ++counts[c + 1]; });
        start.assign(counts.size(), 0);
        for (size_t i = 1; i < counts.size(); ++i) start[i] = start[i - 1] + counts[i];
        items.assign(start.back(), 0);
        std::vector<uint32_t> fill(start.begin(), start.end() - 1);
        for (size_t t = 0; t < boxes.size(); ++t)
            forCells(boxes[t], [&](size_t c) { items[fill[c]++] = int32_t(t); });
    }
};

/// Uniform grid over [0,1]^2 (UV triangles).
struct Grid2 {
    int n = 1;
    std::vector<uint32_t> start;
    std::vector<int32_t> items;
    int clampi(int v) const { return v < 0 ? 0 : (v >= n ? n - 1 : v); }
    int cellOf(float t) const { return clampi(int(std::floor(t * n))); }
};

}  // namespace

struct Scalp::Accel {
    Grid3 grid3;
    Grid2 grid2;
};

// ----------------------------------------------------------------------------------------------
// Welding and topology

namespace {

struct Welded {
    std::vector<Vec3d> vertices;
    std::vector<std::array<int32_t, 3>> triangles;
    size_t merged = 0, dropped = 0;
};

/// Merges vertices closer than `tol` (a cell hash with neighbour lookup), drops triangles that
/// collapse, and removes unreferenced vertices.
Welded weld(const TriMesh& mesh, double tol) {
    Welded out;
    const size_t n = mesh.vertices.size();
    std::vector<int32_t> remap(n, -1);
    std::vector<Vec3d> unique;
    if (tol <= 0) {
        std::map<std::array<float, 3>, int32_t> seen;
        for (size_t i = 0; i < n; ++i) {
            std::array<float, 3> key{mesh.vertices[i].x, mesh.vertices[i].y, mesh.vertices[i].z};
            auto it = seen.find(key);
            if (it == seen.end()) {
                it = seen.emplace(key, int32_t(unique.size())).first;
                unique.push_back(vd(mesh.vertices[i]));
            }
            remap[i] = it->second;
        }
    } else {
        auto key = [&](const Vec3d& p, int dx, int dy, int dz) {
            int64_t x = int64_t(std::floor(p.x / tol)) + dx, y = int64_t(std::floor(p.y / tol)) + dy,
                    z = int64_t(std::floor(p.z / tol)) + dz;
            return (x * 73856093) ^ (y * 19349663) ^ (z * 83492791);
        };
        std::unordered_multimap<int64_t, int32_t> cells;
        for (size_t i = 0; i < n; ++i) {
            Vec3d p = vd(mesh.vertices[i]);
            int32_t found = -1;
            for (int dz = -1; dz <= 1 && found < 0; ++dz)
                for (int dy = -1; dy <= 1 && found < 0; ++dy)
                    for (int dx = -1; dx <= 1 && found < 0; ++dx) {
                        auto range = cells.equal_range(key(p, dx, dy, dz));
                        for (auto it = range.first; it != range.second; ++it)
                            if (distance(unique[it->second], p) <= tol &&
                                (found < 0 || it->second < found))
                                found = it->second;
                    }
            if (found < 0) {
                found = int32_t(unique.size());
                unique.push_back(p);
                cells.emplace(key(p, 0, 0, 0), found);
            }
            remap[i] = found;
        }
    }
    out.merged = n - unique.size();
    std::vector<int32_t> used(unique.size(), -1);
    for (const auto& t : mesh.triangles) {
        std::array<int32_t, 3> r{remap[t[0]], remap[t[1]], remap[t[2]]};
        if (r[0] == r[1] || r[1] == r[2] || r[0] == r[2]) { ++out.dropped; continue; }
        for (int32_t& v : r) {
            if (used[v] < 0) {
                used[v] = int32_t(out.vertices.size());
                out.vertices.push_back(unique[v]);
            }
            v = used[v];
        }
        out.triangles.push_back(r);
    }
    return out;
}

std::string vertexName(const std::vector<Vec3d>& v, int32_t i) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "vertex %d at (%g, %g, %g)", i, v[i].x, v[i].y, v[i].z);
    return buf;
}

int32_t findRoot(std::vector<int32_t>& parent, int32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
}

uint64_t edgeKey(int32_t a, int32_t b) {
    if (a > b) std::swap(a, b);
    return (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
}

/// Face adjacency through shared edges: for each triangle its (up to 3) neighbours, -1 none.
/// Assumes manifold edges (checked first).
std::vector<std::array<int32_t, 3>> faceNeighbours(const std::vector<std::array<int32_t, 3>>& tris) {
    std::unordered_map<uint64_t, std::array<int32_t, 2>> edges;
    edges.reserve(tris.size() * 2);
    for (size_t t = 0; t < tris.size(); ++t)
        for (int k = 0; k < 3; ++k) {
            auto& e = edges.try_emplace(edgeKey(tris[t][k], tris[t][(k + 1) % 3]),
                                        std::array<int32_t, 2>{-1, -1}).first->second;
            (e[0] < 0 ? e[0] : e[1]) = int32_t(t);
        }
    std::vector<std::array<int32_t, 3>> nb(tris.size(), {-1, -1, -1});
    for (size_t t = 0; t < tris.size(); ++t)
        for (int k = 0; k < 3; ++k) {
            const auto& e = edges[edgeKey(tris[t][k], tris[t][(k + 1) % 3])];
            nb[t][k] = e[0] == int32_t(t) ? e[1] : e[0];
        }
    return nb;
}

/// Throws ParameterizationError unless the mesh is one manifold, consistently wound disk.
void checkDisk(const std::vector<Vec3d>& v, const std::vector<std::array<int32_t, 3>>& tris) {
    if (tris.empty()) throw ParameterizationError("scalp: the patch has no triangles");
    std::unordered_map<uint64_t, int> directed;   // directed edge -> uses
    std::unordered_map<uint64_t, int> undirected; // edge -> faces
    directed.reserve(tris.size() * 3);
    undirected.reserve(tris.size() * 2);
    for (size_t t = 0; t < tris.size(); ++t)
        for (int k = 0; k < 3; ++k) {
            int32_t a = tris[t][k], b = tris[t][(k + 1) % 3];
            uint64_t d = (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
            if (++directed[d] > 1)
                throw ParameterizationError(
                    "scalp: triangle " + std::to_string(t) + " is wound against its neighbour "
                    "across the edge from " + vertexName(v, a) + " to " + vertexName(v, b) +
                    " (inconsistent orientation, or a duplicated triangle)");
            if (++undirected[edgeKey(a, b)] > 2)
                throw ParameterizationError("scalp: the edge from " + vertexName(v, a) + " to " +
                                            vertexName(v, b) + " is shared by more than two "
                                            "triangles (non-manifold), triangle " + std::to_string(t));
        }
    // Pieces.
    std::vector<int32_t> parent(tris.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto nb = faceNeighbours(tris);
    for (size_t t = 0; t < tris.size(); ++t)
        for (int k = 0; k < 3; ++k)
            if (nb[t][k] >= 0) parent[findRoot(parent, int32_t(t))] = findRoot(parent, nb[t][k]);
    std::map<int32_t, size_t> pieces;
    for (size_t t = 0; t < tris.size(); ++t) ++pieces[findRoot(parent, int32_t(t))];
    if (pieces.size() > 1)
        throw ParameterizationError("scalp: the patch has " + std::to_string(pieces.size()) +
                                    " separate pieces; a scalp must be one piece (disk)");
    // Border loops: boundary edges form loops; a vertex with more than two boundary edges is a
    // bow-tie (non-manifold vertex).
    std::unordered_map<int32_t, std::vector<int32_t>> next;  // boundary: a -> b
    size_t boundaryEdges = 0;
    for (size_t t = 0; t < tris.size(); ++t)
        for (int k = 0; k < 3; ++k) {
            int32_t a = tris[t][k], b = tris[t][(k + 1) % 3];
            if (undirected[edgeKey(a, b)] == 1) { next[a].push_back(b); ++boundaryEdges; }
        }
    if (boundaryEdges == 0)
        throw ParameterizationError("scalp: the patch is a closed surface (no border); a scalp "
                                    "must be a disk: select or cut out the hairy region");
    for (const auto& [a, out] : next)
        if (out.size() > 1)
            throw ParameterizationError("scalp: " + vertexName(v, a) + " is a non-manifold "
                                        "(bow-tie) vertex where two border loops touch");
    std::vector<std::vector<int32_t>> loops;
    std::unordered_map<int32_t, bool> visited;
    for (const auto& [a0, out] : next) {
        if (visited[a0]) continue;
        std::vector<int32_t> loop;
        int32_t a = a0;
        while (!visited[a]) {
            visited[a] = true;
            loop.push_back(a);
            a = next[a].front();
        }
        loops.push_back(loop);
    }
    if (loops.size() > 1) {
        std::sort(loops.begin(), loops.end(),
                  [](const auto& x, const auto& y) { return x.size() > y.size(); });
        std::string where;
        for (size_t i = 1; i < loops.size() && i <= 3; ++i)
            where += (i > 1 ? "; " : "") + std::to_string(loops[i].size()) + " border edges near " +
                     vertexName(v, *std::min_element(loops[i].begin(), loops[i].end()));
        throw ParameterizationError("scalp: the patch has " + std::to_string(loops.size() - 1) +
                                    " hole(s) besides its outer border (" + where +
                                    "); a scalp must be a disk: fill the holes");
    }
    const int64_t chi = int64_t(v.size()) - int64_t(undirected.size()) + int64_t(tris.size());
    if (chi != 1)
        throw ParameterizationError("scalp: the patch has one border but Euler characteristic " +
                                    std::to_string(chi) + " (genus " + std::to_string((1 - chi) / 2) +
                                    ", it has handles); a scalp must be a disk");
}

}  // namespace

void ScalpOptions::validate() const {
    if (!(weldTolerance >= 0 && weldTolerance < 0.1))
        throw ValueError("scalp: weldTolerance must be in [0, 0.1) (fraction of the bounding-box "
                         "diagonal), got " + std::to_string(weldTolerance));
}

// ----------------------------------------------------------------------------------------------
// Building

Scalp Scalp::build(const TriMesh& patch, const ScalpOptions& options) {
    options.validate();
    const std::string where = patch.name.empty() ? std::string("scalp") : "scalp '" + patch.name + "'";
    patch.validate(where);
    if (patch.triangles.empty()) throw ValueError(where + ": the mesh has no triangles");
    Box3f box = patch.bounds();
    double diag = length(Vec3d(box.size()));
    if (!(diag > 0)) throw ValueError(where + ": all vertices coincide");
    Welded w = weld(patch, options.weldTolerance * diag);
    checkDisk(w.vertices, w.triangles);

    std::vector<Vec2d> raw = detail::parameterizeDiskCgal(w.vertices, w.triangles, options.method);
    for (size_t i = 0; i < raw.size(); ++i)
        if (!(std::isfinite(raw[i].x) && std::isfinite(raw[i].y)))
            throw ParameterizationError(where + ": the solver returned a non-finite UV at " +
                                        vertexName(w.vertices, int32_t(i)) +
                                        " (degenerate triangles?)");

    // Orientation: mirror u when the chart is wound clockwise, so that UV winding agrees with
    // the triangles' winding (and dP/du x dP/dv with the normal).
    double signedArea = 0;
    for (const auto& t : w.triangles) {
        Vec2d a = raw[t[0]], b = raw[t[1]], c = raw[t[2]];
        signedArea += (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    }
    if (signedArea < 0)
        for (Vec2d& p : raw) p.x = -p.x;
    // Principal axes, then uniform scale into the unit square, centred.
    Vec2d mean{0, 0};
    for (const Vec2d& p : raw) mean = mean + p;
    mean = mean * (1.0 / double(raw.size()));
    double sxx = 0, sxy = 0, syy = 0;
    for (const Vec2d& p : raw) {
        Vec2d d = p - mean;
        sxx += d.x * d.x; sxy += d.x * d.y; syy += d.y * d.y;
    }
    double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
    double ca = std::cos(angle), sa = std::sin(angle);
    double minX = 1e300, minY = 1e300, maxX = -1e300, maxY = -1e300;
    for (Vec2d& p : raw) {
        Vec2d d = p - mean;
        p = {ca * d.x + sa * d.y, -sa * d.x + ca * d.y};  // rotation: keeps orientation
        minX = std::min(minX, p.x); maxX = std::max(maxX, p.x);
        minY = std::min(minY, p.y); maxY = std::max(maxY, p.y);
    }
    double extent = std::max(maxX - minX, maxY - minY);
    if (!(extent > 0)) throw ParameterizationError(where + ": the chart collapsed to a point");
    // A hair of margin keeps texel centres on the border inside the chart.
    const double scale = (1.0 - 1e-6) / extent;
    Vec2d shift{0.5 - 0.5 * (minX + maxX) * scale, 0.5 - 0.5 * (minY + maxY) * scale};

    Scalp s;
    s.mMethod = options.method;
    s.mMesh.name = patch.name;
    s.mMesh.vertices.reserve(w.vertices.size());
    for (const Vec3d& p : w.vertices) s.mMesh.vertices.push_back(Vec3f(p));
    s.mMesh.triangles = w.triangles;
    s.mUV.resize(raw.size());
    for (size_t i = 0; i < raw.size(); ++i)
        s.mUV[i] = {float(std::clamp(raw[i].x * scale + shift.x, 0.0, 1.0)),
                    float(std::clamp(raw[i].y * scale + shift.y, 0.0, 1.0))};
    s.mQuality.weldedVertices = w.merged;
    s.mQuality.droppedTriangles = w.dropped;
    s.finish();
    return s;
}

void Scalp::finish() {
    const auto& V = mMesh.vertices;
    const auto& T = mMesh.triangles;
    mVertexNormals.assign(V.size(), Vec3d());
    mVertexTangents.assign(V.size(), Vec3d());
    mFaceTangents.assign(T.size(), Vec3d(1, 0, 0));
    double total3 = 0, total2 = 0;
    std::vector<double> area3(T.size()), area2(T.size());
    for (size_t t = 0; t < T.size(); ++t) {
        Vec3d p0 = vd(V[T[t][0]]), p1 = vd(V[T[t][1]]), p2 = vd(V[T[t][2]]);
        Vec2d u0 = Vec2d(mUV[T[t][0]].x, mUV[T[t][0]].y), u1 = Vec2d(mUV[T[t][1]].x, mUV[T[t][1]].y),
              u2 = Vec2d(mUV[T[t][2]].x, mUV[T[t][2]].y);
        Vec3d e1 = p1 - p0, e2 = p2 - p0;
        Vec3d n = cross(e1, e2);
        area3[t] = 0.5 * length(n);
        Vec2d d1 = u1 - u0, d2 = u2 - u0;
        double det = d1.x * d2.y - d2.x * d1.y;
        area2[t] = 0.5 * det;
        total3 += area3[t];
        total2 += std::fabs(area2[t]);
        Vec3d dPdu = std::fabs(det) > 1e-30 ? (e1 * d2.y - e2 * d1.y) * (1.0 / det) : e1;
        mFaceTangents[t] = normalizedOr(dPdu, normalizedOr(e1, Vec3d(1, 0, 0)));
        for (int k = 0; k < 3; ++k) {
            mVertexNormals[T[t][k]] += n;  // area weighted
            mVertexTangents[T[t][k]] += mFaceTangents[t] * area3[t];
        }
    }
    for (size_t i = 0; i < V.size(); ++i) {
        mVertexNormals[i] = normalizedOr(mVertexNormals[i], Vec3d(0, 0, 1));
        mVertexTangents[i] = normalizedOr(mVertexTangents[i], Vec3d(1, 0, 0));
    }
    mArea = total3;

    // Quality.
    ParamQuality& q = mQuality;
    q.flippedTriangles = q.degenerateTriangles = 0;
    q.maxAngleDistortion = 1; q.meanAngleDistortion = 0;
    q.minAreaRatio = 1e300; q.maxAreaRatio = 0;
    q.chartArea = total2;
    const double norm = total2 > 0 ? total3 / total2 : 1;
    size_t counted = 0;
    for (size_t t = 0; t < T.size(); ++t) {
        if (area2[t] < 0) ++q.flippedTriangles;
        if (!(area3[t] > 0) || area2[t] == 0) { ++q.degenerateTriangles; continue; }
        // Jacobian of the 3D -> 2D map in an orthonormal basis of the triangle's plane.
        Vec3d p0 = vd(V[T[t][0]]), e1 = vd(V[T[t][1]]) - p0, e2 = vd(V[T[t][2]]) - p0;
        Vec3d x = normalizedOr(e1, Vec3d(1, 0, 0));
        Vec3d y = normalizedOr(cross(normalizedOr(cross(e1, e2), Vec3d(0, 0, 1)), x), Vec3d(0, 1, 0));
        double a1x = dot(e1, x), a1y = dot(e1, y), a2x = dot(e2, x), a2y = dot(e2, y);
        Vec2f uf0 = mUV[T[t][0]], uf1 = mUV[T[t][1]], uf2 = mUV[T[t][2]];
        double b1x = uf1.x - uf0.x, b1y = uf1.y - uf0.y, b2x = uf2.x - uf0.x, b2y = uf2.y - uf0.y;
        // J * [a1 a2] = [b1 b2]  ->  J = B A^-1.
        double detA = a1x * a2y - a2x * a1y;
        double i00 = a2y / detA, i01 = -a2x / detA, i10 = -a1y / detA, i11 = a1x / detA;
        double j00 = b1x * i00 + b2x * i10, j01 = b1x * i01 + b2x * i11;
        double j10 = b1y * i00 + b2y * i10, j11 = b1y * i01 + b2y * i11;
        double fro = j00 * j00 + j01 * j01 + j10 * j10 + j11 * j11;
        double det = std::fabs(j00 * j11 - j01 * j10);
        double disc = std::sqrt(std::max(0.0, fro * fro - 4 * det * det));
        double s1 = std::sqrt(0.5 * (fro + disc)), s2 = std::sqrt(std::max(0.0, 0.5 * (fro - disc)));
        double angle = s2 > 0 ? s1 / s2 : 1e30;
        q.maxAngleDistortion = std::max(q.maxAngleDistortion, angle);
        q.meanAngleDistortion += angle;
        double ratio = std::fabs(area2[t]) / area3[t] * norm;
        q.minAreaRatio = std::min(q.minAreaRatio, ratio);
        q.maxAreaRatio = std::max(q.maxAreaRatio, ratio);
        ++counted;
    }
    q.meanAngleDistortion = counted ? q.meanAngleDistortion / double(counted) : 1;
    if (!counted) q.minAreaRatio = q.maxAreaRatio = 1;

    // Accelerators.
    auto accel = std::make_shared<Accel>();
    std::vector<Box3d> boxes(T.size());
    Box3d all;
    for (size_t t = 0; t < T.size(); ++t) {
        for (int k = 0; k < 3; ++k) boxes[t].extend(vd(V[T[t][k]]));
        all.extend(boxes[t]);
    }
    accel->grid3.build(boxes, all);
    Grid2& g2 = accel->grid2;
    g2.n = std::max(1, std::min(1024, int(std::ceil(std::sqrt(double(T.size()))))));
    std::vector<uint32_t> counts(size_t(g2.n) * g2.n + 1, 0);
    auto forCells2 = [&](size_t t, auto&& fn) {
        float minU = 2, minV = 2, maxU = -1, maxV = -1;
        for (int k = 0; k < 3; ++k) {
            const Vec2f& p = mUV[T[t][k]];
            minU = std::min(minU, p.x); maxU = std::max(maxU, p.x);
            minV = std::min(minV, p.y); maxV = std::max(maxV, p.y);
        }
        const float pad = 2e-5f;
        for (int y = g2.cellOf(minV - pad); y <= g2.cellOf(maxV + pad); ++y)
            for (int x = g2.cellOf(minU - pad); x <= g2.cellOf(maxU + pad); ++x)
                fn(size_t(y) * g2.n + x);
    };
    for (size_t t = 0; t < T.size(); ++t) forCells2(t, [&](size_t c) { ++counts[c + 1]; });
    g2.start.assign(counts.size(), 0);
    for (size_t i = 1; i < counts.size(); ++i) g2.start[i] = g2.start[i - 1] + counts[i];
    g2.items.assign(g2.start.back(), 0);
    std::vector<uint32_t> fill(g2.start.begin(), g2.start.end() - 1);
    for (size_t t = 0; t < T.size(); ++t)
        forCells2(t, [&](size_t c) { g2.items[fill[c]++] = int32_t(t); });
    mAccel = accel;
}

// ----------------------------------------------------------------------------------------------
// Patch extraction

TriMesh Scalp::extractPatch(const TriMesh& head, const std::vector<Vec3f>& roots, double radius) {
    const std::string where = head.name.empty() ? std::string("head mesh") : "head mesh '" + head.name + "'";
    if (!(radius > 0 && std::isfinite(radius)))
        throw ValueError(where + ": scalp radius must be > 0 scene units, got " + std::to_string(radius));
    head.validate(where);
    for (size_t i = 0; i < roots.size(); ++i)
        if (!isFinite(roots[i]))
            throw ValueError(where + ": root " + std::to_string(i) + " is not finite");
    if (roots.empty()) throw ValueError(where + ": no roots to find the scalp from");
    Box3f box = head.bounds();
    double diag = length(Vec3d(box.size()));
    Welded w = weld(head, 1e-7 * diag);

    // Hash the roots into cells of size `radius`.
    auto key = [&](int64_t x, int64_t y, int64_t z) { return (x * 73856093) ^ (y * 19349663) ^ (z * 83492791); };
    auto cell = [&](double v) { return int64_t(std::floor(v / radius)); };
    std::unordered_multimap<int64_t, int32_t> grid;
    grid.reserve(roots.size());
    for (size_t i = 0; i < roots.size(); ++i)
        grid.emplace(key(cell(roots[i].x), cell(roots[i].y), cell(roots[i].z)), int32_t(i));
    const size_t nt = w.triangles.size();
    std::vector<uint8_t> selected(nt, 0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nt), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t t = r.begin(); t != r.end(); ++t) {
            Vec3d a = w.vertices[w.triangles[t][0]], b = w.vertices[w.triangles[t][1]],
                  c = w.vertices[w.triangles[t][2]];
            Box3d bb;
            bb.extend(a); bb.extend(b); bb.extend(c);
            bool hit = false;
            for (int64_t z = cell(bb.min.z - radius); z <= cell(bb.max.z + radius) && !hit; ++z)
                for (int64_t y = cell(bb.min.y - radius); y <= cell(bb.max.y + radius) && !hit; ++y)
                    for (int64_t x = cell(bb.min.x - radius); x <= cell(bb.max.x + radius) && !hit; ++x) {
                        auto range = grid.equal_range(key(x, y, z));
                        for (auto it = range.first; it != range.second && !hit; ++it) {
                            double bary[3];
                            Vec3d p = vd(roots[it->second]);
                            hit = distance(closestPointOnTriangle(p, a, b, c, bary), p) <= radius;
                        }
                    }
            selected[t] = hit;
        }
    });
    // Face adjacency (tolerating non-manifold edges: first two faces of an edge).
    std::unordered_map<uint64_t, std::vector<int32_t>> edgeFaces;
    for (size_t t = 0; t < nt; ++t)
        for (int k = 0; k < 3; ++k)
            edgeFaces[edgeKey(w.triangles[t][k], w.triangles[t][(k + 1) % 3])].push_back(int32_t(t));
    auto components = [&](uint8_t want) {
        std::vector<int32_t> comp(nt, -1);
        int32_t count = 0;
        for (size_t s = 0; s < nt; ++s) {
            if (selected[s] != want || comp[s] >= 0) continue;
            std::vector<int32_t> stack{int32_t(s)};
            comp[s] = count;
            while (!stack.empty()) {
                int32_t t = stack.back();
                stack.pop_back();
                for (int k = 0; k < 3; ++k)
                    for (int32_t o : edgeFaces[edgeKey(w.triangles[t][k], w.triangles[t][(k + 1) % 3])])
                        if (selected[o] == want && comp[o] < 0) { comp[o] = count; stack.push_back(o); }
            }
            ++count;
        }
        return std::make_pair(comp, count);
    };
    auto [comp, count] = components(1);
    if (count == 0)
        throw ParameterizationError(where + ": no face lies within " + std::to_string(radius) +
                                    " scene units of a root; the roots are not on this mesh (or "
                                    "the scalp radius is too small)");
    std::vector<size_t> sizes(count, 0);
    for (size_t t = 0; t < nt; ++t) if (comp[t] >= 0) ++sizes[comp[t]];
    int32_t keep = int32_t(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
    for (size_t t = 0; t < nt; ++t) selected[t] = comp[t] == keep;
    // Holes: unselected pieces touching the selection, except the largest one (the outside).
    auto [ucomp, ucount] = components(0);
    std::vector<size_t> usizes(ucount, 0);
    std::vector<uint8_t> touches(ucount, 0);
    for (size_t t = 0; t < nt; ++t) {
        if (ucomp[t] < 0) continue;
        ++usizes[ucomp[t]];
        for (int k = 0; k < 3; ++k)
            for (int32_t o : edgeFaces[edgeKey(w.triangles[t][k], w.triangles[t][(k + 1) % 3])])
                if (selected[o]) touches[ucomp[t]] = 1;
    }
    int32_t outside = -1;
    for (int32_t c = 0; c < ucount; ++c)
        if (touches[c] && (outside < 0 || usizes[c] > usizes[outside])) outside = c;
    for (size_t t = 0; t < nt; ++t)
        if (ucomp[t] >= 0 && touches[ucomp[t]] && ucomp[t] != outside) selected[t] = 1;

    TriMesh out;
    out.name = head.name.empty() ? "scalp" : head.name + ":scalp";
    std::vector<int32_t> used(w.vertices.size(), -1);
    for (size_t t = 0; t < nt; ++t) {
        if (!selected[t]) continue;
        std::array<int32_t, 3> tri = w.triangles[t];
        for (int32_t& v : tri) {
            if (used[v] < 0) {
                used[v] = int32_t(out.vertices.size());
                out.vertices.push_back(Vec3f(w.vertices[v]));
            }
            v = used[v];
        }
        out.triangles.push_back(tri);
    }
    return out;
}

// ----------------------------------------------------------------------------------------------
// Queries

void Scalp::checkBinding(const RootBinding& b) const {
    if (b.triangle < 0 || size_t(b.triangle) >= mMesh.triangles.size())
        throw ValueError("scalp: root binding refers to triangle " + std::to_string(b.triangle) +
                         " of " + std::to_string(mMesh.triangles.size()));
}

RootBinding Scalp::bind(const Vec3f& pf) const {
    if (empty()) throw ValueError("scalp: binding a root to an empty scalp");
    if (!isFinite(pf)) throw ValueError("scalp: binding a root at a non-finite position");
    const Grid3& g = mAccel->grid3;
    const Vec3d p = vd(pf);
    int cx, cy, cz;
    g.cellOf(p, cx, cy, cz);
    double best = 1e300;
    RootBinding out;
    const int maxRing = std::max({g.nx, g.ny, g.nz});
    for (int r = 0; r <= maxRing; ++r) {
        for (int z = cz - r; z <= cz + r; ++z) {
            if (z < 0 || z >= g.nz) continue;
            for (int y = cy - r; y <= cy + r; ++y) {
                if (y < 0 || y >= g.ny) continue;
                for (int x = cx - r; x <= cx + r; ++x) {
                    if (x < 0 || x >= g.nx) continue;
                    if (std::max({std::abs(x - cx), std::abs(y - cy), std::abs(z - cz)}) != r) continue;
                    size_t c = g.index(x, y, z);
                    for (uint32_t i = g.start[c]; i < g.start[c + 1]; ++i) {
                        int32_t t = g.items[i];
                        const auto& tri = mMesh.triangles[t];
                        double bary[3];
                        Vec3d q = closestPointOnTriangle(p, vd(mMesh.vertices[tri[0]]),
                                                         vd(mMesh.vertices[tri[1]]),
                                                         vd(mMesh.vertices[tri[2]]), bary);
                        double d = lengthSquared(q - p);
                        if (d < best || (d == best && t < out.triangle)) {
                            best = d;
                            out.triangle = t;
                            for (int k = 0; k < 3; ++k) out.bary[k] = float(bary[k]);
                        }
                    }
                }
            }
        }
        if (out.bound() && std::sqrt(best) <= double(r) * g.cell) break;
    }
    return out;
}

std::vector<RootBinding> Scalp::bind(const std::vector<Vec3f>& points) const {
    std::vector<RootBinding> out(points.size());
    for (size_t i = 0; i < points.size(); ++i)
        if (!isFinite(points[i]))
            throw ValueError("scalp: root " + std::to_string(i) + " is not finite");
    tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size(), 64),
                      [&](const tbb::blocked_range<size_t>& r) {
                          for (size_t i = r.begin(); i != r.end(); ++i) out[i] = bind(points[i]);
                      });
    return out;
}

void Scalp::bindRoots(StrandSet& strands) const {
    std::vector<Vec3f> roots(strands.strandCount());
    for (size_t s = 0; s < roots.size(); ++s) {
        if (strands.pointsOf(s) == 0)
            throw ValueError("scalp: strand " + std::to_string(s) + " has no points to bind");
        roots[s] = strands.positions[strands.first(s)];
    }
    strands.roots = bind(roots);
    strands.rootUVs.resize(roots.size());
    for (size_t s = 0; s < roots.size(); ++s) strands.rootUVs[s] = uvOf(strands.roots[s]);
}

Vec3d Scalp::positionOf(const RootBinding& b) const {
    checkBinding(b);
    const auto& t = mMesh.triangles[b.triangle];
    return vd(mMesh.vertices[t[0]]) * double(b.bary[0]) + vd(mMesh.vertices[t[1]]) * double(b.bary[1]) +
           vd(mMesh.vertices[t[2]]) * double(b.bary[2]);
}

Vec2f Scalp::uvOf(const RootBinding& b) const {
    checkBinding(b);
    const auto& t = mMesh.triangles[b.triangle];
    return {mUV[t[0]].x * b.bary[0] + mUV[t[1]].x * b.bary[1] + mUV[t[2]].x * b.bary[2],
            mUV[t[0]].y * b.bary[0] + mUV[t[1]].y * b.bary[1] + mUV[t[2]].y * b.bary[2]};
}

Frame Scalp::frameOf(const RootBinding& b, const RigidTransform& head) const {
    checkBinding(b);
    const auto& t = mMesh.triangles[b.triangle];
    Vec3d n(0, 0, 0), tg(0, 0, 0);
    for (int k = 0; k < 3; ++k) {
        n += mVertexNormals[t[k]] * double(b.bary[k]);
        tg += mVertexTangents[t[k]] * double(b.bary[k]);
    }
    Vec3d p0 = vd(mMesh.vertices[t[0]]);
    Vec3d faceN = normalizedOr(cross(vd(mMesh.vertices[t[1]]) - p0, vd(mMesh.vertices[t[2]]) - p0),
                               Vec3d(0, 0, 1));
    Frame f;
    f.origin = positionOf(b);
    f.normal = normalizedOr(n, faceN);
    Vec3d proj = tg - f.normal * dot(tg, f.normal);
    if (length(proj) < 1e-6) proj = mFaceTangents[b.triangle] - f.normal * dot(mFaceTangents[b.triangle], f.normal);
    if (length(proj) < 1e-6) {  // tangent along the normal: any perpendicular
        Vec3d axis = std::fabs(f.normal.x) < 0.9 ? Vec3d(1, 0, 0) : Vec3d(0, 1, 0);
        proj = cross(f.normal, axis);
    }
    f.tangent = normalizedOr(proj, Vec3d(1, 0, 0));
    f.bitangent = cross(f.normal, f.tangent);
    return f.transformed(head);
}

RootBinding Scalp::locate(const Vec2f& uv, float tolerance) const {
    RootBinding out;
    if (empty() || !(std::isfinite(uv.x) && std::isfinite(uv.y))) return out;
    if (uv.x < -tolerance || uv.y < -tolerance || uv.x > 1 + tolerance || uv.y > 1 + tolerance)
        return out;
    const Grid2& g = mAccel->grid2;
    size_t c = size_t(g.cellOf(uv.y)) * g.n + g.cellOf(uv.x);
    double bestOut = 1e300;
    for (uint32_t i = g.start[c]; i < g.start[c + 1]; ++i) {
        int32_t t = g.items[i];
        const auto& tri = mMesh.triangles[t];
        Vec2d a(mUV[tri[0]].x, mUV[tri[0]].y), b(mUV[tri[1]].x, mUV[tri[1]].y),
              cc(mUV[tri[2]].x, mUV[tri[2]].y), p(uv.x, uv.y);
        double det = (b.x - a.x) * (cc.y - a.y) - (cc.x - a.x) * (b.y - a.y);
        if (std::fabs(det) < 1e-300) continue;
        double l1 = ((p.x - a.x) * (cc.y - a.y) - (cc.x - a.x) * (p.y - a.y)) / det;
        double l2 = ((b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y)) / det;
        double l0 = 1 - l1 - l2;
        double outside = std::max({-l0, -l1, -l2, 0.0});
        if (outside == 0) {
            out.triangle = t;
            out.bary[0] = float(l0); out.bary[1] = float(l1); out.bary[2] = float(l2);
            return out;
        }
        // Near the chart border: accept the least-outside triangle within tolerance (measured
        // roughly in UV units through the triangle's size).
        double size = std::sqrt(std::fabs(det));
        if (outside * size <= tolerance && outside < bestOut) {
            bestOut = outside;
            double c0 = std::max(l0, 0.0), c1 = std::max(l1, 0.0), c2 = std::max(l2, 0.0);
            double s = c0 + c1 + c2;
            out.triangle = t;
            out.bary[0] = float(c0 / s); out.bary[1] = float(c1 / s); out.bary[2] = float(c2 / s);
        }
    }
    return out;
}

}  // namespace hairsr
