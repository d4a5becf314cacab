#!/usr/bin/env python3
"""Checks that each manual page says what its program's --help says.

usage: lint_man_pages.py PAGE=PROGRAM...

For every pair, the long options and commands that `PROGRAM --help` lists
must appear in PAGE, and every long option PAGE names must be one the
program has: a page that drifts from the program fails here, not in a
user's terminal. With groff installed the page must also format without
warnings.
"""

import re
import shutil
import subprocess
import sys

OPTION = re.compile(r"--[a-z][a-z0-9-]*")


def help_text(program):
    run = subprocess.run([program, "--help"], capture_output=True, text=True, check=False)
    if run.returncode != 0:
        sys.exit(f"{program} --help exited {run.returncode}: {run.stderr.strip()}")
    return run.stdout


def help_commands(text):
    """The names under a 'commands:' heading, up to the next blank line."""
    commands, inside = set(), False
    for line in text.splitlines():
        if line.strip() == "commands:":
            inside = True
        elif inside and not line.strip():
            inside = False
        elif inside:
            commands.add(line.split()[0])
    return commands


def page_text(page):
    with open(page, encoding="utf-8") as file:
        lines = [line for line in file if not line.startswith('.\\"')]
    return "".join(lines).replace("\\-", "-")


def page_commands(text):
    """Commands are the bold tags of the COMMANDS section's .TP entries."""
    section = re.search(r"^\.SH COMMANDS\n(.*?)^\.SH ", text, re.S | re.M)
    if not section:
        return set()
    return set(re.findall(r"^\.TP\n\.B (\S+)$", section.group(1), re.M))


def groff_warnings(page):
    if not shutil.which("groff"):
        return ""
    run = subprocess.run(["groff", "-man", "-Tutf8", "-ww", "-z", page],
                         capture_output=True, text=True, check=False)
    return run.stderr.strip()


def check(page, program):
    problems = []
    shown, written = help_text(program), page_text(page)
    help_options, page_options = set(OPTION.findall(shown)), set(OPTION.findall(written))
    for option in sorted(help_options - page_options):
        problems.append(f"{page}: {program} --help lists {option}, the page does not")
    for option in sorted(page_options - help_options):
        problems.append(f"{page}: names {option}, which {program} --help does not list")
    for command in sorted(help_commands(shown) ^ page_commands(written)):
        problems.append(f"{page}: command '{command}' is in only one of the page and --help")
    if warnings := groff_warnings(page):
        problems.append(f"{page}: groff warns:\n{warnings}")
    return problems


def main(pairs):
    if not pairs:
        sys.exit(__doc__)
    problems = []
    for pair in pairs:
        page, _, program = pair.partition("=")
        problems += check(page, program)
    for problem in problems:
        print(problem)
    print(f"man pages: {len(pairs)} checked, {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
