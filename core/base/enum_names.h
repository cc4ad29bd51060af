// SPDX-License-Identifier: GPL-3.0-or-later
// One name table per enum: the names a scene file, a command-line option, an error message and
// the docs use for an enum's values all come from the same `EnumName` array, so they cannot
// drift apart. Usage:
//   inline constexpr EnumName<Method> kMethodNames[] = {{Method::Sim, "sim", "..."}, ...};
//   Method m = parseEnum(kMethodNames, text, "--method");   // ValueError listing the names
//   const char* n = enumName(kMethodNames, m);
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "core/base/error.h"

namespace hairsr {

template <class E>
struct EnumName {
    E value;
    const char* name;  ///< as written in files and on the command line
    const char* help;  ///< one line for --help and docs
};

/// The name of `value` ("?" when the table lacks it, which is a bug in the table).
template <class E, size_t N>
const char* enumName(const EnumName<E> (&table)[N], E value) {
    for (const EnumName<E>& e : table)
        if (e.value == value) return e.name;
    return "?";
}

/// The value named `name`, if any (exact, case-sensitive).
template <class E, size_t N>
std::optional<E> findEnum(const EnumName<E> (&table)[N], const std::string& name) {
    for (const EnumName<E>& e : table)
        if (name == e.name) return e.value;
    return std::nullopt;
}

/// Every name, in table order.
template <class E, size_t N>
std::vector<std::string> enumNames(const EnumName<E> (&table)[N]) {
    std::vector<std::string> out;
    for (const EnumName<E>& e : table) out.push_back(e.name);
    return out;
}

/// "a, b or c" (the names in table order), for messages and --help.
template <class E, size_t N>
std::string enumNameList(const EnumName<E> (&table)[N]) {
    std::string out;
    for (size_t i = 0; i < N; ++i) out += (i == 0 ? "" : i + 1 == N ? " or " : ", ") + std::string(table[i].name);
    return out;
}

/// The value named `name`; otherwise ValueError "`what`: unknown value "x" (expected a, b or c)".
/// A very long `name` is quoted by its first 40 characters only.
template <class E, size_t N>
E parseEnum(const EnumName<E> (&table)[N], const std::string& name, const std::string& what) {
    if (std::optional<E> v = findEnum(table, name)) return *v;
    const std::string shown = name.size() > 40 ? name.substr(0, 40) + "..." : name;
    throw ValueError(what + ": unknown value \"" + shown + "\" (expected " + enumNameList(table) + ")");
}

}  // namespace hairsr
