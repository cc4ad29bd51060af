// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/collide/collider_query.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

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

// ---------------------------------------------------------------------------------------------
// batch() and lowerBounds(): four points at a time in AVX2 registers. Every expression below
// is the scalar one of collider_query.h, dense_level_set.h, analytic_shape.h and
// core/base/transform.h, operation for operation and in the same order (IEEE arithmetic is
// then the same in a vector lane). The functions carry target("avx2") and not "fma", so the
// compiler cannot fuse a multiply and an add into one rounding.

#if defined(__x86_64__) || defined(__i386__)
#define HAIRSR_QUERY_AVX2 1
#include <immintrin.h>
#endif

namespace hairsr {

#if HAIRSR_QUERY_AVX2
#define HAIRSR_AVX2 __attribute__((target("avx2")))

struct ColliderQuerySimd {
    using Entry = ColliderQuery::Entry;
    struct V3 {
        __m256d x, y, z;
    };

    HAIRSR_AVX2 static __m256d set1(double v) { return _mm256_set1_pd(v); }
    HAIRSR_AVX2 static __m256d add(__m256d a, __m256d b) { return _mm256_add_pd(a, b); }
    HAIRSR_AVX2 static __m256d sub(__m256d a, __m256d b) { return _mm256_sub_pd(a, b); }
    HAIRSR_AVX2 static __m256d mul(__m256d a, __m256d b) { return _mm256_mul_pd(a, b); }
    HAIRSR_AVX2 static __m256d div(__m256d a, __m256d b) { return _mm256_div_pd(a, b); }
    HAIRSR_AVX2 static __m256d lt(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
    HAIRSR_AVX2 static __m256d gt(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
    HAIRSR_AVX2 static __m256d ge(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_GE_OQ); }
    HAIRSR_AVX2 static __m256d le(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_LE_OQ); }
    HAIRSR_AVX2 static __m256d andm(__m256d a, __m256d b) { return _mm256_and_pd(a, b); }
    HAIRSR_AVX2 static __m256d andNot(__m256d a, __m256d b) { return _mm256_andnot_pd(a, b); }  // ~a & b
    /// m ? b : a, lane by lane.
    HAIRSR_AVX2 static __m256d pick(__m256d a, __m256d b, __m256d m) { return _mm256_blendv_pd(a, b, m); }
    HAIRSR_AVX2 static V3 pick(const V3& a, const V3& b, __m256d m) {
        return {pick(a.x, b.x, m), pick(a.y, b.y, m), pick(a.z, b.z, m)};
    }
    /// lerp(a, b, s) = a + (b - a) * s, as DenseLevelSet::interpolate() has it.
    HAIRSR_AVX2 static __m256d lerp(__m256d a, __m256d b, __m256d s) { return add(a, mul(sub(b, a), s)); }
    HAIRSR_AVX2 static __m256d allTrue() { return _mm256_castsi256_pd(_mm256_set1_epi64x(-1)); }

