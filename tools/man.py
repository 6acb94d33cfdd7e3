#!/usr/bin/env python3
"""man.py: the man page sph-run.1, made from `sph-run --help` and `sph-run --version`.

    python3 tools/man.py bin/sph-run [--date YYYY-MM-DD] > sph-run.1

The options and exit codes are read from the help text, so the page says what the binary
says (make install builds it from the binary it installs). Standard library only. The help
text is expected in the shape main.c prints it:

    Usage: sph-run [options] CONFIG.yaml
    One line of description.
    <blank>
    Options:
      --name ARG          text, continued on lines indented further
    <blank>
    Exit codes:
      N  text, continued on lines indented further
    <blank>
    A closing paragraph (where the documentation is).

A help text of another shape is an error (exit 2), not a page with sections missing.
Non-ASCII characters are written as groff's \\[uXXXX] escapes, so the page is plain ASCII.
"""

import argparse
import datetime
import os
import re
import subprocess
import sys
import textwrap


def fail(msg):
    sys.stderr.write(f"man.py: error: {msg}\n")
    sys.exit(2)


def esc(text, minus=False):
    """Text for a roff text line: backslashes and non-ASCII characters escaped, a hyphen
    written as \\- (a minus sign, which copies as '-') where minus is set (option names), and
    a line that would start with a control character guarded."""
    out = []
    for ch in text:
        if ch == "\\":
            out.append("\\e")
        elif ch == "-" and minus:
            out.append("\\-")
        elif ord(ch) > 127:
            out.append(f"\\[u{ord(ch):04X}]")
        else:
            out.append(ch)
    s = "".join(out)
    if s.startswith((".", "'")):
        s = "\\&" + s
    return s


PLACEHOLDER = re.compile(r"[A-Z][A-Z0-9_]*")
OPTION = re.compile(r"((?<![\w-])--[a-z][a-z-]*)")


def placeholders(spec):
    """The argument names of an option: KEY and VALUE of `--set KEY=VALUE`."""
    return PLACEHOLDER.findall(" ".join(spec.split()[1:]))


def fmt_option(spec):
    """`--set KEY=VALUE` as roff: the option name bold, its placeholders italic."""
    words = spec.split()
    parts = [f"\\fB{esc(words[0], minus=True)}\\fR"]
    for w in words[1:]:
        parts.append(PLACEHOLDER.sub(lambda m: f"\\fI{m.group(0)}\\fR", esc(w)))
    return " ".join(parts)


def fmt_text(text, italic=()):
    """Prose: options (--name) bold with minus signs, the words in italic (an option's
    placeholders) italic, the rest escaped."""
    out = []
    for i, piece in enumerate(OPTION.split(text)):
        if i % 2:
            out.append(f"\\fB{esc(piece, minus=True)}\\fR")
            continue
        piece = esc(piece)
        for word in italic:
            piece = re.sub(rf"\b{re.escape(word)}\b", rf"\\fI{word}\\fR", piece)
        out.append(piece)
    return "".join(out)


def wrap(lines):
    """Text lines filled to 80 columns (mandoc -Tlint's style limit), broken at spaces only,
    so no escape sequence is split; a piece that would start with a control character is
    guarded. Macro lines (.XX) pass through."""
    out = []
    for line in lines:
        if line.startswith((".", "'")) and not line.startswith("\\&"):
            out.append(line)
            continue
        for piece in textwrap.wrap(line, 80, break_long_words=False, break_on_hyphens=False):
            out.append("\\&" + piece if piece.startswith((".", "'")) else piece)
    return out


def entries(lines, head_re):
    """Items of an indented list: a line matching head_re starts one (groups: head, text);
    a line indented further continues it."""
    items = []
    for line in lines:
        m = head_re.match(line)
        if m:
            items.append([m.group(1), (m.group(2) or "").strip()])
        elif items and line.startswith("    ") and line.strip():
            items[-1][1] += " " + line.strip()
        elif line.strip():
            fail(f"unexpected line in the help text: {line!r}")
    return items


def parse(help_text):
    blocks = [b.split("\n") for b in help_text.strip("\n").split("\n\n")]
    head = blocks[0]
    if len(head) < 2 or not head[0].startswith("Usage: "):
        fail("the help text does not start with 'Usage: ' and a line of description")
    usage = head[0][len("Usage: "):].split()
    page = {"name": usage[0], "usage": usage[1:], "desc": " ".join(head[1:]),
            "options": None, "exits": None, "closing": []}
    for b in blocks[1:]:
        if b[0] == "Options:":
            page["options"] = entries(b[1:], re.compile(r"^  (-\S+(?: [A-Z][A-Z0-9_=.]*)?)"
                                                        r"(?:\s{2,}(.*)|\s*)$"))
        elif b[0] == "Exit codes:":
            page["exits"] = entries(b[1:], re.compile(r"^  (\d+)\s{2,}(.*)$"))
        else:
            page["closing"].append(" ".join(x.strip() for x in b))
    if not page["options"]:
        fail("no 'Options:' block in the help text")
    if not page["exits"]:
        fail("no 'Exit codes:' block in the help text")
    return page


