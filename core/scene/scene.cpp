// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/scene/scene.h"

namespace hairsr {

RigidTransform SceneDesc::colliderTransform(const ColliderDesc& c, double frame) const {
    switch (c.attach) {
    case ColliderAttach::Static: return RigidTransform::identity();
    case ColliderAttach::Head: return headMotion.at(frame);
    case ColliderAttach::Own: return c.motion.at(frame);
    }
    return RigidTransform::identity();
}

}  // namespace hairsr