    HAIRSR_AVX2 static V3 load(const Vec3d* p) {
        return {_mm256_setr_pd(p[0].x, p[1].x, p[2].x, p[3].x), _mm256_setr_pd(p[0].y, p[1].y, p[2].y, p[3].y),
                _mm256_setr_pd(p[0].z, p[1].z, p[2].z, p[3].z)};
    }
    HAIRSR_AVX2 static V3 splat(const Vec3d& v) { return {set1(v.x), set1(v.y), set1(v.z)}; }
    HAIRSR_AVX2 static V3 add(const V3& a, const V3& b) { return {add(a.x, b.x), add(a.y, b.y), add(a.z, b.z)}; }
    HAIRSR_AVX2 static V3 sub(const V3& a, const V3& b) { return {sub(a.x, b.x), sub(a.y, b.y), sub(a.z, b.z)}; }
    HAIRSR_AVX2 static V3 mul(const V3& a, __m256d s) { return {mul(a.x, s), mul(a.y, s), mul(a.z, s)}; }
    HAIRSR_AVX2 static V3 div(const V3& a, __m256d s) { return {div(a.x, s), div(a.y, s), div(a.z, s)}; }
    /// dot(a, b) = a.x * b.x + a.y * b.y + a.z * b.z, left to right.
    HAIRSR_AVX2 static __m256d dot(const V3& a, const V3& b) {
        return add(add(mul(a.x, b.x), mul(a.y, b.y)), mul(a.z, b.z));
    }
    /// cross(a, b) with a a constant (a quaternion's vector part).
    HAIRSR_AVX2 static V3 cross(const V3& a, const V3& b) {
        return {sub(mul(a.y, b.z), mul(a.z, b.y)), sub(mul(a.z, b.x), mul(a.x, b.z)), sub(mul(a.x, b.y), mul(a.y, b.x))};
    }
    /// Quatd::rotate(): v + t * w + cross(q, t) with t = cross(q, v) * 2.
    HAIRSR_AVX2 static V3 rotate(const Quatd& r, const V3& v) {
        const V3 q{set1(r.x), set1(r.y), set1(r.z)};
        const V3 t = mul(cross(q, v), set1(2.0));
        return add(add(v, mul(t, set1(r.w))), cross(q, t));
    }
    HAIRSR_AVX2 static V3 apply(const RigidTransform& t, const V3& p) { return add(rotate(t.rotation, p), splat(t.translation)); }
    HAIRSR_AVX2 static __m256d insideBox(const Box3d& b, const V3& p) {
        return andm(andm(andm(ge(p.x, set1(b.min.x)), le(p.x, set1(b.max.x))), andm(ge(p.y, set1(b.min.y)), le(p.y, set1(b.max.y)))),
                    andm(ge(p.z, set1(b.min.z)), le(p.z, set1(b.max.z))));
    }
    /// ColliderQuery::boxLowerBound(): distance(p, cwiseMax(b.min, cwiseMin(p, b.max))) + grow.
    HAIRSR_AVX2 static __m256d boxLowerBound(const Box3d& b, const V3& p, double grow) {
        // cwiseMin(p, max) = p < max ? p : max = minpd(p, max); cwiseMax(min, c) = min > c ? min : c.
        const V3 c{_mm256_max_pd(set1(b.min.x), _mm256_min_pd(p.x, set1(b.max.x))),
                   _mm256_max_pd(set1(b.min.y), _mm256_min_pd(p.y, set1(b.max.y))),
                   _mm256_max_pd(set1(b.min.z), _mm256_min_pd(p.z, set1(b.max.z)))};
        const V3 d = sub(p, c);
        return add(_mm256_sqrt_pd(dot(d, d)), set1(grow));
    }
    /// DenseLevelSet::floorInt(): int(x) - int(x < double(int(x))), as a double.
    HAIRSR_AVX2 static __m256d floorInt(__m256d x, __m128i* asInt) {
        const __m128i i = _mm256_cvttpd_epi32(x);
        const __m256d di = _mm256_cvtepi32_pd(i);
        const __m128i below = _mm256_cvtpd_epi32(andm(lt(x, di), set1(1.0)));
        const __m128i f = _mm_sub_epi32(i, below);
        *asInt = f;
        return _mm256_cvtepi32_pd(f);
    }
    /// 0 <= a < n for each 32-bit lane, as a 64-bit lane mask.
    HAIRSR_AVX2 static __m256d inRange(__m128i a, int n) {
        const __m128i ok = _mm_and_si128(_mm_cmpgt_epi32(a, _mm_set1_epi32(-1)), _mm_cmpgt_epi32(_mm_set1_epi32(n), a));
        return _mm256_castsi256_pd(_mm256_cvtepi32_epi64(ok));
    }
    /// base[idx] and base[idx + 1] of each lane, as doubles.
    HAIRSR_AVX2 static void gatherPair(const float* base, __m256i idx, __m256d& lo, __m256d& hi) {
        const __m256i pairs = _mm256_i64gather_epi64(reinterpret_cast<const long long*>(base), idx, 4);
        // Lane k holds (base[idx_k], base[idx_k + 1]) as floats 2k, 2k + 1: evens then odds.
        const __m256 split = _mm256_permutevar8x32_ps(_mm256_castsi256_ps(pairs), _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7));
        lo = _mm256_cvtps_pd(_mm256_castps256_ps128(split));
        hi = _mm256_cvtps_pd(_mm256_extractf128_ps(split, 1));
    }

