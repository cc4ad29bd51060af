// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/collide/collider_query.h"

#include "core/base/error.h"

namespace hairsr {

Box3d worldBounds(const Collider& collider) {
    const Box3d rb = collider.restBounds();
    Box3d wb;
    if (rb.empty()) return wb;
    for (int k = 0; k < 8; ++k)
        wb.extend(collider.transform().apply(
            {k & 1 ? rb.max.x : rb.min.x, k & 2 ? rb.max.y : rb.min.y, k & 4 ? rb.max.z : rb.min.z}));
    return wb;
}

ColliderQuery::ColliderQuery(const ColliderSet& set) : mSet(&set) {
    mEntries.reserve(set.size());
    for (size_t i = 0; i < set.size(); ++i) {
        Entry e;
        e.collider = &set[i];
        e.grid = e.collider->denseLevelSet();
        if (const AnalyticShape* s = e.collider->analyticShape()) {
            e.analytic = true;
            e.shape = *s;
        }
        e.worldFromRest = e.collider->transform();
        e.restFromWorld = e.worldFromRest.inverse();  // as Collider::setTransform() keeps it
        mEntries.push_back(e);
    }
}

void ColliderQuery::setBounds(const std::vector<Box3d>& worldBoxes, double grow) {
    if (worldBoxes.size() != mEntries.size())
        throw ValueError("collider query: " + std::to_string(worldBoxes.size()) + " bounding boxes for " +
                         std::to_string(mEntries.size()) + " colliders");
    if (!(grow >= 0 && std::isfinite(grow)))
        throw ValueError("collider query: the box margin must be >= 0 scene units, got " + std::to_string(grow));
    mGrow = grow;
    mGrown.clear();
    mBoxed = !worldBoxes.empty();
    for (const Box3d& b : worldBoxes) {
        if (b.empty()) {  // an unbounded collider: every point may be near it
            mBoxed = false;
            mGrown.clear();
            return;
        }
        Box3d g = b;
        g.min = b.min - Vec3d(grow, grow, grow);
        g.max = b.max + Vec3d(grow, grow, grow);
        mGrown.push_back(g);
    }
}

size_t ColliderQuery::inlined() const {
    size_t n = 0;
    for (const Entry& e : mEntries) n += e.grid != nullptr || e.analytic;
    return n;
}

}  // namespace hairsr