def render(page, version, date):
    name = page["name"]
    # NAME: the description without its parenthesised references, lower-cased first word.
    short = re.sub(r"\s*\(.*?\)", "", page["desc"]).rstrip(". ")
    out = [
        f'.\\" Generated by tools/man.py from `{name} --help`; do not edit.',
        f'.TH {esc(name.upper())} 1 "{date}" "{esc(version)}" "User Commands"',
        ".nh",  # no hyphenation: it would break option names, keys and paths
        ".ad l",
        ".SH NAME",
        f"{esc(name)} \\- {esc(short)}",
        ".SH SYNOPSIS",
        ".B " + esc(name),
    ]
    for w in page["usage"]:
        if w.startswith("[") and w.endswith("]"):
            out.append(f".RI [ {esc(w[1:-1])} ]")
        else:
            out.append(f".I {esc(w)}")
    out += [
        ".SH DESCRIPTION",
        f"\\fB{esc(name)}\\fR reads a YAML scene, " + fmt_text(
            "runs it and writes HDF5 snapshots (with an XDMF sidecar for ParaView), "
            "a diagnostics CSV file and the resolved config into the output folder."),
        ".PP",
        fmt_text(page["desc"]),
        ".SH OPTIONS",
    ]
    for spec, text in page["options"]:
        out += [".TP", fmt_option(spec), fmt_text(text, placeholders(spec))]
    out.append(".SH EXIT STATUS")
    for code, text in page["exits"]:
        out += [".TP", f"\\fB{code}\\fR", fmt_text(text)]
    out += [
    ]
    # Environment variables named in an option's text (upper case with an underscore).
    envs = {}
    for spec, text in page["options"]:
        for var in re.findall(r"\b[A-Z][A-Z0-9]*_[A-Z0-9_]+\b", text):
            envs.setdefault(var, spec.split()[0])
    if envs:
        out.append(".SH ENVIRONMENT")
        for var, opt in envs.items():
            out += [".TP", f".B {var}", fmt_text(f"Read by {opt} (above).")]
    out += [
        ".SH FILES",
        ".TP",
        ".I PREFIX/share/doc/sph-run/",
        fmt_text("The documentation: the docs/NAME.md that the help text names is "
                 "PREFIX/share/doc/sph-run/NAME.md, where PREFIX is the installation prefix "
                 "(the folder that holds bin/sph-run)."),
        ".TP",
        ".I PREFIX/share/sph-run/configs/",
        fmt_text("Example scenes and the Slurm job script slurm/sph-run.sbatch; copy one "
                 "and edit it."),
        ".TP",
        ".I PREFIX/share/sph-run/tools/",
        fmt_text("The Python postprocessing tools, run as PREFIX/bin/sph (tools.md in the "
                 "documentation)."),
        ".SH SEE ALSO",
    ]
    for para in page["closing"]:
        out += [fmt_text(para), ".PP"]
    out.append("\\fBsph\\fR \\fBinfo\\fR|\\fBplot\\fR|\\fBreport\\fR|... \\fIOUT/\\fR, "
               "the postprocessing tools (tools.md).")
    return "\n".join(wrap(out)) + "\n"


def main():
    ap = argparse.ArgumentParser(description="Write sph-run.1 (man(7)) to stdout.")
    ap.add_argument("binary", help="the sph-run binary to read --help and --version from")
    ap.add_argument("--date", default="",
                    help="the page's date, YYYY-MM-DD (default: SOURCE_DATE_EPOCH, else today)")
    args = ap.parse_args()
    env = dict(os.environ, LC_ALL="C.UTF-8")
    try:
        helptext = subprocess.run([args.binary, "--help"], capture_output=True, text=True,
                                  check=True, env=env).stdout
        version = subprocess.run([args.binary, "--version"], capture_output=True, text=True,
                                 check=True, env=env).stdout.strip()
    except (OSError, subprocess.CalledProcessError) as e:
        fail(f"cannot run {args.binary}: {e}")
    date = args.date
    if not date:
        epoch = os.environ.get("SOURCE_DATE_EPOCH")
        when = (datetime.datetime.fromtimestamp(int(epoch), datetime.timezone.utc)
                if epoch else datetime.datetime.now(datetime.timezone.utc))
        date = when.strftime("%Y-%m-%d")
    sys.stdout.write(render(parse(helptext), version or "sph-run", date))


if __name__ == "__main__":
    main()