    /// DenseLevelSet::farDistance() at rest-frame points `r` outside the padded bounds: the
    /// distance to them plus the background, the normal away from the centre of the bounds.
    HAIRSR_AVX2 static __m256d farDistance(const DenseLevelSet& g, const V3& r, V3* normal, __m256d& ok) {
        const V3 o{farAxis(set1(g.search.min.x), r.x, set1(g.search.max.x)), farAxis(set1(g.search.min.y), r.y, set1(g.search.max.y)),
                   farAxis(set1(g.search.min.z), r.z, set1(g.search.max.z))};
        const __m256d outside = _mm256_sqrt_pd(dot(o, o));
        ok = andm(ok, gt(outside, set1(0.0)));
        if (normal) {
            const V3 v = sub(r, splat(g.bounds.center()));
            const __m256d l = _mm256_sqrt_pd(dot(v, v));
            ok = andm(ok, gt(l, set1(1e-30)));  // normalizedOr()'s fallback: the scalar path
            *normal = div(v, l);
        }
        const __m256d d = add(outside, set1(g.background));
        ok = andm(ok, ge(d, set1(0.0)));  // farDistance() >= 0, or the scalar path goes on
        return d;
    }
    /// std::max({lo - x, 0.0, x - hi}): the first largest of the three, left to right.
    HAIRSR_AVX2 static __m256d farAxis(__m256d lo, __m256d x, __m256d hi) {
        __m256d m = sub(lo, x);
        m = pick(m, set1(0.0), lt(m, set1(0.0)));
        const __m256d b = sub(x, hi);
        return pick(m, b, lt(m, b));
    }

    /// DenseLevelSet::query() at rest-frame points `r`; `ok` lanes are the ones it answers here
    /// (the others: the scalar path).
    HAIRSR_AVX2 static __m256d gridQuery(const DenseLevelSet& g, const V3& r, V3* normal, __m256d& ok) {
        if (g.values.empty() || g.size[0] < 2 || g.size[1] < 2 || g.size[2] < 2) {
            ok = _mm256_setzero_pd();
            return set1(0);
        }
        // Outside the padded bounds: farDistance().
        const __m256d inSearch = insideBox(g.search, r);
        __m256d farD = set1(0), farOk = allTrue();
        V3 farN{set1(0), set1(0), set1(1)};
        const int inMask = _mm256_movemask_pd(inSearch);
        if (inMask != 0xf) farD = farDistance(g, r, normal ? &farN : nullptr, farOk);
        if (inMask == 0) {
            ok = andm(ok, farOk);
            if (normal) *normal = farN;
            return farD;
        }
        const __m256d okFar = andm(ok, farOk);
        ok = andm(ok, inSearch);
        const __m256d vox = set1(g.voxel);
        const V3 q{div(sub(r.x, set1(g.origin.x)), vox), div(sub(r.y, set1(g.origin.y)), vox),
                   div(sub(r.z, set1(g.origin.z)), vox)};
        __m128i ix, iy, iz;
        const __m256d fx = floorInt(q.x, &ix), fy = floorInt(q.y, &iy), fz = floorInt(q.z, &iz);
        const V3 t{sub(q.x, fx), sub(q.y, fy), sub(q.z, fz)};
        const __m128i a = _mm_sub_epi32(ix, _mm_set1_epi32(g.lo[0])), b = _mm_sub_epi32(iy, _mm_set1_epi32(g.lo[1])),
                      c = _mm_sub_epi32(iz, _mm_set1_epi32(g.lo[2]));
        ok = andm(ok, andm(andm(inRange(a, g.size[0] - 1), inRange(b, g.size[1] - 1)), inRange(c, g.size[2] - 1)));
        __m256i idx = _mm256_add_epi64(_mm256_add_epi64(_mm256_mul_epi32(_mm256_cvtepi32_epi64(a), _mm256_set1_epi64x(g.strideX)),
                                                        _mm256_mul_epi32(_mm256_cvtepi32_epi64(b), _mm256_set1_epi64x(g.strideY))),
                                       _mm256_cvtepi32_epi64(c));
        idx = _mm256_and_si256(idx, _mm256_castpd_si256(ok));  // lanes not answered read cell 0
        const float* base = g.values.data();
        const int64_t sx = g.strideX, sy = g.strideY;
        // The corners in z pairs (cells c and c + 1 lie next to each other): one 64-bit gather
        // reads both values of each of the four points.
        __m256d v000, v001, v010, v011, v100, v101, v110, v111;
        gatherPair(base, idx, v000, v001);
        gatherPair(base + sy, idx, v010, v011);
        gatherPair(base + sx, idx, v100, v101);
        gatherPair(base + sx + sy, idx, v110, v111);
        // DenseLevelSet::interpolate().
        const __m256d x00 = lerp(v000, v100, t.x), x10 = lerp(v010, v110, t.x);
        const __m256d x01 = lerp(v001, v101, t.x), x11 = lerp(v011, v111, t.x);
        const __m256d y0 = lerp(x00, x10, t.y), y1 = lerp(x01, x11, t.y);
        if (normal) {
            const V3 grad{lerp(lerp(sub(v100, v000), sub(v110, v010), t.y), lerp(sub(v101, v001), sub(v111, v011), t.y), t.z),
                          lerp(lerp(sub(v010, v000), sub(v110, v100), t.x), lerp(sub(v011, v001), sub(v111, v101), t.x), t.z),
                          sub(y1, y0)};
            const __m256d l2 = dot(grad, grad);
            ok = andNot(lt(l2, set1(1e-24)), ok);  // a flat spot: the scalar path's neighbours
            // normalFrom(): g / length(g) (length > 1e-30 where the gradient is not flat).
            *normal = pick(farN, div(grad, _mm256_sqrt_pd(l2)), inSearch);
        }
        ok = pick(okFar, ok, inSearch);
        return pick(farD, lerp(y0, y1, t.z), inSearch);
    }

