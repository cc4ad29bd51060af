// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/upres/upres.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/base/error.h"
#include "core/base/progress.h"
#include "core/upres/post_process.h"

namespace hairsr {

namespace {
template <typename Fn>
void forStrands(size_t n, Fn&& fn) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 64), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t s = r.begin(); s != r.end(); ++s) fn(s);
    });
}
}  // namespace

std::vector<Method> upresMethods() {
    return {Method::Interp, Method::InterpFtl, Method::Follow, Method::Paper,
            Method::PaperTri, Method::Delaunay, Method::Field};
}

void UpresOptions::validate() const {
    lr.validate("upres: lr grid");
    hr.validate("upres: hr grid");
    if (interpNeighbours < 1 || interpNeighbours > 4)
        throw ValueError("upres: interpNeighbours must be 1..4, got " + std::to_string(interpNeighbours));
    if (!(idwPower > 0 && idwPower <= 8))
        throw ValueError("upres: idwPower must be in (0, 8], got " + std::to_string(idwPower));
    if (fieldMode != GiMode::Deformation && fieldMode != GiMode::Rotation)
        throw ValueError("upres: the field mode must be displacement or rotation, not paper");
}

Upres::Upres(const Scalp& scalp, const StrandSet& guidesRest, const StrandSet& denseRest,
             const UpresOptions& options, Progress* progress)
    : mOptions(options) {
    options.validate();
    if (scalp.empty()) throw ValueError("upres: the scalp is empty");
    mGuides = BoundStrands::make(scalp, guidesRest, "upres guides");
    checkCancelled(progress);
    mDense = BoundStrands::make(scalp, denseRest, "upres dense strands");
    if (mGuides.samples != mDense.samples)
        throw ValueError("upres: guides have " + std::to_string(mGuides.samples) + " samples per strand, dense "
                         "strands " + std::to_string(mDense.samples) + "; resample both to the same count");
    const size_t G = mGuides.count(), N = mDense.count();
    const uint32_t P = mDense.samples;
    mDenseTemplate = denseRest;
    mDenseTemplate.positions.clear();
    mDenseTemplate.roots = mDense.roots;
    mDenseTemplate.rootUVs = mDense.uvs;
    mDenseTemplate.restLengths = mDense.restLengths;
    mDenseOffsets = uniformOffsets(N, P);

    mTriangulation = GuideTriangulation(mGuides.uvs);
    mLrSampler = TexelSampler(options.lr, chartMask(scalp, options.lr));
    mHrSampler = TexelSampler(options.hr, chartMask(scalp, options.hr));
    mLrGuideStencils = guideStencilsForGrid(mTriangulation, options.lr, mLrSampler.mask());
    checkCancelled(progress);
    mPaperBounds = options.paperBounds.empty() ? simulationBounds(mGuides) : PaperBounds::fromBox(options.paperBounds);

    mDenseHrStencils.resize(N);
    mDenseLrStencils.resize(N);
    mDenseGuideStencils.resize(N);
    mDenseInterp.resize(N);
    mFollowGuide.assign(N, -1);
    mSnapGuide.assign(N, -1);
    const int K = std::min<int>(options.interpNeighbours, int(G));
    // Scale for "coincident" roots.
    Box3d box;
    for (size_t g = 0; g < G; ++g) box.extend(Vec3d(mGuides.strand(g)[0]));
    const double tiny = 1e-9 * std::max(1.0, length(box.size()));
    forStrands(N, [&](size_t s) {
        const Vec2f uv = mDense.uvs[s];
        mDenseHrStencils[s] = mHrSampler.stencil(uv);
        mDenseLrStencils[s] = mLrSampler.stencil(uv);
        mDenseGuideStencils[s] = mTriangulation.stencil(uv);
        // k nearest guides by rest root distance (brute force: build-once).
        const Vec3d root(mDense.strand(s)[0]);
        int32_t idx[4] = {-1, -1, -1, -1};
        double dist[4] = {1e300, 1e300, 1e300, 1e300};
        for (size_t g = 0; g < G; ++g) {
            double d = lengthSquared(Vec3d(mGuides.strand(g)[0]) - root);
            if (d >= dist[K - 1]) continue;
            int k = K - 1;
            while (k > 0 && dist[k - 1] > d) { dist[k] = dist[k - 1]; idx[k] = idx[k - 1]; --k; }
            dist[k] = d;
            idx[k] = int32_t(g);
        }
        Stencil st;
        if (std::sqrt(dist[0]) <= tiny) {
            st.add(idx[0], 1.0f);
        } else {
            double w[4], total = 0;
            for (int k = 0; k < K; ++k) { w[k] = 1.0 / std::pow(std::sqrt(dist[k]), options.idwPower); total += w[k]; }
            for (int k = 0; k < K; ++k) st.add(idx[k], float(w[k] / total));
        }
        mDenseInterp[s] = st;
        int32_t driving = idx[0];
        if (s < denseRest.guideIds.size() && denseRest.guideIds[s] >= 0 && size_t(denseRest.guideIds[s]) < G)
            driving = denseRest.guideIds[s];
        mFollowGuide[s] = driving;
        if (options.snapGuides && s < denseRest.isGuide.size() && denseRest.isGuide[s] &&
            s < denseRest.guideIds.size() && denseRest.guideIds[s] >= 0 && size_t(denseRest.guideIds[s]) < G)
            mSnapGuide[s] = denseRest.guideIds[s];
    });
}

