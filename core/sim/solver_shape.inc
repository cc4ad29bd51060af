// SPDX-License-Identifier: GPL-3.0-or-later
// The shape stage of the solver (core/sim/solver.h step 3) for one pack of kPackLanes strands
// at once: every quantity is a vector of one value per strand (lane), so the long dependency
// chains of one strand (the frame carried from root to tip, the Thomas sweeps) run side by side
// for kPackLanes strands and the work uses the SIMD units.
//
// Included by core/sim/solver.cpp once per instruction set, inside its own namespace, after
// these are defined there:
//   VD          GCC vector of kW doubles;   VM  the matching int64 mask vector (VD < VD);
//   kW          lanes per machine vector (kPackLanes is a multiple);
//   vsqrtV(VD)  element-wise correctly rounded square root.
// Each lane computes exactly what the scalar description in solver.cpp computes, with the same
// operations in the same order; lanes never mix, so a strand's result does not depend on the
// strands packed beside it, the instruction set, or the thread count. Only + - * / and sqrt
// are used (no fused multiply-add), all correctly rounded in IEEE double.

constexpr int kParts = kPackLanes / kW;
typedef VD VDA __attribute__((may_alias));
typedef VM VMA __attribute__((may_alias));

/// One double per lane.
struct Pk { VD v[kParts]; };
/// One mask per lane (all bits set = true).
struct Mk { VM v[kParts]; };

static inline __attribute__((always_inline)) Pk ld(const Lane8& a) {
    Pk r;
    for (int j = 0; j < kParts; ++j) r.v[j] = reinterpret_cast<const VDA*>(a.v)[j];
    return r;
}
static inline __attribute__((always_inline)) void st(Lane8& a, const Pk& r) {
    for (int j = 0; j < kParts; ++j) reinterpret_cast<VDA*>(a.v)[j] = r.v[j];
}
static inline __attribute__((always_inline)) Pk pk(double s) {
    Pk r;
    for (int j = 0; j < kParts; ++j) r.v[j] = VD{} + s;
    return r;
}
static inline __attribute__((always_inline)) Pk operator+(Pk a, const Pk& b) { for (int j = 0; j < kParts; ++j) a.v[j] += b.v[j]; return a; }
static inline __attribute__((always_inline)) Pk operator-(Pk a, const Pk& b) { for (int j = 0; j < kParts; ++j) a.v[j] -= b.v[j]; return a; }
static inline __attribute__((always_inline)) Pk operator*(Pk a, const Pk& b) { for (int j = 0; j < kParts; ++j) a.v[j] *= b.v[j]; return a; }
static inline __attribute__((always_inline)) Pk operator/(Pk a, const Pk& b) { for (int j = 0; j < kParts; ++j) a.v[j] /= b.v[j]; return a; }
static inline __attribute__((always_inline)) Pk operator*(Pk a, double s) { for (int j = 0; j < kParts; ++j) a.v[j] *= s; return a; }
static inline __attribute__((always_inline)) Pk operator-(Pk a) { for (int j = 0; j < kParts; ++j) a.v[j] = -a.v[j]; return a; }
static inline __attribute__((always_inline)) Pk vsqrt(Pk a) { for (int j = 0; j < kParts; ++j) a.v[j] = vsqrtV(a.v[j]); return a; }
static inline __attribute__((always_inline)) Pk vabs(Pk a) {
    for (int j = 0; j < kParts; ++j) a.v[j] = a.v[j] < 0 ? -a.v[j] : a.v[j];
    return a;
}
static inline __attribute__((always_inline)) Pk vmax(Pk a, const Pk& b) {
    for (int j = 0; j < kParts; ++j) a.v[j] = a.v[j] < b.v[j] ? b.v[j] : a.v[j];
    return a;
}

