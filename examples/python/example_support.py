"""What the examples share: matplotlib without a display, a progress line and
the --out argument."""

import argparse
import os
import sys

import matplotlib

if "MPLBACKEND" not in os.environ and not os.environ.get("DISPLAY"):
    matplotlib.use("Agg")  # no display: files only
import matplotlib.pyplot as pyplot  # noqa: E402,F401  (the examples' plt)


def progress_printer(label):
    """A progress callback: a line updated in place on a terminal, a line per
    quarter otherwise (logs, captured output)."""
    on_terminal = sys.stdout.isatty()
    printed = set()

    def progress(fraction):
        percent = int(round(100.0 * fraction))
        if on_terminal:
            print("\r%s: %3d %%" % (label, percent), end="", flush=True)
        elif percent // 25 not in printed:
            printed.add(percent // 25)
            print("%s: %3d %%" % (label, percent), flush=True)

    return progress


def argument_parser(doc, files="the PNG and JSON files"):
    """An ArgumentParser described by the first paragraph of `doc`, with --out."""
    parser = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    parser.add_argument("--out", default=os.path.join("out", "python"),
                        help="folder for %s (default: out/python)" % files)
    return parser
