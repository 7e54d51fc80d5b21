"""Shared pieces of the benchmark scripts: timing, machine description, peer loading."""
from __future__ import annotations

import os
import platform
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(REPO, "bench", "out")
sys.path.insert(0, os.path.join(REPO, "build", "addon_stage"))


def best_of(fn, repeats=3):
    """Smallest wall time of repeats calls (this machine is noisy; the minimum is the most
    repeatable statistic) and the last result."""
    best, _, result = best_of_with_cpu(fn, repeats)
    return best, result


def best_of_with_cpu(fn, repeats=3):
    """Like best_of, also returning the process CPU seconds (all threads) of the fastest call:
    on a loaded machine CPU time shows the work done when wall time mostly shows the load."""
    best, best_cpu, result = float("inf"), float("nan"), None
    for _ in range(repeats):
        c = time.process_time()
        t = time.perf_counter()
        result = fn()
        wall = time.perf_counter() - t
        if wall < best:
            best, best_cpu = wall, time.process_time() - c
    return best, best_cpu, result


def machine() -> str:
    cpu = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    return "%s, %d cores, %.0f GiB, %s, Python %s" % (cpu, os.cpu_count(), mem, platform.platform(), platform.python_version())


def git_revision() -> str:
    try:
        return subprocess.check_output(["git", "-C", REPO, "rev-parse", "--short", "HEAD"], text=True).strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def core_from(stage=None):
    """The add-on's core module, from the add-on staging folder `stage` (holding infermod/) when
    given, else from build/addon_stage."""
    if stage:
        sys.path.insert(0, os.path.abspath(stage))
    from infermod import core
    return core


def bpy_or_none():
    """Blender's bpy module when this Python has it (the PyPI bpy in .venv), else None."""
    try:
        import bpy
        return bpy
    except ImportError:
        return None


def write_report(markdown, json_name, header, lines, rows):
    """Writes a benchmark's table (header, then the table lines) to markdown and its rows to
    bench/out/json_name, and prints the table."""
    import json
    text = header + "\n".join(lines)
    with open(markdown, "w") as fh:
        fh.write(text + "\n")
    with open(os.path.join(OUT, json_name), "w") as fh:
        json.dump(rows, fh, indent=1)
    print(text)


def open3d_or_none():
    try:
        import open3d  # noqa: F401
        return open3d
    except ImportError:
        return None