    /// AnalyticShape::signedDistance() at rest-frame points `r`; `ok` cleared where the normal
    /// needs the scalar fallback (a point on the axis or at the centre).
    HAIRSR_AVX2 static __m256d shapeQuery(const AnalyticShape& s, const V3& r, V3* normal, __m256d& ok) {
        V3 d;
        if (s.kind == AnalyticShape::Kind::Sphere) {
            d = sub(r, splat(s.a));
        } else {
            const Vec3d ab = s.b - s.a;
            const double l2 = lengthSquared(ab);
            const V3 abv = splat(ab);
            __m256d t = l2 > 0 ? div(dot(sub(r, splat(s.a)), abv), set1(l2)) : set1(0.0);
            // t < 0 ? 0 : (t > 1 ? 1 : t)
            t = pick(pick(t, set1(1.0), gt(t, set1(1.0))), set1(0.0), lt(t, set1(0.0)));
            const V3 c = add(splat(s.a), mul(abv, t));
            d = sub(r, c);
        }
        const __m256d l = _mm256_sqrt_pd(dot(d, d));
        if (normal) {
            ok = andm(ok, gt(l, set1(1e-300)));
            *normal = div(d, l);
        }
        return sub(l, set1(s.radius));
    }

    /// One entry's answer (ColliderQuery::one()) at world points `p`.
    HAIRSR_AVX2 static __m256d one(const Entry& e, const V3& p, V3* normal, __m256d& ok) {
        if (!e.analytic && !e.grid) {
            ok = _mm256_setzero_pd();
            return set1(0);
        }
        const V3 r = apply(e.restFromWorld, p);
        V3 n;
        const __m256d d = e.analytic ? shapeQuery(e.shape, r, normal ? &n : nullptr, ok)
                                     : gridQuery(*e.grid, r, normal ? &n : nullptr, ok);
        if (normal) *normal = rotate(e.worldFromRest.rotation, n);
        return d;
    }

