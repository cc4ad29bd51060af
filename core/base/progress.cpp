// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/base/progress.h"

#include "core/base/error.h"

namespace hairsr {

void Progress::warn(const std::string& message) {
    int64_t count;
    {
        std::lock_guard<std::mutex> lock(mMutex);
        count = ++mWarnings[message];
    }
    int64_t c = count;
    while (c >= 10 && c % 10 == 0) c /= 10;
    if (count == 1 || c == 1) onWarning(message, count);
}

std::map<std::string, int64_t> Progress::warnings() const {
    std::lock_guard<std::mutex> lock(mMutex);
    return mWarnings;
}

void checkCancelled(const Progress* progress) {
    if (progress && progress->cancelled()) throw Cancelled();
}

}  // namespace hairsr
