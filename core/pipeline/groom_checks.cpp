// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/pipeline/groom_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace hairsr {

namespace {

/// Per strand: which findings it has and its extreme values (scene units).
struct StrandCheck {
    bool tiny = false, duplicate = false, rootInside = false, sampleInside = false;
    double length = 0;
    double rootDepth = 0, sampleDepth = 0;  // positive: how deep inside
    size_t duplicates = 0, samplesInside = 0;
};

GroomFinding collect(const std::vector<StrandCheck>& checks, bool StrandCheck::*flag, std::string what) {
    GroomFinding f;
    f.what = std::move(what);
    for (size_t s = 0; s < checks.size(); ++s)
        if (checks[s].*flag) {
            ++f.strands;
            if (f.first.size() < GroomFinding::kFirstStrands) f.first.push_back(s);
        }
    return f;
}

std::string number(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

}  // namespace

std::vector<GroomFinding> checkGroom(const StrandSet& groom, const SceneDesc& scene, const ColliderSet& colliders) {
    const size_t n = groom.strandCount();
    const double mm = 1000.0 * scene.metresPerUnit;  // scene units -> mm
    const double tiny = kTinyStrandMetres / scene.metresPerUnit;
    const double inside = -kInsideToleranceMetres / scene.metresPerUnit;  // signed distance below this
    std::vector<StrandCheck> checks(n);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 64), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t s = r.begin(); s != r.end(); ++s) {
            const uint32_t count = groom.pointsOf(s);
            if (count < 2) continue;
            const Vec3f* p = groom.positions.data() + groom.offsets[s];
            StrandCheck& c = checks[s];
            for (uint32_t i = 1; i < count; ++i) {
                const double l = distance(Vec3d(p[i]), Vec3d(p[i - 1]));
                c.length += l;
                if (l == 0) ++c.duplicates;
            }
            c.tiny = c.length < tiny;
            c.duplicate = c.duplicates > 0;
            if (colliders.empty()) continue;
            const double root = colliders.signedDistance(Vec3d(p[0]));
            if (root < inside) {
                c.rootInside = true;
                c.rootDepth = -root;
            }
            for (uint32_t i = 1; i < count; ++i) {
                const double d = colliders.signedDistance(Vec3d(p[i]));
                if (d < inside) {
                    ++c.samplesInside;
                    c.sampleDepth = std::max(c.sampleDepth, -d);
                }
            }
            c.sampleInside = c.samplesInside > 0;
        }
    });

    std::vector<GroomFinding> out;
    const std::string tolerance = number(kInsideToleranceMetres * 1000) + " mm";
    GroomFinding f =
        collect(checks, &StrandCheck::tiny, "strand(s) shorter than " + number(kTinyStrandMetres * 1000) + " mm");
    if (f.strands) {
        double shortest = 1e300;
        for (const StrandCheck& c : checks)
            if (c.tiny) shortest = std::min(shortest, c.length);
        f.detail = "the shortest " + number(shortest * mm) + " mm";
        out.push_back(std::move(f));
    }
    f = collect(checks, &StrandCheck::duplicate, "strand(s) with repeated points (zero-length segments)");
    if (f.strands) {
        size_t total = 0;
        for (const StrandCheck& c : checks) total += c.duplicates;
        f.detail = std::to_string(total) + " zero-length segment(s) in all";
        out.push_back(std::move(f));
    }
    f = collect(checks, &StrandCheck::rootInside,
                "strand(s) whose root is more than " + tolerance + " inside a collider at rest");
    if (f.strands) {
        double deepest = 0;
        for (const StrandCheck& c : checks) deepest = std::max(deepest, c.rootDepth);
        f.detail = "the deepest " + number(deepest * mm) + " mm inside";
        out.push_back(std::move(f));
    }
    f = collect(checks, &StrandCheck::sampleInside,
                "strand(s) with samples more than " + tolerance + " inside a collider at rest");
    if (f.strands) {
        double deepest = 0;
        size_t samples = 0;
        for (const StrandCheck& c : checks) {
            deepest = std::max(deepest, c.sampleDepth);
            samples += c.samplesInside;
        }
        f.detail = std::to_string(samples) + " sample(s), the deepest " + number(deepest * mm) +
                   " mm inside; the post-process pushes them out";
        out.push_back(std::move(f));
    }
    return out;
}

std::string describeFinding(const GroomFinding& f, const std::string& file) {
    std::string ids;
    for (size_t s : f.first) ids += (ids.empty() ? "" : ", ") + std::to_string(s);
    if (f.strands > f.first.size()) ids += ", ...";
    std::string line = file + ": " + std::to_string(f.strands) + " " + f.what + " (strand" +
                       (f.first.size() > 1 ? "s " : " ") + ids;
    if (!f.detail.empty()) line += "; " + f.detail;
    return line + ")";
}

}  // namespace hairsr
