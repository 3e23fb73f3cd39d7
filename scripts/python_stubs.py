#!/usr/bin/env python3
"""Writes python/hitrack/_hitrack.pyi, the type stubs of the extension module,
from the built module (mypy's stubgen reads pybind11's signatures), with the
array types made usable by type checkers: numpy arrays in, NDArray out.

    PYTHONPATH=build/python /usr/bin/python3 scripts/python_stubs.py

Run it after changing the bindings; tests/python/test_stubs.py checks the stubs
against the module with mypy's stubtest.
"""
import ast
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
TARGET = ROOT / "python/hitrack/_hitrack.pyi"

# pybind11 spells Eigen types as numpy.ndarray[numpy.float64[3,1]] and
# fixed-size lists as List[float[4]]; neither is a valid annotation.
ARRAY = re.compile(r"numpy\.ndarray\[numpy\.(float64|int32)\[[^\]]*\](?:, ?flags\.[a-z_]+)*\]")
FIXED_LIST = re.compile(r"List\[(float|int)\[\d+\]\]")


def convert_line(line):
    line = FIXED_LIST.sub(r"List[\1]", line)
    # a property with a docstring gets the docstring's first words as its type
    match = re.match(r"(\s*def \w+\(self\) -> )(.+)(: \.\.\.)$", line)
    if match:
        try:
            ast.parse(match.group(2), mode="eval")
        except SyntaxError:
            line = match.group(1) + "Any" + match.group(3)
    if line.lstrip().startswith("def "):
        head, arrow, result = line.partition(" -> ")
        # parameters take anything numpy converts (lists, other dtypes)
        head = ARRAY.sub("ArrayLike", head)
        result = ARRAY.sub("NDArray[numpy.float64]", result)
        return head + arrow + result
    return ARRAY.sub("NDArray[numpy.float64]", line)


def elide_defaults(signature):
    """f(a: int = 3, b: X = array([1, 2])) -> Y  becomes  f(a: int = ..., b: X = ...) -> Y."""
    out, depth, skipping = [], 0, False
    i = signature.index("(") + 1
    out.append(signature[:i])
    while i < len(signature):
        c = signature[i]
        if skipping:
            if c in "([{":
                depth += 1
            elif c in ")]}" and depth > 0:
                depth -= 1
            elif depth == 0 and c in ",)":
                skipping = False
                out.append("..." + c)
            i += 1
            if c == ")" and not skipping and depth == 0 and out[-1].endswith(")"):
                out.append(signature[i:])
                break
            continue
        if signature.startswith(" = ", i) and depth == 0:
            out.append(" = ")
            skipping = True
            i += 3
            continue
        if c in "([{":
            depth += 1
        elif c in ")]}":
            if depth == 0:
                out.append(signature[i:])
                break
            depth -= 1
        out.append(c)
        i += 1
    return "".join(out)


def fix_static_methods(text):
    """stubgen 1.0 writes pybind11's static methods as `def f(self, *args,
    **kwargs) -> Any`; their signature is the first line of the docstring."""
    import hitrack._hitrack as module

    for cls_name, cls in vars(module).items():
        if not isinstance(cls, type):
            continue
        for name, member in vars(cls).items():
            if not isinstance(member, staticmethod):
                continue
            signature = elide_defaults(
                member.__func__.__doc__.splitlines()[0].replace("hitrack._hitrack.", ""))
            generic = f"    def {name}(self, *args, **kwargs) -> Any: ..."
            typed = "    @staticmethod\n" + convert_line(f"    def {signature}: ...")
            start = text.index(f"class {cls_name}(")  if f"class {cls_name}(" in text else text.index(f"class {cls_name}:")
            at = text.index(generic, start)
            text = text[:at] + typed + text[at + len(generic):]
    return text


def main():
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([sys.executable, "-c",
                        "import sys, mypy.stubgen; sys.argv = ['stubgen'] + sys.argv[1:]; "
                        "mypy.stubgen.main()", "-m", "hitrack._hitrack", "-o", out],
                       check=True, stdout=subprocess.DEVNULL)
        text = (pathlib.Path(out) / "hitrack/_hitrack.pyi").read_text()
    lines = [convert_line(l) for l in text.splitlines() if l.strip() != "import flags"]
    text = "\n".join(lines) + "\n"
    text = fix_static_methods(text)
    header = ('"""Type stubs of hitrack._hitrack (scripts/python_stubs.py writes them from the '
              'built module)."""\n'
              "from numpy.typing import ArrayLike, NDArray\n")
    TARGET.write_text(header + text)
    print(f"wrote {TARGET.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
