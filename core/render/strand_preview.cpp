// SPDX-License-Identifier: GPL-3.0-or-later
// Strand preview renderer: camera fit, z-buffered flat-shaded meshes, Wu hairlines
// (Wu 1991) depth-tested against the meshes, caption strip, contact sheets.
#include "core/render/strand_preview.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "core/base/error.h"
#include "core/render/bitmap_font.h"

namespace hairsr {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Smallest rotation taking +Y to unit vector u, applied to v (Rodrigues' formula).
Vec3d rotateFromY(const Vec3d& u, const Vec3d& v) {
    const Vec3d y{0, 1, 0};
    const Vec3d axis = cross(y, u);
    const double s = length(axis), c = dot(y, u);
    if (s < 1e-12) return c > 0 ? v : Vec3d{v.x, -v.y, -v.z};
    const Vec3d k = axis / s;
    return v * c + cross(k, v) * s + k * (dot(k, v) * (1 - c));
}

// The fitted camera: maps scene points to pixel coordinates and a depth key that grows with
// distance and is linear in screen space (view z for orthographic, -1/z for perspective), so
// that keys interpolate linearly across triangles and segments.
struct Projector {
    Vec3d right, up, fwd, origin;  // origin: box centre (ortho) or eye (perspective)
    bool perspective = false;
    double scale = 1;              // ortho: pixels per scene unit; perspective: focal, pixels
    double cx = 0, cy = 0;         // pixel position of the view axis
    double zNear = 0;              // perspective: points closer than this are clipped

    // Returns false when the point is behind the near plane.
    bool project(const Vec3d& p, double& sx, double& sy, double& z) const {
        const Vec3d d = p - origin;
        z = dot(d, fwd);
        if (!perspective) {
            sx = cx + scale * dot(d, right);
            sy = cy - scale * dot(d, up);
            return true;
        }
        if (z < zNear) return false;
        sx = cx + scale * dot(d, right) / z;
        sy = cy - scale * dot(d, up) / z;
        return true;
    }
    double key(double z) const { return perspective ? -1.0 / z : z; }
};

Projector fitCamera(const PreviewCamera& cam, const Box3d& box, int width, int drawHeight) {
    Vec3d fwd{0, 0, -1}, up{0, 1, 0};
    if (cam.view == PreviewCamera::View::Side) fwd = {-1, 0, 0};
    if (cam.view == PreviewCamera::View::Top) { fwd = {0, -1, 0}; up = {0, 0, -1}; }
    const Vec3d sceneUp = normalizedOr(cam.up, Vec3d{0, 1, 0});
    Projector p;
    p.fwd = rotateFromY(sceneUp, fwd);
    p.up = rotateFromY(sceneUp, up);
    p.right = cross(p.fwd, p.up);
    p.perspective = cam.perspective;

    const Vec3d c = box.center();
    const Vec3d size = box.size();
    // A box of zero size (one point, or nothing) is framed as a small box around its centre.
    double fallback = 1e-3 * std::max({std::abs(c.x), std::abs(c.y), std::abs(c.z)});
    if (!(fallback > 1e-6)) fallback = 1e-6;
    const double margin = cam.margin * std::min(width, drawHeight);
    const double availW = std::max(1.0, width - 2 * margin);
    const double availH = std::max(1.0, drawHeight - 2 * margin);

    if (!cam.perspective) {
        double rMin = 0, rMax = 0, uMin = 0, uMax = 0;
        for (int i = 0; i < 8; ++i) {
            const Vec3d q{(i & 1) ? box.max.x : box.min.x, (i & 2) ? box.max.y : box.min.y,
                          (i & 4) ? box.max.z : box.min.z};
            const double r = dot(q - c, p.right), u = dot(q - c, p.up);
            rMin = std::min(rMin, r); rMax = std::max(rMax, r);
            uMin = std::min(uMin, u); uMax = std::max(uMax, u);
        }
        const double ex = rMax - rMin, ey = uMax - uMin;
        double s = std::numeric_limits<double>::infinity();
        if (ex > 1e-12 * (1 + length(c))) s = std::min(s, availW / ex);
        if (ey > 1e-12 * (1 + length(c))) s = std::min(s, availH / ey);
        if (!std::isfinite(s)) s = std::min(availW, availH) / fallback;
        p.origin = c;
        p.scale = s;
        p.cx = 0.5 * width - s * 0.5 * (rMin + rMax);
        p.cy = 0.5 * drawHeight + s * 0.5 * (uMin + uMax);
        return p;
    }
    double r = 0.5 * length(size);
    if (!(r > 1e-12 * (1 + length(c)))) r = fallback;
    const double half = 0.5 * cam.fovDegrees * kPi / 180.0;
    const double dist = r / std::sin(half);
    p.origin = c - p.fwd * dist;
    p.zNear = 1e-3 * dist;
    // The bounding sphere fits the field of view; then the projected corners of the box are
    // fitted tighter (focal length and centre), which keeps the viewpoint.
    double xMin = 0, xMax = 0, yMin = 0, yMax = 0;
    for (int i = 0; i < 8; ++i) {
        const Vec3d q{(i & 1) ? box.max.x : box.min.x, (i & 2) ? box.max.y : box.min.y,
                      (i & 4) ? box.max.z : box.min.z};
        const Vec3d d = q - p.origin;
        const double z = std::max(dot(d, p.fwd), p.zNear);
        const double x = dot(d, p.right) / z, y = dot(d, p.up) / z;
        xMin = std::min(xMin, x); xMax = std::max(xMax, x);
        yMin = std::min(yMin, y); yMax = std::max(yMax, y);
    }
    double f = std::numeric_limits<double>::infinity();
    if (xMax - xMin > 1e-12) f = availW / (xMax - xMin);
    if (yMax - yMin > 1e-12) f = std::min(f, availH / (yMax - yMin));
    if (!std::isfinite(f)) f = 0.5 * std::min(availW, availH) / std::tan(half);
    p.scale = f;
    p.cx = 0.5 * width - f * 0.5 * (xMin + xMax);
    p.cy = 0.5 * drawHeight + f * 0.5 * (yMin + yMax);
    return p;
}

// Liang-Barsky: the parameter range [t0, t1] of segment a->b inside [xmin,xmax]x[ymin,ymax].
bool clipParams(double ax, double ay, double bx, double by, double xmin, double ymin, double xmax,
                double ymax, double& t0, double& t1) {
    t0 = 0; t1 = 1;
    const double dx = bx - ax, dy = by - ay;
    const double ps[4] = {-dx, dx, -dy, dy};
    const double qs[4] = {ax - xmin, xmax - ax, ay - ymin, ymax - ay};
    for (int i = 0; i < 4; ++i) {
        if (ps[i] == 0) {
            if (qs[i] < 0) return false;
            continue;
        }
        const double r = qs[i] / ps[i];
        if (ps[i] < 0) { if (r > t1) return false; t0 = std::max(t0, r); }
        else { if (r < t0) return false; t1 = std::min(t1, r); }
    }
    return t0 <= t1;
}

struct DepthRaster {
    Canvas& canvas;
    const std::vector<float>& zbuf;  // [drawHeight x width] depth keys of the meshes
    int width, drawHeight;
    double eps;                      // depth-test tolerance in key units

    void plot(int x, int y, double k, Rgb c, float a) {
        if (x < 0 || x >= width || y < 0 || y >= drawHeight || !(a > 0)) return;
        if (k > double(zbuf[size_t(y) * width + x]) + eps) return;
        canvas.blendUnchecked(x, y, c, a);
    }

    // Wu hairline from (x0, y0, k0) to (x1, y1, k1), pixel coordinates.
    void segment(double x0, double y0, double k0, double x1, double y1, double k1, Rgb c, float a) {
        double t0, t1;
        if (!clipParams(x0, y0, x1, y1, -2, -2, width + 2, drawHeight + 2, t0, t1)) return;
        const double dx0 = x1 - x0, dy0 = y1 - y0, dk0 = k1 - k0;
        double ax = x0 + t0 * dx0 - 0.5, ay = y0 + t0 * dy0 - 0.5, ak = k0 + t0 * dk0;
        double bx = x0 + t1 * dx0 - 0.5, by = y0 + t1 * dy0 - 0.5, bk = k0 + t1 * dk0;
        const bool steep = std::abs(by - ay) > std::abs(bx - ax);
        if (steep) { std::swap(ax, ay); std::swap(bx, by); }
        if (ax > bx) { std::swap(ax, bx); std::swap(ay, by); std::swap(ak, bk); }
        const double dx = bx - ax;
        const double grad = dx > 1e-12 ? (by - ay) / dx : 0.0;
        const double kgrad = dx > 1e-12 ? (bk - ak) / dx : 0.0;
        const int xs = int(std::floor(ax + 0.5)), xe = int(std::floor(bx + 0.5));
        if (xs == xe) {
            const double yc = 0.5 * (ay + by), kc = 0.5 * (ak + bk);
            const int yi = int(std::floor(yc));
            const double f = yc - yi, w = std::max(dx, 0.35);
            put(steep, xs, yi, kc, float((1 - f) * w) * a, c);
            put(steep, xs, yi + 1, kc, float(f * w) * a, c);
            return;
        }
        if (steep) run<true>(xs, xe, ax, ay, ak, bx, grad, kgrad, c, a);
        else run<false>(xs, xe, ax, ay, ak, bx, grad, kgrad, c, a);
    }

    void put(bool steep, int u, int v, double k, float a, Rgb c) {
        if (steep) plot(v, u, k, c, a);
        else plot(u, v, k, c, a);
    }

    // The Wu loop along the major axis u (x, or y when steep); v is the minor axis.
    template <bool kSteep>
    void run(int xs, int xe, double ax, double ay, double ak, double bx, double grad,
             double kgrad, Rgb c, float a) {
        const int uMax = kSteep ? drawHeight : width, vMax = kSteep ? width : drawHeight;
        const int u0 = std::max(xs, 0), u1 = std::min(xe, uMax - 1);
        for (int u = u0; u <= u1; ++u) {
            float w = 1.f;
            if (u == xs) w = std::clamp(float(0.5 + (xs - ax)), 0.f, 1.f);
            else if (u == xe) w = std::clamp(float(0.5 - (xe - bx)), 0.f, 1.f);
            const double v = ay + grad * (u - ax);
            const double k = ak + kgrad * (u - ax);
            const int vi = int(std::floor(v));
            const float f = float(v - vi);
            for (int j = 0; j < 2; ++j) {
                const int vv = vi + j;
                if (vv < 0 || vv >= vMax) continue;
                const float wa = (j == 0 ? 1.f - f : f) * w * a;
                if (!(wa > 0.002f)) continue;
                const int x = kSteep ? vv : u, y = kSteep ? u : vv;
                if (k > double(zbuf[size_t(y) * width + x]) + eps) continue;
                canvas.blendUnchecked(x, y, c, wa);
            }
        }
    }
};

Rgb scaleRgb(Rgb c, double s) {
    auto m = [s](uint8_t v) { return uint8_t(std::clamp(v * s, 0.0, 255.0) + 0.5); };
    return {m(c.r), m(c.g), m(c.b)};
}

void rasterMesh(const TriMesh& mesh, const Projector& proj, Image8& image, std::vector<float>& zbuf,
                int width, int drawHeight, Rgb colour) {
    const Vec3d light = normalizedOr(proj.fwd * -1.0 + proj.up * 0.6 - proj.right * 0.4, proj.fwd);
    std::vector<Vec3d> screen(mesh.vertices.size());
    std::vector<uint8_t> ok(mesh.vertices.size());
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
        double sx = 0, sy = 0, z = 0;
        ok[v] = proj.project(Vec3d(mesh.vertices[v]), sx, sy, z);
        screen[v] = {sx, sy, ok[v] ? proj.key(z) : 0.0};
    }
    for (const auto& t : mesh.triangles) {
        if (!ok[t[0]] || !ok[t[1]] || !ok[t[2]]) continue;  // crosses the near plane: skipped
        const Vec3d& a = screen[t[0]];
        const Vec3d& b = screen[t[1]];
        const Vec3d& c = screen[t[2]];
        const double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        if (!(std::abs(area) > 1e-12)) continue;
        const Vec3d n = normalizedOr(cross(Vec3d(mesh.vertices[t[1]]) - Vec3d(mesh.vertices[t[0]]),
                                           Vec3d(mesh.vertices[t[2]]) - Vec3d(mesh.vertices[t[0]])),
                                     proj.fwd);
        const Rgb shaded = scaleRgb(colour, 0.3 + 0.7 * std::abs(dot(n, light)));
        const int x0 = std::max(0, int(std::floor(std::min({a.x, b.x, c.x}))));
        const int x1 = std::min(width - 1, int(std::ceil(std::max({a.x, b.x, c.x}))));
        const int y0 = std::max(0, int(std::floor(std::min({a.y, b.y, c.y}))));
        const int y1 = std::min(drawHeight - 1, int(std::ceil(std::max({a.y, b.y, c.y}))));
        const double inv = 1.0 / area;
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const double px = x + 0.5, py = y + 0.5;
                // Barycentric weights from edge functions; the sign of `area` makes both
                // windings work (the head is drawn two-sided).
                const double wa = ((b.x - px) * (c.y - py) - (b.y - py) * (c.x - px)) * inv;
                const double wb = ((c.x - px) * (a.y - py) - (c.y - py) * (a.x - px)) * inv;
                const double wc = 1.0 - wa - wb;
                // A small tolerance: centres on a shared edge belong to both triangles.
                if (wa < -1e-9 || wb < -1e-9 || wc < -1e-9) continue;
                const double k = wa * a.z + wb * b.z + wc * c.z;
                float& zb = zbuf[size_t(y) * width + x];
                if (!(k < zb)) continue;
                zb = float(k);
                uint8_t* p = image.at(x, y);
                p[0] = shaded.r; p[1] = shaded.g; p[2] = shaded.b;
            }
    }
}

}  // namespace