    /// ColliderQuery::nearest() at four points; `ok` lanes answered.
    HAIRSR_AVX2 static void nearest4(const ColliderQuery& q, const Vec3d* pts, double* dOut, Vec3d* nOut,
                                     int* whichOut, bool* okOut) {
        const V3 p = load(pts);
        __m256d best = set1(std::numeric_limits<double>::infinity());
        V3 bestN = q.mBoxed ? V3{set1(0), set1(0), set1(1)} : V3{set1(0), set1(0), set1(0)};
        __m256d ok = allTrue();
        __m256d bestI = set1(-1.0);
        const bool wantN = nOut != nullptr;
        for (size_t i = 0; i < q.mEntries.size(); ++i) {
            __m256d in = allTrue();
            if (q.mBoxed) in = insideBox(q.mGrown[i], p);
            __m256d d = set1(0);
            V3 n{set1(0), set1(0), set1(0)};
            if (_mm256_movemask_pd(in) != 0) {
                __m256d entryOk = allTrue();
                d = one(q.mEntries[i], p, wantN ? &n : nullptr, entryOk);
                ok = andm(ok, _mm256_or_pd(andNot(in, allTrue()), entryOk));
            }
            if (q.mBoxed && _mm256_movemask_pd(in) != 0xf) {
                d = pick(boxLowerBound(q.mGrown[i], p, q.mGrow), d, in);
                n = pick(V3{set1(0), set1(0), set1(1)}, n, in);
            }
            const __m256d upd = lt(d, best);
            best = pick(best, d, upd);
            bestI = pick(bestI, set1(double(i)), upd);
            if (wantN) bestN = pick(bestN, n, upd);
        }
        alignas(32) double bx[4], by[4], bz[4], okm[4], bi[4];
        _mm256_store_pd(bi, bestI);
        _mm256_store_pd(dOut, best);
        _mm256_store_pd(okm, ok);
        if (wantN) {
            _mm256_store_pd(bx, bestN.x);
            _mm256_store_pd(by, bestN.y);
            _mm256_store_pd(bz, bestN.z);
        }
        for (int k = 0; k < 4; ++k) {
            uint64_t bits;
            std::memcpy(&bits, &okm[k], 8);
            okOut[k] = bits != 0;
            if (wantN) nOut[k] = Vec3d(bx[k], by[k], bz[k]);
            if (whichOut) whichOut[k] = int(bi[k]);
        }
    }

    /// ColliderQuery::lowerBound() at four points; `ok` lanes answered.
    HAIRSR_AVX2 static void lowerBound4(const ColliderQuery& q, const Vec3d* pts, double* out, bool* okOut) {
        const V3 p = load(pts);
        __m256d best = set1(std::numeric_limits<double>::infinity());
        __m256d ok = allTrue();
        for (size_t i = 0; i < q.mEntries.size(); ++i) {
            const Entry& e = q.mEntries[i];
            __m256d in = allTrue();
            if (q.mBoxed) in = insideBox(q.mGrown[i], p);
            __m256d d = set1(0);
            if (_mm256_movemask_pd(in) != 0) {
                __m256d entryOk = allTrue();
                if (e.grid && !e.grid->blockMin.empty()) {
                    const DenseLevelSet& g = *e.grid;
                    const V3 r = apply(e.restFromWorld, p);
                    // DenseLevelSet::lowerBound(): outside the padded bounds the far distance,
                    // else the block of the cell under r, found with invVoxel; outside the
                    // copy, the scalar path.
                    const __m256d inSearch = insideBox(g.search, r);
                    __m256d farD = set1(0), farOk = allTrue();
                    if (_mm256_movemask_pd(inSearch) != 0xf) farD = farDistance(g, r, nullptr, farOk);
                    const __m256d okFar = farOk;
                    entryOk = inSearch;
                    const __m256d inv = set1(g.invVoxel);
                    __m128i ix, iy, iz;
                    floorInt(mul(sub(r.x, set1(g.origin.x)), inv), &ix);
                    floorInt(mul(sub(r.y, set1(g.origin.y)), inv), &iy);
                    floorInt(mul(sub(r.z, set1(g.origin.z)), inv), &iz);
                    const __m128i a = _mm_sub_epi32(ix, _mm_set1_epi32(g.lo[0])),
                                  b = _mm_sub_epi32(iy, _mm_set1_epi32(g.lo[1])),
                                  c = _mm_sub_epi32(iz, _mm_set1_epi32(g.lo[2]));
                    entryOk = andm(entryOk, andm(andm(inRange(a, g.size[0] - 1), inRange(b, g.size[1] - 1)),
                                                 inRange(c, g.size[2] - 1)));
                    const __m128i sh = _mm_cvtsi32_si128(g.blockShift);
                    __m128i blk = _mm_add_epi32(
                        _mm_mullo_epi32(_mm_add_epi32(_mm_mullo_epi32(_mm_srl_epi32(a, sh), _mm_set1_epi32(g.blocks[1])),
                                                      _mm_srl_epi32(b, sh)),
                                        _mm_set1_epi32(g.blocks[2])),
                        _mm_srl_epi32(c, sh));
                    // Lanes not answered read block 0.
                    blk = _mm_and_si128(blk, _mm_cmpgt_epi32(_mm256_cvtpd_epi32(andm(entryOk, set1(1.0))),
                                                             _mm_setzero_si128()));
                    d = pick(farD, _mm256_cvtps_pd(_mm_i32gather_ps(g.blockMin.data(), blk, 4)), inSearch);
                    entryOk = pick(okFar, entryOk, inSearch);
                } else if (e.analytic || e.grid) {
                    d = one(e, p, nullptr, entryOk);
                } else {
                    entryOk = _mm256_setzero_pd();
                }
                ok = andm(ok, _mm256_or_pd(andNot(in, allTrue()), entryOk));
            }
            if (q.mBoxed && _mm256_movemask_pd(in) != 0xf) d = pick(boxLowerBound(q.mGrown[i], p, q.mGrow), d, in);
            best = _mm256_min_pd(d, best);  // std::min(best, d) = d < best ? d : best
        }
        alignas(32) double okm[4];
        _mm256_storeu_pd(out, best);
        _mm256_store_pd(okm, ok);
        for (int k = 0; k < 4; ++k) {
            uint64_t bits;
            std::memcpy(&bits, &okm[k], 8);
            okOut[k] = bits != 0;
        }
    }
};

