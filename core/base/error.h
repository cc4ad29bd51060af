// SPDX-License-Identifier: GPL-3.0-or-later
// Typed errors of the hairsr library. The library never exits the process and never prints:
// bad input throws one of these, with a message that says where (file, offset, frame, strand,
// sample, parameter and unit). Tools catch them and map them to exit codes.
#pragma once

#include <stdexcept>
#include <string>

namespace hairsr {

/// Base of every error the library throws on purpose.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A file could not be opened, read, written or renamed.
class IoError : public Error {
public:
    using Error::Error;
};

/// A file was read but its content is not what its format says (bad magic, truncated,
/// counts that do not add up).
class FormatError : public Error {
public:
    using Error::Error;
};

/// A value is out of range or not finite (NaN/Inf positions, negative radius, bad parameter).
class ValueError : public Error {
public:
    using Error::Error;
};

/// A scene file is malformed: unknown key, wrong type, missing field. The message names the
/// key path (for example `colliders[1].radius`).
class SceneError : public Error {
public:
    using Error::Error;
};

/// The scalp could not be parameterised (not a disk, degenerate, solver failure).
class ParameterizationError : public Error {
public:
    using Error::Error;
};

/// A network model could not be loaded or does not fit the data it is given.
class ModelError : public Error {
public:
    using Error::Error;
};

/// An option of a run contradicts the scene or the file system (a frame range outside the
/// scene's, an output that would overwrite an input, an output folder that does not exist):
/// found before any set-up; the tools report it as a usage error (exit 2).
class UsageError : public Error {
public:
    using Error::Error;
};

/// A long operation was cancelled through its Progress object.
class Cancelled : public Error {
public:
    Cancelled() : Error("cancelled") {}
};

}  // namespace hairsr