void StrandPreviewOptions::validate() const {
    auto fail = [](const std::string& m) { throw ValueError("strand preview options: " + m); };
    if (width < 1 || width > 16384) fail("width " + std::to_string(width) + " px is outside [1, 16384]");
    if (height < 1 || height > 16384) fail("height " + std::to_string(height) + " px is outside [1, 16384]");
    if (textScale < 1 || textScale > 16) fail("textScale " + std::to_string(textScale) + " is outside [1, 16]");
    if (!(camera.fovDegrees > 0 && camera.fovDegrees < 170))
        fail("camera.fovDegrees " + std::to_string(camera.fovDegrees) + " deg is outside (0, 170)");
    if (!(camera.margin >= 0 && camera.margin <= 0.45))
        fail("camera.margin " + std::to_string(camera.margin) + " is outside [0, 0.45] (fraction)");
    if (!isFinite(camera.up) || !(length(camera.up) > 1e-12)) fail("camera.up must be finite and non-zero");
    if (!(opacity > 0 && opacity <= 1)) fail("opacity " + std::to_string(opacity) + " is outside (0, 1]");
    if (!(depthShade >= 0 && depthShade <= 1)) fail("depthShade " + std::to_string(depthShade) + " is outside [0, 1]");
    if (!fitBounds.empty() && !(isFinite(fitBounds.min) && isFinite(fitBounds.max)))
        fail("fitBounds is not finite");
    if (!caption.empty() && height <= kGlyphHeight * textScale + 2 * (2 * textScale + 2))
        fail("height " + std::to_string(height) + " px leaves no room above a caption at textScale " +
             std::to_string(textScale));
}