namespace {
bool haveAvx2() {
    static const bool yes = __builtin_cpu_supports("avx2");
    return yes;
}
/// Points k0.. of p[0, n) as a group of four (the last one repeated past n); returns how many
/// are real.
size_t groupOfFour(const Vec3d* p, size_t n, size_t k0, Vec3d (&pts)[4]) {
    const size_t m = std::min<size_t>(4, n - k0);
    for (size_t k = 0; k < 4; ++k) pts[k] = p[k0 + std::min(k, m - 1)];
    return m;
}
}  // namespace
#endif

bool ColliderQuery::vectorized() {
#if HAIRSR_QUERY_AVX2
    return haveAvx2();
#else
    return false;
#endif
}

void ColliderQuery::batch(const Vec3d* p, size_t n, double* d, Vec3d* normals, int* which) const {
#if HAIRSR_QUERY_AVX2
    if (haveAvx2() && !mEntries.empty()) {
        for (size_t k0 = 0; k0 < n; k0 += 4) {
            Vec3d pts[4];
            const size_t m = groupOfFour(p, n, k0, pts);
            alignas(32) double dd[4];
            Vec3d nn[4];
            int ww[4];
            bool ok[4];
            ColliderQuerySimd::nearest4(*this, pts, dd, normals ? nn : nullptr, ww, ok);
            for (size_t k = 0; k < m; ++k) {
                if (ok[k]) {
                    d[k0 + k] = dd[k];
                    if (normals) normals[k0 + k] = nn[k];
                    if (which) which[k0 + k] = ww[k];
                } else {
                    d[k0 + k] = nearest(pts[k], normals ? &normals[k0 + k] : nullptr, which ? &which[k0 + k] : nullptr);
                }
            }
        }
        return;
    }
#endif
    for (size_t k = 0; k < n; ++k)
        d[k] = nearest(p[k], normals ? &normals[k] : nullptr, which ? &which[k] : nullptr);
}

void ColliderQuery::lowerBounds(const Vec3d* p, size_t n, double* out) const {
#if HAIRSR_QUERY_AVX2
    if (haveAvx2() && !mEntries.empty()) {
        for (size_t k0 = 0; k0 < n; k0 += 4) {
            Vec3d pts[4];
            const size_t m = groupOfFour(p, n, k0, pts);
            double lb[4];
            bool ok[4];
            ColliderQuerySimd::lowerBound4(*this, pts, lb, ok);
            for (size_t k = 0; k < m; ++k) out[k0 + k] = ok[k] ? lb[k] : lowerBound(pts[k]);
        }
        return;
    }
#endif
    for (size_t k = 0; k < n; ++k) out[k] = lowerBound(p[k]);
}

}  // namespace hairsr
