#!/usr/bin/python3
"""Regenerates (or checks) every example block of README.md and docs/*.md.

An example block is an HTML comment naming the command, followed at once by a
fenced code block holding `$ COMMAND` and what the command printed:

    <!-- example: formtune simulate paper-exp2 --controller pd-di -->
    ```
    $ formtune simulate paper-exp2 --controller pd-di
    ...
    ```

Options after the command, separated by " ;; ":
    stderr             also show what the command wrote on stderr (after stdout)
    status N           the exit status the command must end with (default 0)
    head N / tail N    keep the first / last N lines, with a "…" line for the rest
    keep REGEX         keep only the lines matching REGEX, "…" for each gap
    shown CMD          the command line shown after "$ " (default: the command)
    then CMD           a further command, run after the previous one succeeded in
                       the same directory and shown as its own `$ CMD` line
                       followed by its output; the options stderr, status, head,
                       tail, keep and shown after it are its own (repeatable)
    mask REGEX         parts that change from run to run (timings): compared as
                       equal in --check; when regenerating, a block that differs
                       only there is kept as committed (for the whole block)
    cwd DIR            run every command of the block in DIR: relative to the
                       repository (default the root), or an absolute directory,
                       created if missing (e.g. /tmp/formtune-docs/NAME)

`formtune` at the start of a command (and of each `then` command) is the
program of the build tree (FORMTUNE_PROGRAM, default build/formtune). Commands
run through `bash -c` with FORMTUNE_PROGRAM (absolute) and FORMTUNE_SOURCE_DIR
(the repository root) in the environment, so a command run elsewhere can call
"$FORMTUNE_PROGRAM" later on its line and read "$FORMTUNE_SOURCE_DIR/data/…"
(with `shown` saying `data/…`). Commands must write their outputs outside the
source tree (a /tmp cwd) or to git-ignored paths: --check fails when
`git status` changed. A block whose commands need files of another block makes
them itself (a setup prefix hidden by `shown`), so blocks do not depend on
their order.

Usage:
    scripts/doc_examples.py            rewrite the blocks in place
    scripts/doc_examples.py --check    exit 1 and print a diff when a block is stale
    scripts/doc_examples.py --list     print the commands
"""
import argparse
import difflib
import os
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
MARK = re.compile(r"^<!-- example: (.*?) -->\s*$")
MAX_SECONDS = 600  # a bound per command, so a broken example cannot hang the check


def doc_files():
    files = [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))
    return [f for f in files if f.exists()]


def new_step(command):
    return {"command": command, "stderr": False, "status": 0, "head": None, "tail": None,
            "keep": None, "shown": None}


def parse_options(spec):
    parts = [p.strip() for p in spec.split(" ;; ")]
    opts = {"command": parts[0], "mask": [], "cwd": ".", "steps": [new_step(parts[0])]}
    for p in parts[1:]:
        key, _, value = p.partition(" ")
        step = opts["steps"][-1]
        if key == "then":
            opts["steps"].append(new_step(value))
        elif key == "stderr":
            step["stderr"] = True
        elif key in ("status", "head", "tail"):
            step[key] = int(value)
        elif key == "keep":
            step["keep"] = re.compile(value)
        elif key == "shown":
            step["shown"] = value
        elif key == "mask":
            opts["mask"].append(re.compile(value))
        elif key == "cwd":
            opts["cwd"] = value
        else:
            raise SystemExit(f"doc_examples: unknown option '{key}' in: {spec}")
    return opts