Box3d previewBounds(const StrandSet& strands, const std::vector<const TriMesh*>& meshes) {
    Box3d b;
    for (const Vec3f& p : strands.positions)
        if (isFinite(p)) b.extend(Vec3d(p));
    for (const TriMesh* m : meshes)
        if (m)
            for (const Vec3f& v : m->vertices)
                if (isFinite(v)) b.extend(Vec3d(v));
    return b;
}

Image8 renderStrands(const StrandSet& strands, const std::vector<const TriMesh*>& meshes,
                     const StrandPreviewOptions& o) {
    o.validate();
    strands.validate("strand preview");
    for (size_t i = 0; i < meshes.size(); ++i)
        if (meshes[i])
            meshes[i]->validate("strand preview: mesh " + std::to_string(i) +
                                (meshes[i]->name.empty() ? "" : " '" + meshes[i]->name + "'"));

    const int W = o.width;
    const int pad = 2 * o.textScale + 2;
    const int captionH = o.caption.empty() ? 0 : kGlyphHeight * o.textScale + 2 * pad;
    const int H = o.height - captionH;  // drawable height above the caption strip

    Image8 image(W, o.height, 3);
    Canvas canvas(image);
    canvas.fill(o.background);

    const Box3d box = o.fitBounds.empty() ? previewBounds(strands, meshes) : o.fitBounds;
    if (!box.empty()) {
        const Projector proj = fitCamera(o.camera, box, W, H);
        // Depth range of the fitted box, for depth shading and the test tolerance.
        double zMin = std::numeric_limits<double>::infinity(), zMax = -zMin;
        for (int i = 0; i < 8; ++i) {
            const Vec3d q{(i & 1) ? box.max.x : box.min.x, (i & 2) ? box.max.y : box.min.y,
                          (i & 4) ? box.max.z : box.min.z};
            const double z = dot(q - proj.origin, proj.fwd);
            zMin = std::min(zMin, z); zMax = std::max(zMax, z);
        }
        const double zSpan = std::max(zMax - zMin, 1e-12);
        double eps = 1e-3 * std::max(zSpan, length(box.size()));
        if (proj.perspective) {
            const double zRef = std::max(zMin, proj.zNear);
            eps = eps / (zRef * zRef);
        }

        std::vector<float> zbuf(size_t(W) * H, std::numeric_limits<float>::infinity());
        for (const TriMesh* m : meshes)
            if (m) rasterMesh(*m, proj, image, zbuf, W, H, o.meshColour);

        const size_t n = strands.strandCount();
        size_t stride = 1;
        if (o.maxStrands > 0 && n > o.maxStrands) stride = (n + o.maxStrands - 1) / o.maxStrands;
        std::vector<uint32_t> order;
        std::vector<double> sortZ;
        order.reserve(n / stride + 1);
        sortZ.resize(n, 0.0);
        for (size_t s = 0; s < n; s += stride) {
            if (strands.pointsOf(s) == 0) continue;
            const Vec3f& mid = strands.positions[strands.first(s) + strands.pointsOf(s) / 2];
            sortZ[s] = dot(Vec3d(mid) - proj.origin, proj.fwd);
            order.push_back(uint32_t(s));
        }
        // Far to near; ties by index keep the order (and the bytes) deterministic.
        std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
            return sortZ[a] != sortZ[b] ? sortZ[a] > sortZ[b] : a < b;
        });

        DepthRaster raster{canvas, zbuf, W, H, eps};
        std::vector<double> sx, sy, sz;
        std::vector<uint8_t> vis;
        for (uint32_t s : order) {
            const uint32_t first = strands.first(s), count = strands.pointsOf(s);
            sx.resize(count); sy.resize(count); sz.resize(count); vis.resize(count);
            for (uint32_t i = 0; i < count; ++i)
                vis[i] = proj.project(Vec3d(strands.positions[first + i]), sx[i], sy[i], sz[i]);
            Rgb base = o.tipColour;
            if (o.coloring == StrandColoring::PerGuide) {
                const int64_t id = (!strands.guideIds.empty() && strands.guideIds[s] >= 0)
                                       ? int64_t(strands.guideIds[s]) : int64_t(s);
                base = hsvToRgb(0.1 + double(id) * 0.6180339887498949, 0.6, 0.95);
            }
            auto colourAt = [&](double t, double z) {
                Rgb c = o.coloring == StrandColoring::RootToTip ? mixRgb(o.rootColour, o.tipColour, float(t)) : base;
                const double d = std::clamp((z - zMin) / zSpan, 0.0, 1.0);
                return o.depthShade > 0 ? scaleRgb(c, 1.0 - o.depthShade * d) : c;
            };
            if (count == 1) {
                if (vis[0])
                    raster.segment(sx[0], sy[0], proj.key(sz[0]), sx[0], sy[0], proj.key(sz[0]),
                                   colourAt(0, sz[0]), o.opacity);
                continue;
            }
            for (uint32_t i = 0; i + 1 < count; ++i) {
                // Segments crossing the perspective near plane are dropped (rare: only when
                // fitBounds leaves strands behind the camera).
                if (!vis[i] || !vis[i + 1]) continue;
                const double t = (i + 0.5) / double(count - 1);
                raster.segment(sx[i], sy[i], proj.key(sz[i]), sx[i + 1], sy[i + 1],
                               proj.key(sz[i + 1]), colourAt(t, 0.5 * (sz[i] + sz[i + 1])),
                               o.opacity);
            }
        }
    }
    if (!o.caption.empty()) drawText(canvas, pad, H + pad, o.caption, o.captionColour, o.textScale);
    return image;
}