static inline __attribute__((always_inline)) Mk operator<(const Pk& a, const Pk& b) {
    Mk m;
    for (int j = 0; j < kParts; ++j) m.v[j] = a.v[j] < b.v[j];
    return m;
}
static inline __attribute__((always_inline)) Mk operator>(const Pk& a, const Pk& b) { return b < a; }
static inline __attribute__((always_inline)) Mk operator&(Mk a, const Mk& b) { for (int j = 0; j < kParts; ++j) a.v[j] &= b.v[j]; return a; }
static inline __attribute__((always_inline)) Mk operator|(Mk a, const Mk& b) { for (int j = 0; j < kParts; ++j) a.v[j] |= b.v[j]; return a; }
static inline __attribute__((always_inline)) Mk operator~(Mk a) { for (int j = 0; j < kParts; ++j) a.v[j] = ~a.v[j]; return a; }
static inline __attribute__((always_inline)) Mk mkNone() { Mk m; for (int j = 0; j < kParts; ++j) m.v[j] = VM{}; return m; }
static inline __attribute__((always_inline)) Mk mkAll() { return ~mkNone(); }
/// Lanes whose point count exceeds k (point k exists).
static inline __attribute__((always_inline)) Mk hasPoint(const Lane8i& counts, int64_t k) {
    Mk m;
    for (int j = 0; j < kParts; ++j) m.v[j] = (VM{} + k) < reinterpret_cast<const VMA*>(counts.v)[j];
    return m;
}
/// Lanes where x is finite (x - x is 0 only then).
static inline __attribute__((always_inline)) Mk isFiniteLane(const Pk& x) {
    Mk m;
    for (int j = 0; j < kParts; ++j) m.v[j] = (x.v[j] - x.v[j]) == 0;
    return m;
}
static inline __attribute__((always_inline)) bool any(const Mk& m) {
    VM o = m.v[0];
    for (int j = 1; j < kParts; ++j) o |= m.v[j];
    for (int e = 0; e < kW; ++e)
        if (o[e]) return true;
    return false;
}
static inline __attribute__((always_inline)) bool lane(const Mk& m, int l) { return m.v[l / kW][l % kW] != 0; }
static inline __attribute__((always_inline)) Pk sel(const Mk& m, const Pk& a, const Pk& b) {
    Pk r;
    for (int j = 0; j < kParts; ++j) r.v[j] = m.v[j] ? a.v[j] : b.v[j];
    return r;
}