void Upres::checkGuides(const std::vector<Vec3f>& guidePositions) const {
    checkFramePositions(guidePositions, mGuides.count(), mGuides.samples, "upres guide positions");
}

void Upres::snap(std::vector<Vec3f>& out, const std::vector<Vec3f>& guidePositions) const {
    const uint32_t P = mDense.samples;
    for (size_t s = 0; s < mSnapGuide.size(); ++s)
        if (mSnapGuide[s] >= 0)
            std::copy(guidePositions.begin() + size_t(mSnapGuide[s]) * P,
                      guidePositions.begin() + size_t(mSnapGuide[s] + 1) * P, out.begin() + s * P);
}

GeometryImage Upres::lrDeformation(const std::vector<Vec3f>& guidePositions, const RigidTransform& head) const {
    checkGuides(guidePositions);
    std::vector<float> d = encodeField(mOptions.fieldMode, mGuides, guidePositions, head);
    return fillImage(mOptions.lr, mLrSampler.mask(), mOptions.fieldMode, mGuides.samples, mLrGuideStencils, d,
                     mGuides.count());
}

GeometryImage Upres::lrPaper(const std::vector<Vec3f>& guidePositions) const {
    checkGuides(guidePositions);
    // Eq. 1 is affine and the weights sum to 1: encoding the blended LR strands equals
    // blending the encoded guides.
    std::vector<float> c = encodePaper(mPaperBounds, guidePositions);
    return fillImage(mOptions.lr, mLrSampler.mask(), GiMode::Paper, mGuides.samples, mLrGuideStencils, c,
                     mGuides.count());
}

GeometryImage Upres::upsample(const GeometryImage& lr) const {
    if (!(lr.grid() == mOptions.lr))
        throw ValueError("upres: the LR image is " + std::to_string(lr.width) + "x" + std::to_string(lr.height) +
                         ", the LR grid " + std::to_string(mOptions.lr.width) + "x" + std::to_string(mOptions.lr.height));
    return upsampleBilinear(lr, mOptions.hr, mHrSampler.mask());
}

std::vector<Vec3f> Upres::fromField(const GeometryImage& hrField, const std::vector<Vec3f>& guidePositions,
                                    const RigidTransform& head) const {
    checkGuides(guidePositions);
    if (hrField.mode != mOptions.fieldMode)
        throw ValueError(std::string("upres: the HR field is in ") + giModeName(hrField.mode) + " mode, this groom's field is " +
                         giModeName(mOptions.fieldMode));
    if (!(hrField.grid() == mOptions.hr))
        throw ValueError("upres: the HR field is " + std::to_string(hrField.width) + "x" +
                         std::to_string(hrField.height) + ", the HR grid " + std::to_string(mOptions.hr.width) +
                         "x" + std::to_string(mOptions.hr.height));
    std::vector<Vec3f> out = reconstructField(hrField, mDenseHrStencils, mDense, head);
    snap(out, guidePositions);
    return out;
}

std::vector<Vec3f> Upres::fromPaper(const GeometryImage& lrImg, const GeometryImage& hrImg,
                                    const std::vector<Vec3f>& guidePositions, bool triangles) const {
    checkGuides(guidePositions);
    if (lrImg.mode != GiMode::Paper || hrImg.mode != GiMode::Paper || !(lrImg.grid() == mOptions.lr) ||
        !(hrImg.grid() == mOptions.hr) || lrImg.samples != mDense.samples || hrImg.samples < 1)
        throw ValueError("upres: paper reconstruction needs paper-mode LR and HR images on the LR/HR grids "
                         "with the strands' sample count");
    const uint32_t P = mDense.samples;
    const size_t N = mDense.count();
    std::vector<Vec3f> out(N * P);
    // Decoded LR strands (only the texels some dense strand uses are needed; all are cheap).
    std::vector<Vec3f> lrStrands, lrColours;
    if (!triangles) {
        lrStrands.resize(lrImg.texels() * P);
        lrColours.resize(lrImg.texels());
        std::vector<float> v(size_t(lrImg.channels));
        for (size_t t = 0; t < lrImg.texels(); ++t) {
            if (!lrImg.mask[t]) continue;
            lrImg.read(t, v.data());
            for (uint32_t j = 0; j < P; ++j)
                lrStrands[t * P + j] = mPaperBounds.decode({v[3 * j], v[3 * j + 1], v[3 * j + 2]});
            lrColours[t] = {v[0], v[1], v[2]};
        }
    }
    std::vector<Vec3f> guideColours(mGuides.count());
    for (size_t g = 0; g < guideColours.size(); ++g) guideColours[g] = mPaperBounds.encode(guidePositions[g * P]);
    forStrands(N, [&](size_t s) {
        // Predicted colour of the new root: HR image at its UV (root channels).
        const Stencil& hs = mDenseHrStencils[s];
        Vec3d cd(0, 0, 0);
        for (int k = 0; k < hs.count; ++k)
            cd += Vec3d(hrImg.at(0, size_t(hs.index[k])), hrImg.at(1, size_t(hs.index[k])),
                        hrImg.at(2, size_t(hs.index[k]))) * double(hs.weight[k]);
        const Vec3f c(cd);
        const Vec3f* nb[4];
        Vec3f cols[4];
        const Stencil& st = triangles ? mDenseGuideStencils[s] : mDenseLrStencils[s];
        for (int k = 0; k < st.count; ++k) {
            const size_t i = size_t(st.index[k]);
            nb[k] = triangles ? guidePositions.data() + i * P : lrStrands.data() + i * P;
            cols[k] = triangles ? guideColours[i] : lrColours[i];
        }
        float w[4];
        paperWeights(cols, st.count, c, w);
        paperBlend(nb, w, st.count, P, &out[s * P]);
    });
    snap(out, guidePositions);
    return out;
}