Image8 contactSheet(const std::vector<Image8>& panels, int columns, int gap, Rgb gapColour) {
    if (panels.empty()) throw ValueError("contact sheet: no panels");
    if (columns < 1) throw ValueError("contact sheet: columns " + std::to_string(columns) + " < 1");
    if (gap < 0) throw ValueError("contact sheet: gap " + std::to_string(gap) + " px < 0");
    const Image8& p0 = panels.front();
    if (p0.width < 1 || p0.height < 1)
        throw ValueError("contact sheet: panel 0 is empty (" + std::to_string(p0.width) + "x" +
                         std::to_string(p0.height) + " px)");
    if (p0.channels != 3 && p0.channels != 4)
        throw ValueError("contact sheet: panel 0 has " + std::to_string(p0.channels) +
                         " channels, expected 3 or 4");
    for (size_t i = 0; i < panels.size(); ++i) {
        const Image8& p = panels[i];
        if (p.width != p0.width || p.height != p0.height || p.channels != p0.channels)
            throw ValueError("contact sheet: panel " + std::to_string(i) + " is " +
                             std::to_string(p.width) + "x" + std::to_string(p.height) + "x" +
                             std::to_string(p.channels) + ", panel 0 is " + std::to_string(p0.width) +
                             "x" + std::to_string(p0.height) + "x" + std::to_string(p0.channels));
        if (p.pixels.size() != size_t(p.width) * p.height * p.channels)
            throw ValueError("contact sheet: panel " + std::to_string(i) + " pixel array has the wrong size");
    }
    const int n = int(panels.size());
    columns = std::min(columns, n);
    const int rows = (n + columns - 1) / columns;
    const int64_t w = int64_t(columns) * p0.width + int64_t(columns - 1) * gap;
    const int64_t h = int64_t(rows) * p0.height + int64_t(rows - 1) * gap;
    if (w > 65536 || h > 65536)
        throw ValueError("contact sheet: " + std::to_string(w) + "x" + std::to_string(h) +
                         " px is larger than 65536 px on a side");
    Image8 sheet(int(w), int(h), p0.channels, 0);
    Canvas canvas(sheet);
    canvas.fill(gapColour);
    const size_t rowBytes = size_t(p0.width) * p0.channels;
    for (int i = 0; i < n; ++i) {
        const int ox = (i % columns) * (p0.width + gap), oy = (i / columns) * (p0.height + gap);
        for (int y = 0; y < p0.height; ++y)
            std::copy_n(panels[i].at(0, y), rowBytes, sheet.at(ox, oy + y));
    }
    return sheet;
}

}  // namespace hairsr
