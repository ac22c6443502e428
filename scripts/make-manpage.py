#!/usr/bin/python3
"""Writes grainlab's manual page (troff, section 1) from the command's own help: `grainlab
--help`, `grainlab --version` and `grainlab SUBCOMMAND --help` for each subcommand, so that the
page says what the binary it ships with does. Usage: make-manpage.py GRAINLAB OUTPUT."""
import re
import subprocess
import sys

SUBCOMMANDS = ["run", "resume", "check", "plot", "bench", "study"]


def helped(binary, *args):
    return subprocess.run([binary, *args, "--help"], capture_output=True, text=True, check=True).stdout


def troff(text):
    """Help text as literal troff lines (no-fill), with backslashes and leading dots escaped."""
    lines = []
    for line in text.rstrip().splitlines():
        line = line.replace("\\", "\\e")
        if line.startswith((".", "'")):
            line = "\\&" + line
        lines.append(line)
    return ".nf\n" + "\n".join(lines) + "\n.fi\n"


def main():
    binary, output = sys.argv[1], sys.argv[2]
    version_text = subprocess.run([binary, "--version"], capture_output=True, text=True, check=True).stdout
    version = re.match(r"grainlab (\S+)", version_text).group(1)
    page = [
        f'.TH GRAINLAB 1 "" "grainlab {version}" "User Commands"',
        ".SH NAME",
        "grainlab \\- discrete element method for geomechanics laboratory tests",
        ".SH SYNOPSIS",
        ".B grainlab",
        "\\fISUBCOMMAND\\fR [\\fIOPTIONS\\fR]",
        ".SH DESCRIPTION",
        "grainlab runs triaxial element tests (drained, undrained, constant shear drained) on "
        "Hertz\\(enMindlin spheres in rigid servo walls or a periodic cell, from TOML inputs. "
        "Every input key is documented in the docs installed under share/grainlab/docs.",
        troff(helped(binary)),
    ]
    for sub in SUBCOMMANDS:
        page += [f".SH {sub.upper()}", troff(helped(binary, sub))]
    page += [
        ".SH EXIT STATUS",
        "0 done; 1 a failure while running; 2 bad input, refused before any work; 3 interrupted "
        "(Ctrl-C or SIGTERM) at a checkpoint, resumable with \\fBgrainlab resume\\fR.",
        ".SH FILES",
        "PREFIX/share/grainlab: the scripts that \\fBplot\\fR and \\fBstudy\\fR run, the examples, "
        "the docs and the benchmark packing.",
        ".SH VERSION",
        troff(version_text),
    ]
    with open(output, "w", encoding="utf-8") as out:
        out.write("\n".join(page) + "\n")


if __name__ == "__main__":
    main()
