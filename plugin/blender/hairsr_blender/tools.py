# SPDX-License-Identifier: GPL-3.0-or-later
"""Finding and running the hairsr tools. Commands are argument lists, never shell strings."""

import os
import shutil
import subprocess

from . import formats

ADDON_DIR = os.path.dirname(os.path.abspath(__file__))


class ToolError(Exception):
    """A tool could not be found or failed; the message is the tool's own one-line error."""


def _executable(path):
    return bool(path) and os.path.isfile(path) and os.access(path, os.X_OK)


def find_bake(pref_path=""):
    """hairsr-bake: the preference when set, else beside the add-on (bin/ inside it, or the
    add-on folder itself), else on PATH. Returns an absolute path or raises ToolError."""
    names = ("hairsr-bake.exe", "hairsr-bake") if os.name == "nt" else ("hairsr-bake",)
    if pref_path:
        p = os.path.abspath(os.path.expanduser(pref_path))
        if os.path.isdir(p):
            for n in names:
                if _executable(os.path.join(p, n)):
                    return os.path.join(p, n)
        if _executable(p):
            return p
        raise ToolError("hairsr-bake not found at %s (add-on preferences)" % p)
    for d in (os.path.join(ADDON_DIR, "bin"), ADDON_DIR):
        for n in names:
            if _executable(os.path.join(d, n)):
                return os.path.join(d, n)
    found = shutil.which("hairsr-bake")
    if found:
        return os.path.abspath(found)
    raise ToolError("hairsr-bake not found: set its path in the add-on preferences, or put it on PATH")


def find_hairsr(bake_path):
    """`hairsr` (scene check, export-npy, import-npy, sim): beside hairsr-bake, else on PATH."""
    d = os.path.dirname(bake_path)
    for n in ("hairsr.exe", "hairsr") if os.name == "nt" else ("hairsr",):
        if _executable(os.path.join(d, n)):
            return os.path.join(d, n)
    found = shutil.which("hairsr")
    if found:
        return os.path.abspath(found)
    raise ToolError("hairsr not found beside %s or on PATH" % bake_path)


def run_tool(args, timeout=600):
    """Runs a short tool command to completion. Returns its stderr lines; raises ToolError
    with the tool's one-line error when it exits non-zero."""
    try:
        proc = subprocess.run(args, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, timeout=timeout)
    except OSError as e:
        raise ToolError("cannot run %s: %s" % (args[0], e))
    except subprocess.TimeoutExpired:
        raise ToolError("%s %s did not finish in %d s" % (os.path.basename(args[0]), args[1], timeout))
    lines = proc.stderr.decode("utf-8", "replace").splitlines()
    if proc.returncode != 0:
        msg = formats.tool_error_line(lines) or (lines[-1] if lines else "")
        raise ToolError(msg or "%s exited with code %d" % (os.path.basename(args[0]), proc.returncode))
    return lines
