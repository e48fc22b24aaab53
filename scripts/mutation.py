#!/usr/bin/env python3
"""Mutation testing for tessera (`make mutation`; docs/testing.md).

Applies each mutant of a curated list (scripts/mutants.txt) on its own to a scratch copy of the
source tree, rebuilds that copy incrementally (one build folder, kept between runs, so a mutant
recompiles only the files it touches), runs the test suite, stopping at the first failing test,
and reports each mutant as

  killed            a test failed (the first one is named)
  survived          every test passed: a bug the suite cannot see
  equivalent        survived, and the list says why it cannot change behaviour
  no longer applies its text is not in the code any more (or no longer once): the code moved or
                    changed, so the mutant must be rewritten; never skipped silently
  does not compile  the mutant is not a program (the list needs fixing)

A mutant is text to find and its replacement, in a file found by name anywhere under src/ and
include/, so the list survives files moving between folders. Usage:

  scripts/mutation.py [--only ID,ID] [--list FILE] [--dir DIR] [--jobs N] [--report FILE] [--check]
"""

import argparse
import datetime
import os
import re
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def parse_mutants(path):
    """Blocks separated by blank lines: `[id] area: what the bug is`, then `in: File.cpp`, then one
    or more `find:` / `replace:` pairs (\\n in them is a line break), and an optional
    `equivalent: reason`. Lines starting with # are comments."""
    mutants = []
    current = None
    with open(path, encoding="utf-8") as f:
        for number, raw in enumerate(f, 1):
            line = raw.rstrip("\n")
            if line.startswith("#"):
                continue
            if not line.strip():
                current = None
                continue
            header = re.match(r"^\[([\w.-]+)\]\s+([\w /-]+):\s*(.*)$", line)
            if header:
                current = {"id": header.group(1), "area": header.group(2).strip(), "what": header.group(3),
                           "file": None, "edits": [], "equivalent": None, "line": number}
                mutants.append(current)
                continue
            key, _, value = line.partition(":")
            value = value.strip().replace("\\n", "\n")
            if current is None or key not in ("in", "find", "replace", "equivalent"):
                sys.exit(f"{path}:{number}: cannot read this line: {line}")
            if key == "in":
                current["file"] = value
            elif key == "find":
                current["edits"].append([value, None])
            elif key == "replace":
                if not current["edits"] or current["edits"][-1][1] is not None:
                    sys.exit(f"{path}:{number}: replace without find")
                current["edits"][-1][1] = value
            else:
                current["equivalent"] = value
    for m in mutants:
        if not m["file"] or not m["edits"] or any(r is None for _, r in m["edits"]):
            sys.exit(f"{path}:{m['line']}: mutant {m['id']} needs in:, find: and replace:")
    return mutants


def tracked_files():
    out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                         check=True, capture_output=True).stdout.decode()
    return [p for p in out.split("\0") if p and os.path.isfile(os.path.join(ROOT, p))]


def sync_tree(tree):
    """Makes `tree` a copy of the working tree's files, rewriting only files whose bytes differ (a
    rewritten file gets a new modification time, so the build recompiles exactly those)."""
    wanted = set(tracked_files())
    for rel in wanted:
        source = os.path.join(ROOT, rel)
        target = os.path.join(tree, rel)
        with open(source, "rb") as f:
            data = f.read()
        if os.path.exists(target):
            with open(target, "rb") as f:
                if f.read() == data:
                    continue
        os.makedirs(os.path.dirname(target), exist_ok=True)
        with open(target, "wb") as f:
            f.write(data)
        shutil.copymode(source, target)
    for folder, _, files in os.walk(tree):
        for name in files:
            rel = os.path.relpath(os.path.join(folder, name), tree)
            if rel not in wanted:
                os.remove(os.path.join(folder, name))


def find_file(tree, name):
    hits = []
    for top in ("src", "include"):
        for folder, _, files in os.walk(os.path.join(tree, top)):
            if name in files:
                hits.append(os.path.join(folder, name))
    return hits


