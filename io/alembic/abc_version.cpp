// SPDX-License-Identifier: GPL-3.0-or-later
// `_ai_AlembicVersion` as Alembic writes it: "Alembic <version> (built <__DATE__> <__TIME__>)".
// Alone in its translation unit so that only this file sees the build date.
#include "io/alembic/curve_cache_common.h"

namespace hairsr::abc {

std::string alembicVersionString() {
    return std::string("Alembic 1.8.12 (built ") + __DATE__ + " " + __TIME__ + ")";
}

}  // namespace hairsr::abc