struct P3 { Pk x, y, z; };
static inline __attribute__((always_inline)) P3 ld3(const Lane8* a) { return {ld(a[0]), ld(a[1]), ld(a[2])}; }
static inline __attribute__((always_inline)) void st3(Lane8* a, const P3& v) { st(a[0], v.x); st(a[1], v.y); st(a[2], v.z); }
static inline __attribute__((always_inline)) P3 operator+(const P3& a, const P3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
static inline __attribute__((always_inline)) P3 operator-(const P3& a, const P3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
static inline __attribute__((always_inline)) P3 operator*(const P3& a, const Pk& s) { return {a.x * s, a.y * s, a.z * s}; }
static inline __attribute__((always_inline)) P3 operator*(const P3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
static inline __attribute__((always_inline)) Pk dot(const P3& a, const P3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline __attribute__((always_inline)) P3 cross(const P3& a, const P3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
static inline __attribute__((always_inline)) P3 sel(const Mk& m, const P3& a, const P3& b) {
    return {sel(m, a.x, b.x), sel(m, a.y, b.y), sel(m, a.z, b.z)};
}

struct Q4 { Pk w, x, y, z; };
static inline __attribute__((always_inline)) Q4 sel(const Mk& m, const Q4& a, const Q4& b) {
    return {sel(m, a.w, b.w), sel(m, a.x, b.x), sel(m, a.y, b.y), sel(m, a.z, b.z)};
}
/// As Quatd::rotate: v + 2w (q x v) + 2 q x (q x v).
static inline __attribute__((always_inline)) P3 rotate(const Q4& q, const P3& v) {
    const P3 qv{q.x, q.y, q.z};
    const P3 t = cross(qv, v) * 2.0;
    return v + t * q.w + cross(qv, t);
}
/// As Quatd::operator*.
static inline __attribute__((always_inline)) Q4 qmul(const Q4& a, const Q4& o) {
    return {a.w * o.w - a.x * o.x - a.y * o.y - a.z * o.z,
            a.w * o.x + a.x * o.w + a.y * o.z - a.z * o.y,
            a.w * o.y - a.x * o.z + a.y * o.w + a.z * o.x,
            a.w * o.z + a.x * o.y - a.y * o.x + a.z * o.w};
}

/// Parallel transport of the segment frames `f` (solver.cpp, carryFrame): turned by the
/// shortest rotation taking the unit rest direction they predict, `u`, to the segment `b`;
/// kept where `on` is false or the segment is degenerate (|b| <= kDegenerateSegment).
static inline __attribute__((always_inline)) Q4 carry(const Q4& f, const P3& u, const P3& b, const Mk& on) {
    const Pk bl = vsqrt(dot(b, b));
    const Pk d = dot(u, b);
    const Mk ok = on & (bl > pk(kDegenerateSegment));
    const P3 x = cross(u, b);
    // Unnormalised shortest-arc rotation {|u||b| + u.b, u x b} (|u| = 1); its scale drops
    // out in the normalisation of the product.
    Q4 q{bl + d, x.x, x.y, x.z};
    const Mk anti = ok & (d < bl * -0.999999);
    if (any(anti)) {
        for (int l = 0; l < kPackLanes; ++l) {
            if (!lane(anti, l)) continue;
            const Vec3d ul(u.x.v[l / kW][l % kW], u.y.v[l / kW][l % kW], u.z.v[l / kW][l % kW]);
            const Quatd h = halfTurnAbout(ul);
            q.w.v[l / kW][l % kW] = h.w;
            q.x.v[l / kW][l % kW] = h.x;
            q.y.v[l / kW][l % kW] = h.y;
            q.z.v[l / kW][l % kW] = h.z;
        }
    }
    const Q4 p = qmul(q, f);
    const Pk inv = pk(1.0) / vsqrt(p.w * p.w + p.x * p.x + p.y * p.y + p.z * p.z);
    return sel(ok, Q4{p.w * inv, p.x * inv, p.y * inv, p.z * inv}, f);
}

/// Restores the lanes in `m` of all `n` points of P from B.
static void restoreLanes(Lane8* P, const Lane8* B, uint32_t n, const Mk& m) {
    for (uint32_t e = 3; e < 3 * n; ++e) st(P[e], sel(m, ld(B[e]), ld(P[e])));
}

/// Lanes that have point k; all of them in a full pack (kFull: every lane a strand of
/// `points` points with no zero-length rest segment).
template <bool kFull>
static inline __attribute__((always_inline)) Mk onPoint(const ShapePack& pack, uint32_t k) {
    return kFull ? mkAll() : hasPoint(pack.counts, k);
}
template <bool kFull>
static inline __attribute__((always_inline)) Pk keep(const Mk& m, const Pk& a, const Pk& b) {
    return kFull ? a : sel(m, a, b);
}
template <bool kFull>
static inline __attribute__((always_inline)) P3 keep(const Mk& m, const P3& a, const P3& b) {
    return kFull ? a : sel(m, a, b);
}

/// Mass-weighted length projection (solver.cpp, projectChain) of the pack's strands.
///
/// The Newton step solves, for the multipliers l_k of the segment constraints (p_k moves by
/// +d_k l_k, p_(k-1) by -d_k l_k, d_k the unit segment), the tridiagonal system
///   (w_(k-1) + w_k) l_k - (d_(k-1).d_k) l_(k-1) - (d_k.d_(k+1)) l_(k+1) = -C_k
/// (w_0 = 0 for the root, 1 elsewhere). Here it is solved in the scaled unknowns
/// mu_k = l_k / |e_k| (e_k the segment vector) with row k multiplied by |e_k|:
///   (w_(k-1) + w_k) |e_k|^2 mu_k - (e_(k-1).e_k) mu_(k-1) - (e_k.e_(k+1)) mu_(k+1) = -C_k |e_k|
/// and p_k moves by +e_k mu_k: the same step, with no directions to normalise (one division
/// per row instead of two). The Thomas pivots scale by |e_k|^2, and so does their bound.
/// One forward pass per Newton step computes the residuals and the elimination; one backward
/// pass substitutes back and moves the points.
template <bool kFull>
static void projectPack(const ShapePack& pack, const ShapeWork& w, int iterations) {
    const uint32_t n = pack.points;
    if (n < 2) return;
    Lane8* P = w.p;
    const Lane8* L = w.restLen;
    const Lane8* IL = w.invRestLen;
    Lane8* E = w.dir;  // segment vectors e_k of the step
    for (uint32_t e = 3; e < 3 * n; ++e) w.backup[e] = P[e];
    const P3 zero{pk(0.0), pk(0.0), pk(0.0)};
    Mk live = kFull ? mkAll() : hasPoint(pack.counts, 1);
    for (int it = 0; it < iterations; ++it) {
        Mk bad = mkNone(), pivotBad = mkNone();
        Pk worst = pk(0.0);
        P3 prevP = ld3(P);
        P3 prevE = zero;
        // Row r = k - 1, eliminated once its coupling to row k is known: its diagonal, its
        // coupling to row r - 1, its right-hand side and |e_r|^2.
        Pk rowA = pk(1.0), rowSub = pk(0.0), rowB = pk(0.0), rowL2 = pk(0.0);
        Pk prevCp = pk(0.0), prevDp = pk(0.0);  // Thomas coefficients of row r - 1
        auto eliminate = [&](uint32_t r, const Pk& sup) __attribute__((always_inline)) {
            const Pk m = rowA - rowSub * prevCp;
            pivotBad = pivotBad | (onPoint<kFull>(pack, r) & ~(m > rowL2 * 1e-12));
            const Pk im = pk(1.0) / m;
            prevCp = sup * im;
            prevDp = (rowB - rowSub * prevDp) * im;
            st(w.cp[r], prevCp);
            st(w.dp[r], prevDp);
        };
        for (uint32_t k = 1; k < n; ++k) {
            const Mk on = onPoint<kFull>(pack, k);
            const Pk Lk = ld(L[k]);
            const P3 pkk = ld3(P + 3 * k);
            const P3 e = keep<kFull>(on, pkk - prevP, zero);  // zero past a strand's end
            prevP = pkk;
            const Pk l2 = dot(e, e);
            const Pk l = vsqrt(l2);
            if (kFull) bad = bad | ~(l > Lk * 1e-9);
            else bad = bad | (on & ~((Lk > pk(0.0)) & (l > Lk * 1e-9)));
            const Pk c = l - Lk;  // 0 past a strand's end (e = 0, L = 0)
            worst = vmax(worst, vabs(c) * ld(IL[k]));
            st3(E + 3 * k, e);
            const Pk t = -dot(prevE, e);
            if (k >= 2) eliminate(k - 1, t);
            // Row k; past a strand's end a neutral row (1 mu = 0) keeps the pivots finite.
            rowA = keep<kFull>(on, l2 * (k == 1 ? 1.0 : 2.0), pk(1.0));
            rowSub = k == 1 ? pk(0.0) : t;
            rowB = -c * l;
            rowL2 = l2;
            prevE = e;
        }
        eliminate(n - 1, pk(0.0));
        const Mk bail = live & bad;
        if (any(bail)) restoreLanes(P, w.backup, n, bail);
        live = live & ~bad & ~(worst < pk(1e-13));
        if (!any(live)) return;
        const Mk pivotBail = live & pivotBad;
        if (any(pivotBail)) restoreLanes(P, w.backup, n, pivotBail);
        live = live & ~pivotBad;
        if (!any(live)) return;
        // Back substitution, tip to root, moving p_k by +e_k mu_k and p_(k-1) by -e_k mu_k.
        const bool allLive = kFull && !any(~live);
        Mk finite = mkAll();
        Pk next = pk(0.0);
        P3 cur = ld3(P + 3 * (n - 1));
        for (uint32_t k = n - 1; k >= 1; --k) {
            const Pk mu = k == n - 1 ? ld(w.dp[k]) : ld(w.dp[k]) - ld(w.cp[k]) * next;
            next = mu;
            const P3 d = ld3(E + 3 * k) * mu;
            const P3 prev = k > 1 ? ld3(P + 3 * (k - 1)) : zero;
            if (allLive) {
                st3(P + 3 * k, cur + d);
                if (k > 1) cur = prev - d;
                finite = finite & isFiniteLane(mu);
            } else {
                const Mk upd = live & onPoint<kFull>(pack, k);
                st3(P + 3 * k, sel(upd, cur + d, cur));
                if (k > 1) cur = sel(upd, prev - d, prev);
                finite = finite & (~upd | isFiniteLane(mu));
            }
        }
        const Mk finiteBail = live & ~finite;
        if (any(finiteBail)) restoreLanes(P, w.backup, n, finiteBail);
        live = live & finite;
    }
}

/// The local shape sweeps of the pack, each followed by the length projection.
template <bool kFull>
static void shapeSweeps(const ShapePack& pack, const ShapeWork& w, const ShapeStep& s) {
    const uint32_t n = pack.points;
    Lane8* P = w.p;
    const Lane8* RS = w.restSeg;
    const Lane8* IL = w.invRestLen;
    const Q4 root{pk(s.rootRotation.w), pk(s.rootRotation.x), pk(s.rootRotation.y),
                  pk(s.rootRotation.z)};
    for (int it = 0; it < s.sweeps; ++it) {
        // The damping pre-sweep (the bend constraint at the start of the substep, C0 =
        // (x_i - x_(i-1)) - want along the start-of-substep shape) runs interleaved with the
        // first sweep: its frames `g` are carried along x, independently of the sweep's `f`.
        const bool pre = it == 0 && s.damped;
        const bool keepLambda = it + 1 < s.sweeps;
        Q4 f = root, g = root;
        P3 pp = ld3(P);
        for (uint32_t i = 1; i < n; ++i) {
            const Mk on = kFull ? mkAll() : (ld(w.restLen[i]) > pk(0.0));
            const P3 rs = ld3(RS + 3 * i);
            const Pk il = ld(IL[i]);
            P3 target;
            if (pre) {
                const P3 wantX = rotate(g, rs);
                const P3 cur = ld3(w.cur + 3 * i);
                target = cur - wantX;
                st3(w.cur + 3 * i, target);
                g = carry(g, wantX * il, cur, on);
            } else if (s.gamma > 0) {
                target = ld3(w.cur + 3 * i);
            }
            const P3 want = rotate(f, rs);
            P3 pi = ld3(P + 3 * i);
            const P3 c = pi - pp - want;
            P3 rhs{-c.x, -c.y, -c.z};
            P3 lam{pk(0.0), pk(0.0), pk(0.0)};
            if (it > 0) {
                lam = ld3(w.lambda + 3 * i);
                rhs = rhs - lam * s.alphaTilde;
            }
            if (s.gamma > 0) rhs = rhs - (c - target) * s.gamma;
            const P3 dl = rhs * (i > 1 ? s.invDenominator2 : s.invDenominator1);
            pi = keep<kFull>(on, pi + dl, pi);
            if (i > 1) {
                pp = keep<kFull>(on, pp - dl, pp);
                st3(P + 3 * (i - 1), pp);
            }
            if (keepLambda) st3(w.lambda + 3 * i, keep<kFull>(on, lam + dl, lam));
            f = carry(f, want * il, pi - pp, on);
            pp = pi;
        }
        st3(P + 3 * (n - 1), pp);
        if (s.chainIterations > 0) projectPack<kFull>(pack, w, s.chainIterations);
    }
}

/// The shape stage for one pack: global pull already applied by the caller; local shape
/// sweeps with the length projection after each (or the projection alone without bending).
static void shapePack(const ShapePack& pack, const ShapeWork& w, const ShapeStep& s) {
    if (pack.points < 2) return;
    if (!s.bend) {
        if (s.chainIterations <= 0) return;
        if (pack.full) projectPack<true>(pack, w, s.chainIterations);
        else projectPack<false>(pack, w, s.chainIterations);
        return;
    }
    if (pack.full) shapeSweeps<true>(pack, w, s);
    else shapeSweeps<false>(pack, w, s);
}