std::vector<Vec3f> Upres::apply(Method method, const std::vector<Vec3f>& guidePositions,
                                const RigidTransform& head) const {
    checkGuides(guidePositions);
    const uint32_t P = mDense.samples;
    const size_t N = mDense.count();
    // Only the methods that write here allocate (field and paper build their own output).
    std::vector<Vec3f> out;
    if (method == Method::Interp || method == Method::InterpFtl || method == Method::Follow ||
        method == Method::Delaunay)
        out.resize(N * P);
    switch (method) {
        case Method::Interp:
        case Method::InterpFtl:
            forStrands(N, [&](size_t s) {
                const Stencil& st = mDenseInterp[s];
                const Vec3f* rest = mDense.strand(s);
                for (uint32_t j = 0; j < P; ++j) {
                    Vec3d x(rest[j]);
                    for (int k = 0; k < st.count; ++k) {
                        size_t i = size_t(st.index[k]) * P + j;
                        x += (Vec3d(guidePositions[i]) - Vec3d(mGuides.rest[i])) * double(st.weight[k]);
                    }
                    out[s * P + j] = Vec3f(x);
                }
            });
            snap(out, guidePositions);
            if (method == Method::InterpFtl) lengthProjection(out, mDenseOffsets, mDense.restLengths);
            return out;
        case Method::Follow:
            forStrands(N, [&](size_t s) {
                const size_t g = size_t(mFollowGuide[s]);
                const Vec3d offset = Vec3d(mDense.strand(s)[0]) - Vec3d(mGuides.strand(g)[0]);
                for (uint32_t j = 0; j < P; ++j) out[s * P + j] = Vec3f(Vec3d(guidePositions[g * P + j]) + offset);
            });
            snap(out, guidePositions);
            return out;
        case Method::Paper:
        case Method::PaperTri: {
            GeometryImage lr = lrPaper(guidePositions);
            return fromPaper(lr, upsample(lr), guidePositions, method == Method::PaperTri);
        }
        case Method::Delaunay: {
            std::vector<float> d = encodeDeformation(mGuides, guidePositions, head);
            forStrands(N, [&](size_t s) {
                const Stencil& st = mDenseGuideStencils[s];
                float blended[3 * 256];
                std::vector<float> big;
                float* b = blended;
                if (P > 256) { big.resize(3 * P); b = big.data(); }
                for (uint32_t c = 0; c < 3 * P; ++c) {
                    double acc = 0;
                    for (int k = 0; k < st.count; ++k) acc += double(st.weight[k]) * d[size_t(st.index[k]) * 3 * P + c];
                    b[c] = float(acc);
                }
                decodeStrandDeformation(mDense.strand(s), mDense.frames[s], P, b, head, &out[s * P]);
            });
            snap(out, guidePositions);
            return out;
        }
        case Method::Field:
            return fromField(upsample(lrDeformation(guidePositions, head)), guidePositions, head);
        case Method::Sim:
        case Method::Sr:
            break;
    }
    throw ValueError(std::string("upres: method ") + methodName(method) +
                     " is not made from guides by Upres::apply (sim simulates, sr needs the network)");
}

StrandSet Upres::makeStrands(std::vector<Vec3f> positions) const {
    if (positions.size() != mDense.count() * mDense.samples)
        throw ValueError("upres: " + std::to_string(positions.size()) + " positions for " +
                         std::to_string(mDense.count()) + " strands x " + std::to_string(mDense.samples) + " samples");
    StrandSet s = mDenseTemplate;
    s.positions = std::move(positions);
    return s;
}

}  // namespace hairsr
