// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/scene/sim_params.h"

#include <cmath>
#include <sstream>

#include "core/base/error.h"

namespace hairsr {

namespace {
struct Validator {
    template <class T>
    void operator()(const char* name, const T& value, const char* unit, double lo, double hi) const {
        if constexpr (std::is_same_v<T, Vec3d>) {
            if (!isFinite(value))
                throw ValueError(std::string("sim.") + name + " must be finite (" + unit + ")");
        } else {
            const double x = double(value);
            if (!std::isfinite(x) || x < lo || x > hi) {
                std::ostringstream os;
                os << "sim." << name << " = " << x << (unit[0] ? " " : "") << unit
                   << " is outside [" << lo << ", " << hi << "]";
                throw ValueError(os.str());
            }
        }
    }
};
}  // namespace

void SimParams::validate() const { visitFields(Validator{}); }

}  // namespace hairsr