def run_step(step, program, cwd):
    command = step["command"]
    if command.startswith("formtune "):
        command = f"{program} {command[len('formtune '):]}"
    proc = subprocess.run(["bash", "-c", command], cwd=cwd, capture_output=True,
                          text=True, timeout=MAX_SECONDS,
                          env=dict(os.environ, LC_ALL="C", COLUMNS="100",
                                   FORMTUNE_PROGRAM=program, FORMTUNE_SOURCE_DIR=str(ROOT)))
    if proc.returncode != step["status"]:
        raise SystemExit(f"doc_examples: `{step['command']}` exited {proc.returncode}, "
                         f"expected {step['status']}:\n{proc.stderr[-2000:]}")
    text = proc.stdout + (proc.stderr if step["stderr"] else "")
    lines = text.rstrip("\n").split("\n") if text.strip() else []
    if step["keep"] is not None:
        kept, gap = [], False
        for line in lines:
            if step["keep"].search(line):
                if gap and kept:
                    kept.append("…")
                kept.append(line)
                gap = False
            else:
                gap = True
        lines = kept
    if step["head"] is not None and len(lines) > step["head"]:
        lines = lines[: step["head"]] + ["…"]
    if step["tail"] is not None and len(lines) > step["tail"]:
        lines = ["…"] + lines[-step["tail"]:]
    shown = step["shown"] or step["command"]
    return [f"$ {shown}"] + lines


def run(opts, program):
    cwd = pathlib.Path(opts["cwd"])
    if cwd.is_absolute():
        cwd.mkdir(parents=True, exist_ok=True)
    else:
        cwd = ROOT / cwd
    out = []
    for step in opts["steps"]:
        out += run_step(step, program, cwd)
    return out


def masked(lines, masks):
    out = []
    for line in lines:
        for m in masks:
            line = m.sub("<masked>", line)
        out.append(line)
    return out


def process(path, program, check, listing):
    lines = path.read_text().split("\n")
    out, i, stale = [], 0, []
    while i < len(lines):
        m = MARK.match(lines[i])
        out.append(lines[i])
        i += 1
        if not m:
            continue
        opts = parse_options(m.group(1))
        if listing:
            for step in opts["steps"]:
                print(f"{path.relative_to(ROOT)}: {step['command']}")
        if i >= len(lines) or not lines[i].startswith("```"):
            raise SystemExit(f"doc_examples: {path.relative_to(ROOT)}:{i}: the example comment "
                             "must be followed by a fenced code block")
        fence = lines[i]
        j = i + 1
        while j < len(lines) and lines[j] != "```":
            j += 1
        if j == len(lines):
            raise SystemExit(f"doc_examples: {path.relative_to(ROOT)}:{i + 1}: unclosed code block")
        old = lines[i + 1:j]
        if listing:
            new = old
        else:
            new = run(opts, program)
            if masked(old, opts["mask"]) != masked(new, opts["mask"]):
                stale.append((opts["command"], old, new))
            else:
                new = old  # equal but for the masked parts: no churn
        out.append(fence)
        out.extend(old if (check or listing) else new)
        out.append("```")
        i = j + 1
    if not check and not listing:
        text = "\n".join(out)
        if text != path.read_text():
            tmp = path.with_suffix(path.suffix + ".tmp")
            tmp.write_text(text)
            os.replace(tmp, path)
    return stale


def git_status():
    proc = subprocess.run(["git", "status", "--porcelain", "--untracked-files=all"], cwd=ROOT,
                          capture_output=True, text=True)
    return proc.stdout if proc.returncode == 0 else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="fail when a block differs")
    ap.add_argument("--list", action="store_true", help="list the example commands")
    ap.add_argument("files", nargs="*", help="markdown files (default README.md docs/*.md)")
    args = ap.parse_args()
    program = os.path.abspath(os.environ.get("FORMTUNE_PROGRAM", str(ROOT / "build" / "formtune")))
    files = [pathlib.Path(f).resolve() for f in args.files] or doc_files()
    before = git_status()
    failures = 0
    for f in files:
        for command, old, new in process(f, program, args.check, args.list):
            if not args.check:
                print(f"{f.relative_to(ROOT)}: regenerated `{command}`")
                continue
            failures += 1
            print(f"{f.relative_to(ROOT)}: stale example `{command}`:")
            sys.stdout.writelines(difflib.unified_diff(
                [l + "\n" for l in old], [l + "\n" for l in new], "committed", "printed now"))
    after = git_status()
    if args.check and before is not None and after != before:
        failures += 1
        print("the examples changed `git status` (write outputs outside the tree or to ignored paths):")
        print(after)
    if failures:
        print(f"{failures} stale example block(s); run scripts/doc_examples.py to regenerate")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
