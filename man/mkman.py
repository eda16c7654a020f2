#!/usr/bin/env python3
"""Generate the man page eqtune(1) from the help texts of the command itself.

    man/mkman.py EQTUNE [OUTPUT]        (default OUTPUT: stdout)

help2man turns `eqtune --help` and `eqtune --version` into NAME, SYNOPSIS and DESCRIPTION;
this script adds, from `eqtune COMMAND --help` for every command that `eqtune --help` lists,
a COMMANDS section (each command's usage, description, options and notes), then EXIT STATUS
(every "Exit status" sentence of the help texts), FILES, ENVIRONMENT and SEE ALSO (the few
lines below that are not in the help texts). The page is checked in (man/eqtune.1) and
installed; the ctest `man_page` regenerates it and fails when it differs, so the page cannot
drift from --help. To update it: cmake --build build --target eqtune-man
"""
import os
import re
import subprocess
import sys
import tempfile

LICENSE_LINE = "Copyright (c) 2026 the eqtune authors. MIT License (LICENSE)."

FILES = [
    ("PROBLEM.cfg", "the problem: vehicle, excitation, analysis and optimize sections in libconfig "
     "syntax (docs/problem-format.md); \\(aq\\-\\(aq reads standard input. Ready examples in "
     "problems/ of the source tree."),
    ("\\-\\-output FILE", "written through a temporary file and renamed, whole or not at all."),
    ("\\-\\-report DIR", "created if missing; each file replaced whole: index.html (the report to "
     "open in a browser: problem summary, result tables, the plots, before and after), "
     "result.json (the command's JSON document), envelope.csv (the envelopes before and after), "
     "envelope.svg, layout.svg, and pareto.svg for pareto; for robust: index.html, result.json, "
     "band.csv (case, frequency_Hz, p05, p50, p95, nominal: the envelope over the scatter "
     "samples), band.svg and ecdf.svg (the optimised kind's empirical CDF)."),
]
SEE_ALSO = ("docs/cli.md, docs/problem-format.md, docs/constraints.md, docs/model.md in the "
            "source tree; the library: eqtune.pc (pkg-config eqtune), find_package(eqtune) "
            "(target eqtune::eqtune), the headers <eqtune/eqtune.h>.")


def run(args):
    r = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit("mkman: %s exited %d: %s" % (" ".join(args), r.returncode, r.stderr.strip()))
    return r.stdout


def esc(text):
    """Plain text -> roff: backslashes, hyphens (so they copy and paste as '-'), leading dot/quote."""
    text = text.replace("\\", "\\e").replace("-", "\\-")
    if text.startswith(".") or text.startswith("'"):
        text = "\\&" + text
    return text


def command_names(top_help):
    names, inside = [], False
    for line in top_help.splitlines():
        if line.strip() == "commands:":
            inside = True
            continue
        if inside:
            m = re.match(r"^  (\S+)\s{2,}\S", line)
            if m:
                names.append(m.group(1))
            elif line.strip() == "":
                if names:
                    break
    if not names:
        sys.exit("mkman: no commands found in eqtune --help")
    return names


def command_section(name, text):
    """One command's --help as roff: usage line, description, .TP per option, notes."""
    lines = text.rstrip("\n").splitlines()
    out = []
    m = re.match(r"^usage: eqtune (\S+) (.*)$", lines[0])
    if not m or m.group(1) != name:
        sys.exit("mkman: eqtune %s --help does not start with 'usage: eqtune %s'" % (name, name))
    out.append(".SS \"%s\"" % name)
    out.append(".B eqtune %s" % name)
    out.append(esc(m.group(2)))
    i = 1
    para = []

    def flush():
        if para:
            out.append(".PP")
            out.extend(p if p == ".br" else esc(p) for p in para)
            para.clear()

    while i < len(lines):
        line = lines[i]
        if line.strip() == "options:":
            flush()
            i += 1
            while i < len(lines) and lines[i].startswith("  "):
                om = re.match(r"^  (-\S.*?)(?:\s{2,}(.*))?$", lines[i])
                if om:
                    out.append(".TP")
                    out.append("\\fB%s\\fR" % esc(om.group(1)))
                    if om.group(2):
                        out.append(esc(om.group(2)))
                else:
                    out.append(esc(lines[i].strip()))
                i += 1
            continue
        if line.strip() == "":
            flush()
        elif line.startswith("  ") and para:
            # an indented continuation (an example command line): keep it on its own line
            para.append(line)
            out.append(".PP")
            out.extend(p if p == ".br" else esc(p) for p in para[:-1])
            out.append(".br")
            out.append("\\ \\ " + esc(line.strip()))
            para.clear()
        elif line.startswith(("Exit status", "Example:")) and para:
            para.append(".br")
            para.append(line)
        else:
            para.append(line)
        i += 1
    flush()
    return out


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    eqtune = os.path.abspath(sys.argv[1])
    top = run([eqtune, "--help"])
    names = command_names(top)
    helps = {n: run([eqtune, n, "--help"]) for n in names}

    inc = ["[COMMANDS]",
           "Every command reads one problem file and writes one document (table, csv or json) "
           "to standard output or \\-\\-output FILE; progress goes to standard error on a "
           "terminal. Options common to every command are listed with each."]
    for n in names:
        inc.extend(command_section(n, helps[n]))

    # EXIT STATUS: every distinct "Exit status" sentence, with the commands it comes from
    statuses = {}
    for n in names:
        for line in helps[n].splitlines():
            if line.startswith("Exit status"):
                statuses.setdefault(line.strip(), []).append(n)
    inc.append("[EXIT STATUS]")
    for s, cmds in statuses.items():
        inc.append(".PP")
        who = "every command" if len(cmds) == len(names) else ", ".join(cmds)
        inc.append("%s (%s)" % (esc(s), who))
    inc.append("[FILES]")
    for k, v in FILES:
        inc.append(".TP")
        inc.append("\\fI%s\\fR" % k)
        inc.append(v)
    inc.append("[SEE ALSO]")
    inc.append(esc(SEE_ALSO))
    inc.append("[COPYRIGHT]")
    inc.append(esc(LICENSE_LINE))

    with tempfile.TemporaryDirectory() as tmp:
        incfile = os.path.join(tmp, "eqtune.h2m")
        with open(incfile, "w") as f:
            f.write("\n".join(inc) + "\n")
        out = os.path.join(tmp, "eqtune.1")
        # help2man finds the synopsis after "Usage:"; eqtune writes "usage:"
        wrapper = os.path.join(tmp, "eqtune")
        with open(wrapper, "w") as f:
            f.write("#!/bin/sh\n\"%s\" \"$@\" | sed 's/^usage:/Usage:/'\n" % eqtune)
        os.chmod(wrapper, 0o755)
        run(["help2man", "--no-info", "--section=1", "--source=eqtune",
             "--manual=eqtune manual",
             "--name=vibration of a railway car body with under-chassis equipment",
             "--include=" + incfile, "--output=" + out, wrapper])
        page = open(out).read()
    if len(sys.argv) == 3:
        with open(sys.argv[2], "w") as f:
            f.write(page)
    else:
        sys.stdout.write(page)


if __name__ == "__main__":
    main()
