// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/scene/scene.h"

namespace hairsr {

Vec3d upVector(UpAxis axis) {
    switch (axis) {
    case UpAxis::PosX: return {1, 0, 0};
    case UpAxis::NegX: return {-1, 0, 0};
    case UpAxis::PosY: return {0, 1, 0};
    case UpAxis::NegY: return {0, -1, 0};
    case UpAxis::PosZ: return {0, 0, 1};
    case UpAxis::NegZ: return {0, 0, -1};
    }
    return {0, 1, 0};
}

Vec3d defaultGravity(UpAxis axis) {
    const Vec3d u = upVector(axis);
    auto g = [](double c) { return c == 0 ? 0.0 : -9.81 * c; };
    return {g(u.x), g(u.y), g(u.z)};
}

RigidTransform SceneDesc::colliderTransform(const ColliderDesc& c, double frame) const {
    switch (c.attach) {
    case ColliderAttach::Static: return RigidTransform::identity();
    case ColliderAttach::Head: return headMotion.at(frame);
    case ColliderAttach::Own: return c.motion.at(frame);
    case ColliderAttach::Deforming: return RigidTransform::identity();  // the meshes are in world space
    }
    return RigidTransform::identity();
}

}  // namespace hairsr
