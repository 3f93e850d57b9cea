#!/usr/bin/env python3
"""Checks the layering of docs/architecture.md on the source tree.

Every C++ file belongs to the layer of its folder; it may include the headers
of its own layer and of the layers listed for it below, nothing above. The
numeric layers include no file-format or plotting library (yaml-cpp, the JSON
library) and no library prints. Run by ctest (the `layers` test):

    scripts/check_layers.py [SOURCE_DIR]

Prints one line per violation (file:line: what) and exits 1 if there is any.
"""
import pathlib
import re
import sys

# Folder -> layer. The include prefix formtune/<layer>/ of each layer.
FOLDERS = {
    "models": "models",
    "src/controllers": "controllers",
    "src/simulation": "simulation",
    "tuning/gains": "tuning/gains",
    "tuning/identification": "tuning/identification",
    "src/formats": "formats",
    "src/reports": "reports",
    "src/cli": "cli",
    "python": "python",
}

NUMERIC = ["models", "controllers", "simulation", "tuning/gains", "tuning/identification"]

# Layer -> the layers it may include besides its own (docs/architecture.md).
ALLOWED = {
    "models": [],
    "controllers": ["models"],
    "simulation": ["models", "controllers"],
    "tuning/gains": ["models", "controllers", "simulation"],
    "tuning/identification": ["models"],
    "formats": NUMERIC,
    "reports": NUMERIC + ["formats"],
    "cli": NUMERIC + ["formats", "reports", "cli"],
    "python": NUMERIC + ["formats"],
}

# What no numeric layer includes: file formats and figures live above them.
FORMAT_HEADERS = re.compile(r"#\s*include\s*[<\"](yaml-cpp/|nlohmann/)")
# No library prints or exits (docs/architecture.md): the program and the
# Python module do the I/O.
PRINTS = re.compile(r"\bstd::(cout|cerr|clog|exit|abort)\b|\b(printf|puts)\s*\(")
# A public header (an installed one: not under detail/) includes only what its
# target links publicly: no internal header, no SUNDIALS (linked privately by
# simulation), no Ceres outside identification (simulation uses Ceres' Jet in
# its internals only).
INTERNAL_INCLUDE = re.compile(r"#\s*include\s*\"formtune/[a-z_/]*detail/")
SUNDIALS_INCLUDE = re.compile(r"#\s*include\s*<(cvodes|nvector|sundials|sunmatrix|sunlinsol)/")
CERES_INCLUDE = re.compile(r"#\s*include\s*<ceres/")
# The program checks every option with cli/option_checks.hpp (one wording for
# every command: "--threads: expected a whole number >= 1, got '0'"), never
# with CLI11's own validators, whose messages print the type's whole range.
CLI11_VALIDATOR = re.compile(r"\bCLI::(PositiveNumber|NonNegativeNumber|Range|Bound|Number)\b")
INSTALLED = ["models", "controllers", "simulation", "formats", "tuning/gains",
             "tuning/identification"]

# formtune/tuning/<part>/ names the part; every other prefix is one folder.
INCLUDE = re.compile(r"#\s*include\s*\"formtune/([a-z_]+(?:/(?:gains|identification))?)/")


def check(root):
    problems = []
    for folder, layer in FOLDERS.items():
        base = root / folder
        if not base.is_dir():
            continue
        for path in sorted(base.rglob("*")):
            if path.suffix not in (".hpp", ".cpp", ".ipp", ".in") or not path.is_file():
                continue
            # A sub-folder that is a layer of its own is checked as that layer.
            rel = path.relative_to(root).as_posix()
            owner = max((f for f in FOLDERS if rel.startswith(f + "/")), key=len)
            if owner != folder:
                continue
            allowed = set(ALLOWED[layer]) | {layer}
            for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
                code = line.split("//", 1)[0]
                m = INCLUDE.search(code)
                if m and m.group(1) not in allowed:
                    problems.append(f"{rel}:{number}: the {layer} layer includes "
                                    f"formtune/{m.group(1)}/ (it may include: "
                                    f"{', '.join(sorted(allowed))})")
                if layer in NUMERIC and FORMAT_HEADERS.search(code):
                    problems.append(f"{rel}:{number}: the numeric {layer} layer includes a "
                                    f"file-format library ({code.strip()})")
                public = (layer in INSTALLED and path.suffix == ".hpp"
                          and "/detail/" not in rel)
                if public and (INTERNAL_INCLUDE.search(code) or SUNDIALS_INCLUDE.search(code)
                               or (CERES_INCLUDE.search(code)
                                   and layer != "tuning/identification")):
                    problems.append(f"{rel}:{number}: the public header includes what its "
                                    f"target does not link publicly ({code.strip()}); "
                                    f"move it to detail/ or drop the include")
                if layer == "cli" and CLI11_VALIDATOR.search(code):
                    problems.append(f"{rel}:{number}: an option checked by CLI11's validator "
                                    f"({code.strip()}); use cli/option_checks.hpp")
                if layer not in ("cli", "python") and PRINTS.search(code):
                    problems.append(f"{rel}:{number}: the {layer} library prints or exits "
                                    f"({code.strip()})")
    return problems


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent.parent)
    problems = check(root.resolve())
    for p in problems:
        print(p)
    if problems:
        print(f"check_layers: {len(problems)} violations of docs/architecture.md")
        return 1
    print("check_layers: every include follows docs/architecture.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
