"""Writes BENCHMARKS.md from the tables the benchmark scripts left in bench/out/.

Each script writes bench/out/<name>.md with its machine, command and table; this only puts
them together in a fixed order under a heading each, so BENCHMARKS.md never holds a number
that no script printed. Run after the benchmarks:

    .venv/bin/python bench/bench_foundation.py
    .venv/bin/python bench/bench_priors.py
    .venv/bin/python bench/bench_surface.py --sizes 100000 1000000
    BLENDER_USER_SCRIPTS=$(mktemp -d) blender -b --factory-startup --python bench/bench_blender_import.py
    .venv/bin/python bench/bench_blender_import.py
    .venv/bin/python bench/bench_generate.py
    .venv/bin/python bench/collect.py
"""
import glob
import os

from common import OUT, REPO

SECTIONS = [
    ("foundation", "Foundation: reading files, normals, clean-up (issue 2)",
     "Goals: binary reading >= 100 MB/s; 1M-point normals well under 2 s on 2 cores."),
    ("blender_import_*", "Importing clouds in Blender (issue 2)",
     "Goal: 1M points import in a few seconds."),
    ("priors", "Template analysis (issue 3)",
     "Goal: the Stanford bunny, 500 samples, delta = 5% of the diagonal, analyzed in under 1 s on 2 cores "
     "(the dissertation's setup stage: 16-68 s per data set)."),
    ("surface", "Solid surfaces: MLS + OpenVDB (issue 4)",
     "Goal: 100k samples to a closed mesh in under 1 s on 2 cores (the dissertation's solid stage: 9-54 s per object)."),
    ("harness", "Benchmark harness: scenes, scans, peers (issue 5)",
     "Plots of this run: ![time vs points](docs/images/harness_time_vs_points.png) "
     "![F1 vs density](docs/images/harness_f1_vs_density.png) (copied from bench/out by hand after "
     "the `bench/run_benchmarks.py` run below; its command line says whether it was the quick suite)."),
    ("reconstruct_modes", "Reconstruct: the dissertation's choices vs infermod's (issue 6)",
     "The harness above has infermod's Reconstruct against Open3D; this compares, on the same clouds, the "
     "default pipeline with the dissertation's choices (docs/reconstruct.md lists each departure)."),
    ("reconstruct_sizes", "Reconstruct at the full harness sizes (issue 6)",
     "Targets: about 50k points / 24 objects in under 5 s, about 650k points in under 30 s (the dissertation: 662 s "
     "and 2161 s)."),
    ("generate", "Generate (issue 7)",
     "Goal: the block example in under 0.5 s end to end (the dissertation: about 16 s); side by side with "
     "Blender's Array + Curve modifiers on the same template and curve."),
    ("pile*", "Pile (issue 8)",
     "Command: `blender -b --factory-startup --python-exit-code 1 --python bench/bench_pile.py -- "
     "--zip dist/infermod-0.1.0.zip --markdown bench/out/pile_blender3.4.md`. Lowest z is the lowest "
     "vertex of any object (the ground is z = 0): negative values are Bullet's penetration into the ground."),
]


def demote_headings(text):
    """A script's own title is dropped and its sections become subsections of ours."""
    out = []
    for line in text.splitlines():
        if line.startswith("# "):
            continue
        out.append("#" + line if line.startswith("##") else line)
    return "\n".join(out)


def previous_sections():
    """Title -> body of each section of the current BENCHMARKS.md, so that a section whose
    script did not run on this machine keeps its last measured text (with its own machine and
    revision lines) instead of disappearing."""
    path = os.path.join(REPO, "BENCHMARKS.md")
    if not os.path.exists(path):
        return {}
    sections, title, body = {}, None, []
    for line in open(path).read().splitlines():
        if line.startswith("## "):
            if title:
                sections[title] = "\n".join(body).strip() + "\n"
            title, body = line[3:].strip(), []
        elif title:
            body.append(line)
    if title:
        sections[title] = "\n".join(body).strip() + "\n"
    return sections


def main():
    old = previous_sections()
    parts = ["# Benchmarks\n",
             "Every table below was written by a script in `bench/` (the command is in each section), on this "
             "project's machine kind (2 cores, no GPU), with the peer run on the same data in the same process "
             "or the same run. The machine is shared and noisy: each section gives the load average at its "
             "start where the script records it, and CPU seconds beside wall time where it measures them. "
             "Regenerate with the commands in `bench/collect.py`.\n"]
    for name, title, goal in SECTIONS:
        paths = sorted(glob.glob(os.path.join(OUT, name + ".md")))
        if not paths:
            if title in old:
                parts.append("## %s\n" % title)
                parts.append(old[title])
            continue
        parts.append("## %s\n" % title)
        if goal:
            parts.append(goal + "\n")
        for path in paths:
            parts.append(demote_headings(open(path).read()).strip() + "\n")
        extra = os.path.join(OUT, name + ".notes.md")
        if os.path.exists(extra):
            parts.append(open(extra).read().strip() + "\n")
    with open(os.path.join(REPO, "BENCHMARKS.md"), "w") as f:
        f.write("\n".join(parts))
    print("wrote BENCHMARKS.md")


if __name__ == "__main__":
    main()
