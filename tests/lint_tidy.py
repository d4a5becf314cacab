#!/usr/bin/env python3
"""clang-tidy over every firmware and service source, with a result cache.

usage: lint_tidy.py CLANG_TIDY SOURCE_DIR BUILD_DIR [--jobs N]

Each source is checked with the flags it is compiled with
(BUILD_DIR/compile_commands.json). A clean result is remembered under
${MARQ_TIDY_CACHE:-~/.cache/marq/clang-tidy}, keyed by everything that can
change it: clang-tidy's version, .clang-tidy, the compile command (with the
checkout's and build's paths taken out) and the contents of the source and of
every header it includes (ninja's dependency log). A source whose key was
clean before is not checked again; anything else is, and findings are never
cached. Sources ninja has no dependency record for (not built yet) are always
checked. Prints a summary line; exits 1 on any finding.
"""
import argparse
import concurrent.futures
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

CHECKED = re.compile(r"/(firmware|services)/.*\.cpp$")
GCC_ONLY = re.compile(r"^-fvect-cost-model=")


def ninja_deps(build_dir):
    """{object path relative to the build dir: [dependency paths]}."""
    try:
        out = subprocess.run(["ninja", "-C", build_dir, "-t", "deps"], check=True,
                             capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return {}
    deps, current = {}, None
    for line in out.splitlines():
        if not line.strip():
            current = None
        elif not line.startswith(" "):
            current = line.split(":", 1)[0]
            deps[current] = []
        elif current is not None:
            deps[current].append(line.strip())
    return deps


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("clang_tidy")
    ap.add_argument("source_dir")
    ap.add_argument("build_dir")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    source_dir = os.path.realpath(args.source_dir)
    build_dir = os.path.realpath(args.build_dir)
    cache = os.environ.get("MARQ_TIDY_CACHE",
                           os.path.join(os.path.expanduser("~"), ".cache", "marq", "clang-tidy"))
    os.makedirs(cache, exist_ok=True)

    with open(os.path.join(build_dir, "compile_commands.json")) as f:
        entries = [e for e in json.load(f) if CHECKED.search(e["file"])]
    # clang-tidy parses GCC's command lines with clang's driver, which stops
    # at GCC-only options (a per-file vectorizer cost model, for one): the
    # checks run on a copy of the database without them.
    for entry in entries:
        if "arguments" in entry:
            entry["arguments"] = [a for a in entry["arguments"] if not GCC_ONLY.match(a)]
        else:
            entry["command"] = " ".join(a for a in entry["command"].split(" ")
                                        if not GCC_ONLY.match(a))
    tidy_db = tempfile.mkdtemp(prefix="marq-tidy-db.")
    with open(os.path.join(tidy_db, "compile_commands.json"), "w") as f:
        json.dump(entries, f)
    version = subprocess.run([args.clang_tidy, "--version"], check=True, capture_output=True,
                             text=True).stdout
    with open(os.path.join(source_dir, ".clang-tidy"), "rb") as f:
        config = f.read()
    deps = ninja_deps(build_dir)
    content_hashes = {}

    def content(path):
        full = path if os.path.isabs(path) else os.path.join(build_dir, path)
        full = os.path.realpath(full)
        if full not in content_hashes:
            try:
                with open(full, "rb") as f:
                    content_hashes[full] = hashlib.sha256(f.read()).hexdigest()
            except OSError:
                content_hashes[full] = "missing"
        # Paths inside the checkout or the build count relative to them.
        name = full.replace(build_dir, "@BUILD").replace(source_dir, "@SOURCE")
        return name + " " + content_hashes[full]

    def key_of(entry):
        command = entry.get("command") or " ".join(entry.get("arguments", []))
        obj = re.search(r"-o (\S+)", command)
        dependencies = deps.get(obj.group(1)) if obj else None
        if not dependencies:
            return None
        h = hashlib.sha256()
        for part in (version, config.decode(), command.replace(build_dir, "@BUILD")
                     .replace(source_dir, "@SOURCE"), content(entry["file"])):
            h.update(part.encode())
            h.update(b"\0")
        for dep in dependencies:
            h.update(content(dep).encode())
            h.update(b"\0")
        return h.hexdigest()

    todo, cached = [], 0
    for entry in entries:
        key = key_of(entry)
        if key and os.path.exists(os.path.join(cache, key)):
            cached += 1
        else:
            todo.append((entry["file"], key))

    print(f"lint_tidy: {len(entries)} sources, {cached} unchanged since a clean check; "
          f"checking {len(todo)}", flush=True)

    def check(item):
        file, key = item
        run = subprocess.run([args.clang_tidy, "--quiet", "-p", tidy_db, file],
                             capture_output=True, text=True)
        findings = re.search(r"(warning|error):", run.stdout + run.stderr) is not None
        ok = run.returncode == 0 and not findings
        if ok and key:
            tmp = os.path.join(cache, key + ".tmp")
            with open(tmp, "w") as f:
                f.write(os.path.relpath(file, source_dir) + "\n")
            os.replace(tmp, os.path.join(cache, key))
        return file, ok, run.stdout + run.stderr

    failed = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        for done, (file, ok, output) in enumerate(pool.map(check, todo), 1):
            if not ok:
                failed.append(file)
                sys.stdout.write(output)
            if done % 20 == 0:
                print(f"lint_tidy: {done} of {len(todo)} checked", flush=True)
    print(f"lint_tidy: {len(entries)} sources: {cached} unchanged since a clean check, "
          f"{len(todo)} checked, {len(failed)} with findings")
    for file in failed:
        print(f"lint_tidy: findings in {os.path.relpath(file, source_dir)}")
    shutil.rmtree(tidy_db, ignore_errors=True)
    return 1 if failed or not entries else 0


if __name__ == "__main__":
    sys.exit(main())