def run(command, cwd, log, timeout=None):
    with open(log, "w") as out:
        try:
            return subprocess.run(command, cwd=cwd, stdout=out, stderr=subprocess.STDOUT, timeout=timeout).returncode
        except subprocess.TimeoutExpired:
            return 124


def build(build_dir, jobs, log):
    return run(["cmake", "--build", build_dir, "-j", str(jobs)], build_dir, log)


def run_suite(build_dir, jobs, log):
    """ctest, stopping at the first failing test; returns (passed, first failing test)."""
    code = run(["ctest", "-j", str(jobs), "--stop-on-failure", "--timeout", "300", "--output-on-failure"],
               build_dir, log, timeout=3600)
    with open(log, errors="replace") as f:
        text = f.read()
    # "  12 - Suite.Name (Failed)", with "# GetParam() = ..." before the parenthesis for a parametrized test.
    failed = re.findall(r"^\s*\d+ - (\S+).*\((?:Failed|Timeout|SEGFAULT|Subprocess aborted|Exception|Child aborted)\)",
                        text, re.M)
    if not failed:
        failed = re.findall(r"\*\*\*(?:Failed|Timeout|Exception)[^\n]*|Test +#\d+: (\S+) \.+\*+\s*(?:Failed|Timeout)",
                            text)
        failed = [f for f in failed if f]
    return code == 0, (failed[0] if failed else ("ctest exit " + str(code)))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--list", default=os.path.join(ROOT, "scripts", "mutants.txt"))
    parser.add_argument("--only", default="", help="comma-separated mutant ids")
    parser.add_argument("--dir", default=os.path.join(ROOT, "build-mutation"))
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--report", default=None, help="default: DIR/report.md")
    parser.add_argument("--check", action="store_true", help="only say which mutants apply to the working tree")
    args = parser.parse_args()
    # Commands run inside the folder (cwd=args.dir), so a relative --dir (the Makefile's
    # build-mutation) must not be resolved again against itself.
    args.dir = os.path.abspath(args.dir)

    mutants = parse_mutants(args.list)
    ids = [m["id"] for m in mutants]
    if len(set(ids)) != len(ids):
        sys.exit("duplicate mutant ids in " + args.list)
    if args.only:
        only = set(args.only.split(","))
        unknown = only - set(ids)
        if unknown:
            sys.exit("unknown mutant ids: " + ", ".join(sorted(unknown)))
        mutants = [m for m in mutants if m["id"] in only]

    if args.check:
        stale = 0
        for m in mutants:
            files = find_file(ROOT, m["file"])
            text = open(files[0], encoding="utf-8").read() if len(files) == 1 else ""
            counts = [text.count(find) for find, _ in m["edits"]]
            ok = len(files) == 1 and all(c == 1 for c in counts)
            stale += 0 if ok else 1
            print(f"  {'applies' if ok else 'no longer applies':17} {m['id']:28} {m['file']} {counts}")
        print(f"mutation: {len(mutants) - stale} of {len(mutants)} mutants apply")
        return 1 if stale else 0

    tree = os.path.join(args.dir, "tree")
    build_dir = os.path.join(args.dir, "build")
    logs = os.path.join(args.dir, "logs")
    os.makedirs(tree, exist_ok=True)
    os.makedirs(logs, exist_ok=True)
    # The shared third-party scenes sit beside the source tree (../shared/scenes): give the copy
    # the same neighbour, so that the tests that use them run instead of skipping.
    shared = os.path.join(os.path.dirname(ROOT), "shared")
    if os.path.isdir(shared) and not os.path.exists(os.path.join(args.dir, "shared")):
        os.symlink(shared, os.path.join(args.dir, "shared"))

    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                            text=True).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT, capture_output=True,
                           text=True).stdout.strip()
    started = time.time()
    print(f"mutation: {len(mutants)} mutants of {args.list} on {commit}{' (with local changes)' if dirty else ''}",
          flush=True)

    sync_tree(tree)
    if not os.path.exists(os.path.join(build_dir, "CMakeCache.txt")):
        code = run(["cmake", "-S", tree, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release"], args.dir,
                   os.path.join(logs, "configure.log"))
        if code != 0:
            sys.exit("mutation: configure failed; see " + os.path.join(logs, "configure.log"))
    if build(build_dir, args.jobs, os.path.join(logs, "baseline-build.log")) != 0:
        sys.exit("mutation: the unmutated tree does not build; see " + os.path.join(logs, "baseline-build.log"))
    passed, failing = run_suite(build_dir, args.jobs, os.path.join(logs, "baseline-test.log"))
    if not passed:
        sys.exit(f"mutation: the unmutated suite fails ({failing}); see {os.path.join(logs, 'baseline-test.log')}")
    print(f"mutation: baseline builds and passes ({time.time() - started:.0f} s)", flush=True)

    results = []
    for m in mutants:
        t0 = time.time()
        files = find_file(tree, m["file"])
        status, detail = None, ""
        if len(files) != 1:
            status = "no longer applies"
            detail = f"{m['file']} is not under src/ or include/" if not files else f"{m['file']} is ambiguous"
        else:
            path = files[0]
            with open(path, encoding="utf-8") as f:
                original = f.read()
            mutated = original
            for find, replace in m["edits"]:
                count = mutated.count(find)
                if count != 1:
                    status = "no longer applies"
                    detail = f"text found {count} times in {os.path.relpath(path, tree)}: {find[:60]!r}"
                    break
                mutated = mutated.replace(find, replace)
            if status is None:
                with open(path, "w", encoding="utf-8") as f:
                    f.write(mutated)
                try:
                    if build(build_dir, args.jobs, os.path.join(logs, m["id"] + "-build.log")) != 0:
                        status, detail = "does not compile", "see logs/" + m["id"] + "-build.log"
                    else:
                        passed, failing = run_suite(build_dir, args.jobs, os.path.join(logs, m["id"] + "-test.log"))
                        if not passed:
                            status, detail = "killed", failing
                        elif m["equivalent"]:
                            status, detail = "equivalent", m["equivalent"]
                        else:
                            status, detail = "survived", ""
                finally:
                    with open(path, "w", encoding="utf-8") as f:
                        f.write(original)
        seconds = time.time() - t0
        results.append((m, status, detail, seconds))
        print(f"  {status:17} {m['id']:28} {seconds:5.0f} s  {detail}", flush=True)

    counts = {}
    for _, status, _, _ in results:
        counts[status] = counts.get(status, 0) + 1
    applied = [r for r in results if r[1] in ("killed", "survived", "equivalent")]
    killed = counts.get("killed", 0)
    nonequivalent = killed + counts.get("survived", 0)
    minutes = (time.time() - started) / 60
    summary = (f"{len(results)} mutants: {killed} killed, {counts.get('survived', 0)} survived, "
               f"{counts.get('equivalent', 0)} equivalent, {counts.get('no longer applies', 0)} no longer apply, "
               f"{counts.get('does not compile', 0)} do not compile; score {killed}/{nonequivalent} of the "
               f"non-equivalent mutants that apply ({minutes:.0f} min)")
    report = args.report or os.path.join(args.dir, "report.md")
    with open(report, "w", encoding="utf-8") as f:
        f.write(f"# Mutation run, {datetime.date.today().isoformat()}, commit {commit}"
                f"{' with local changes' if dirty else ''}\n\n{summary}\n\n")
        f.write("| mutant | area | the bug | result | detail |\n|---|---|---|---|---|\n")
        for m, status, detail, _ in results:
            f.write(f"| `{m['id']}` | {m['area']} | {m['what']} | {status} | {detail.replace('|', '/')} |\n")
    print("mutation: " + summary)
    print("mutation: report in " + report)
    return 0 if len(applied) == len(results) and counts.get("survived", 0) == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
