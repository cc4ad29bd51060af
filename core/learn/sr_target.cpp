// SPDX-License-Identifier: GPL-3.0-or-later
// The least-squares HR training target (see sr_target.h); Eigen's sparse Cholesky.
#include "core/learn/sr_target.h"

#include <cmath>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include "core/base/error.h"
#include "core/gi/guide_field.h"

namespace hairsr {

struct SrTargetBuilder::Impl {
    const Upres* up = nullptr;
    size_t T = 0;
    std::vector<int> unknown;          // [texels] index among the masked texels, -1 outside
    std::vector<int> texelOf;          // [M]
    std::vector<Stencil> stencils;     // [dense]
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
};

SrTargetBuilder::SrTargetBuilder(const Upres& up, double smoothness) : mImpl(std::make_unique<Impl>()) {
    if (!(smoothness > 0) || !std::isfinite(smoothness))
        throw ValueError("SR target: smoothness = " + std::to_string(smoothness) + " must be > 0");
    Impl& m = *mImpl;
    m.up = &up;
    const GridSpec hr = up.options().hr;
    const std::vector<uint8_t>& mask = up.hrMask();
    m.T = hr.texels();
    m.unknown.assign(m.T, -1);
    for (size_t t = 0; t < m.T; ++t)
        if (mask[t]) {
            m.unknown[t] = int(m.texelOf.size());
            m.texelOf.push_back(int(t));
        }
    const int M = int(m.texelOf.size());
    TexelSampler sampler(hr, mask);
    const BoundStrands& D = up.dense();
    m.stencils.resize(D.count());
    std::vector<Eigen::Triplet<double>> trip;
    for (size_t s = 0; s < D.count(); ++s) {
        const Stencil st = sampler.stencil(D.uvs[s]);
        m.stencils[s] = st;
        for (int a = 0; a < st.count; ++a)
            for (int b = 0; b < st.count; ++b)
                trip.emplace_back(m.unknown[size_t(st.index[a])], m.unknown[size_t(st.index[b])],
                                  double(st.weight[a]) * double(st.weight[b]));
    }
    double diag = 0;
    {
        std::vector<double> d(size_t(M), 0.0);
        for (auto& t : trip)
            if (t.row() == t.col()) d[size_t(t.row())] += t.value();
        for (double v : d) diag += v;
        diag = M > 0 ? diag / M : 1.0;
        if (!(diag > 0)) diag = 1.0;
    }
    const double lambda = smoothness * diag;
    for (int i = 0; i < M; ++i) {
        const int t = m.texelOf[size_t(i)];
        const int x = t % hr.width, y = t / hr.width;
        const int nb[2][2] = {{x + 1, y}, {x, y + 1}};
        for (auto& q : nb) {
            if (q[0] >= hr.width || q[1] >= hr.height) continue;
            const int j = m.unknown[size_t(q[1] * hr.width + q[0])];
            if (j < 0) continue;
            trip.emplace_back(i, i, lambda);
            trip.emplace_back(j, j, lambda);
            trip.emplace_back(i, j, -lambda);
            trip.emplace_back(j, i, -lambda);
        }
        trip.emplace_back(i, i, 1e-9 * diag);  // isolated texels stay non-singular
    }
    Eigen::SparseMatrix<double> A(M, M);
    A.setFromTriplets(trip.begin(), trip.end());
    m.solver.compute(A);
    if (m.solver.info() != Eigen::Success) throw ValueError("SR target: the least-squares system could not be factorised");
}

SrTargetBuilder::~SrTargetBuilder() = default;
SrTargetBuilder::SrTargetBuilder(SrTargetBuilder&&) noexcept = default;

std::vector<float> SrTargetBuilder::target(const std::vector<Vec3f>& densePositions, const RigidTransform& head) const {
    const Impl& m = *mImpl;
    const BoundStrands& D = m.up->dense();
    checkFramePositions(densePositions, D.count(), D.samples, "SR target dense positions");
    return targetFromData(encodeField(m.up->options().fieldMode, D, densePositions, head));
}

std::vector<float> SrTargetBuilder::targetFromData(const std::vector<float>& d) const {
    const Impl& m = *mImpl;
    const BoundStrands& D = m.up->dense();
    const int C = int(3 * D.samples), M = int(m.texelOf.size());
    if (d.size() != D.count() * size_t(C))
        throw ValueError("SR target: " + std::to_string(d.size()) + " values for " + std::to_string(D.count()) +
                         " strands x " + std::to_string(C) + " channels");
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(M, C);
    for (size_t s = 0; s < D.count(); ++s) {
        const Stencil& st = m.stencils[s];
        for (int a = 0; a < st.count; ++a) {
            const int i = m.unknown[size_t(st.index[a])];
            const double w = st.weight[a];
            for (int c = 0; c < C; ++c) B(i, c) += w * d[s * size_t(C) + size_t(c)];
        }
    }
    const Eigen::MatrixXd X = m.solver.solve(B);
    std::vector<float> out(size_t(C) * m.T, 0.0f);
    for (int i = 0; i < M; ++i)
        for (int c = 0; c < C; ++c) out[size_t(c) * m.T + size_t(m.texelOf[size_t(i)])] = float(X(i, c));
    return out;
}

}  // namespace hairsr
