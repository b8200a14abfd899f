#!/usr/bin/env python3
"""Run every command the docs show, as written: README.md and docs/*.md.

    python3 scripts/doc_commands.py [FILE.md ...]      (from anywhere; default: every doc)

scripts/test.sh calls it after the Rust and Python tests, with the Python package's virtual
environment (python/.venv) first on PATH. For each Markdown file, in a fresh temporary
directory, in the order of the file:

* ```sh and ```bash blocks run with bash, one script per block (``set -o pipefail``, stdin
  from /dev/null), continuing after a failure so that one run names every failing command;
  ```console blocks run their ``$ `` lines the same way. Files a block writes (a heredoc's
  hills.json) are there for the blocks after it.
* ```python blocks run in one interpreter per file, one namespace, in order (a tutorial's
  later blocks use the names of its earlier ones), with tracebacks naming the doc's lines.
* ```json blocks that are recipes (an object with "kind") must compile: Field.from_recipe.

A command that exits non-zero fails the run, named by file, line and command text, with the
end of the block's output.

Substitutions (the docs are written for a user's shell):
* ``cargo run --release -p noisefield-cli --`` (and without ``--release``) becomes
  ``noisefield``, and ``noisefield`` is the debug binary that ``cargo test --workspace`` in
  scripts/test.sh has just built (target/debug/noisefield, or $NOISEFIELD_BIN): a release build
  would cost minutes on a 2-core machine for the same program, and the commands are small.
* ``python``/``python3`` are the first on PATH (scripts/test.sh puts python/.venv/bin there,
  where the package is installed).

Marking a command that cannot run in a test (keep these rare, each with its reason), in an HTML
comment on the lines just before the block (several may stack):
* ``<!-- doc-test: skip (REASON) -->``: the whole block is not run.
* ``<!-- doc-test: skip "TEXT" (REASON) -->``: the block's commands containing TEXT are not run.
* ``<!-- doc-test: needs PROGRAM "TEXT" -->``: the commands containing TEXT run only where
  PROGRAM is on PATH (ffmpeg), and are reported as skipped elsewhere.
Every skipped command is listed in the output with its reason.
"""

from __future__ import annotations

import json
import os
import re
import select
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent
SHELL_LANGS = ("sh", "bash", "shell", "console")
BLOCK_TIMEOUT_S = 300
CARGO_RUN = re.compile(r"cargo run (?:--release )?-p noisefield-cli --(?= |$)")
MARKER = re.compile(r"<!--\s*doc-test:\s*(.*?)\s*-->")
SKIP_BLOCK = re.compile(r"^skip\s+\((.+)\)$")
SKIP_LINES = re.compile(r'^skip\s+"([^"]+)"\s+\((.+)\)$')
NEEDS = re.compile(r'^needs\s+(\S+)\s+"([^"]+)"$')


@dataclass
class Block:
    doc: Path
    lang: str
    line: int  # the line of the first code line (1-based)
    lines: list[str]
    skip: str | None = None  # reason the whole block is skipped
    skip_lines: list[tuple[str, str]] = field(default_factory=list)  # (text, reason)
    needs: list[tuple[str, str]] = field(default_factory=list)  # (program, text)


def rel(p: Path) -> str:
    try:
        return str(p.relative_to(REPO))
    except ValueError:
        return str(p)


def parse(doc: Path) -> list[Block]:
    """The fenced code blocks of a Markdown file, with the doc-test markers before each."""
    text = doc.read_text(encoding="utf-8").splitlines()
    blocks: list[Block] = []
    pending: list[tuple[int, str]] = []
    i = 0
    while i < len(text):
        line = text[i]
        m = re.match(r"^(\s*)(```+|~~~+)\s*([\w+-]*)", line)
        if m is None:
            for mm in MARKER.finditer(line):
                pending.append((i + 1, mm.group(1)))
            if line.strip() and not MARKER.fullmatch(line.strip()):
                pending = []  # a marker belongs to the block right after it
            i += 1
            continue
        indent, fence, lang = m.group(1), m.group(2), m.group(3).lower()
        body: list[str] = []
        i += 1
        start = i + 1
        while i < len(text) and not text[i].strip().startswith(fence):
            body.append(text[i][len(indent) :] if text[i].startswith(indent) else text[i])
            i += 1
        i += 1
        b = Block(doc, lang, start, body)
        for at, spec in pending:
            if mm2 := SKIP_BLOCK.match(spec):
                b.skip = mm2.group(1)
            elif mm2 := SKIP_LINES.match(spec):
                b.skip_lines.append((mm2.group(1), mm2.group(2)))
            elif mm2 := NEEDS.match(spec):
                b.needs.append((mm2.group(1), mm2.group(2)))
            else:
                raise SystemExit(f"{rel(doc)}:{at}: unknown doc-test marker {spec!r}")
        pending = []
        blocks.append(b)
    return blocks


@dataclass
class Report:
    failures: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    commands: int = 0


def shell_lines(b: Block) -> list[tuple[int, str]]:
    """(doc line, text) of the block's script: console blocks keep their `$ ` commands (and
    `> ` continuations), shell blocks every line."""
    out: list[tuple[int, str]] = []
    if b.lang != "console":
        return [(b.line + k, t) for k, t in enumerate(b.lines)]
    cont = False
    for k, t in enumerate(b.lines):
        if t.startswith("$ ") or (cont and t.startswith("> ")):
            out.append((b.line + k, t[2:]))
            cont = t.rstrip().endswith("\\")
        else:
            cont = False
    return out


def commands(lines: list[tuple[int, str]]) -> list[tuple[int, int, str]]:
    """(first index, last index, text) of each command: backslash continuations joined."""
    out = []
    k = 0
    while k < len(lines):
        j = k
        while lines[j][1].rstrip().endswith("\\") and j + 1 < len(lines):
            j += 1
        out.append((k, j, " ".join(t.rstrip(" \\") for _, t in lines[k : j + 1])))
        k = j + 1
    return out


def run_shell(b: Block, cwd: Path, env: dict[str, str], rep: Report) -> None:
    lines = shell_lines(b)
    script = [t for _, t in lines]
    for first, last, cmd in commands(lines):
        why = next((r for s, r in b.skip_lines if s in cmd), None)
        for prog, s in b.needs:
            if s in cmd and shutil.which(prog, path=env["PATH"]) is None:
                why = f"needs {prog}, not on PATH"
        if why is not None:
            for k in range(first, last + 1):
                script[k] = ":" if k == first else ""
            rep.skipped.append(f"{rel(b.doc)}:{lines[first][0]}: {cmd.strip()}  ({why})")
        elif cmd.strip() and not cmd.lstrip().startswith("#"):
            rep.commands += 1
        for k in range(first, last + 1):
            script[k] = CARGO_RUN.sub("noisefield", script[k])
    with tempfile.TemporaryDirectory(prefix="doc-test-log-") as logdir:
        fails = Path(logdir) / "failed"
        # One preamble line, so that the script's line n + 1 is the block's line n.
        pre = (
            "set -o pipefail; exec 3>>"
            + shlex_quote(str(fails))
            + '; trap \'rc=$?; printf "%s %s %s\\n" "$LINENO" "$rc" "$BASH_COMMAND" >&3\' ERR'
        )
        src = "\n".join([pre, *script]) + "\n"
        try:
            p = subprocess.run(
                ["bash", "-c", src, "doc-test"],
                cwd=cwd,
                env=env,
                stdin=subprocess.DEVNULL,
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
                timeout=BLOCK_TIMEOUT_S,
            )
            out = p.stdout.decode(errors="replace")
        except subprocess.TimeoutExpired as e:
            out = (e.stdout or b"").decode(errors="replace")
            rep.failures.append(
                f"{rel(b.doc)}:{b.line}: the block ran past {BLOCK_TIMEOUT_S} s\n{tail(out)}"
            )
            return
        failed = []
        for rec in fails.read_text().splitlines():
            n, rc, what = [*rec.split(" ", 2), "", ""][:3]
            k = min(max(int(n) - 2, 0), len(lines) - 1)  # the script's line n is lines[n - 2]
            text = next(c for f, la, c in commands(lines) if f <= k <= la)
            failed.append(
                f"{rel(b.doc)}:{lines[k][0]}: exit {rc}: {text.strip()}\n    (ran: {what})"
            )
        if failed:
            rep.failures.append("\n".join(failed) + f"\n  the block's output (end):\n{tail(out)}")


def shlex_quote(s: str) -> str:
    return "'" + s.replace("'", "'\\''") + "'"


def tail(out: str, n: int = 15) -> str:
    lines = out.rstrip().splitlines()[-n:]
    return "\n".join("    | " + t for t in lines) if lines else "    | (no output)"


# The Python side: one interpreter per doc, fed blocks as JSON lines on stdin; it answers one
# JSON line per block on its real stdout (the blocks' own prints go to stderr).
PY_RUNNER = r"""
import contextlib, json, sys, traceback
real = sys.stdout
ns = {"__name__": "__doc_test__"}
for req in sys.stdin:
    b = json.loads(req)
    code = "\n" * (b["line"] - 1) + b["code"]
    res = {"ok": True}
    try:
        with contextlib.redirect_stdout(sys.stderr):
            if b["kind"] == "recipe":
                import noisefield
                noisefield.Field.from_recipe(b["code"])
            else:
                exec(compile(code, b["file"], "exec"), ns)
    except BaseException as e:
        tb = traceback.extract_tb(e.__traceback__)
        here = [f for f in tb if f.filename == b["file"]]
        line = here[-1].lineno if here else b["line"]
        shown = [f for f in tb if f.filename != "<string>"][-4:]
        res = {"ok": False, "line": line, "error": "".join(
            traceback.format_exception_only(type(e), e)).strip(),
            "trace": "".join(traceback.format_list(shown))}
    real.write(json.dumps(res) + "\n")
    real.flush()
"""


class PyRunner:
    def __init__(self, cwd: Path, env: dict[str, str]) -> None:
        self.log = tempfile.TemporaryFile()  # noqa: SIM115 (closed in close())
        py = shutil.which("python3", path=env["PATH"]) or sys.executable
        self.p = subprocess.Popen(
            [py, "-c", PY_RUNNER],
            cwd=cwd,
            env=env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self.log,
            text=True,
        )

    def run(self, b: Block, kind: str, rep: Report) -> None:
        assert self.p.stdin is not None and self.p.stdout is not None
        req = {"file": str(b.doc), "line": b.line, "code": "\n".join(b.lines), "kind": kind}
        self.p.stdin.write(json.dumps(req) + "\n")
        self.p.stdin.flush()
        res: dict[str, Any]
        ready, _, _ = select.select([self.p.stdout], [], [], BLOCK_TIMEOUT_S)
        if not ready:
            self.p.kill()
            res = {"ok": False, "line": b.line, "error": f"ran past {BLOCK_TIMEOUT_S} s"}
        else:
            answer = self.p.stdout.readline()
            res = json.loads(answer) if answer else {"ok": False, "line": b.line, "error": "died"}
        rep.commands += 1
        if not res["ok"]:
            n = int(res["line"])
            src = b.doc.read_text(encoding="utf-8").splitlines()[n - 1].strip()
            self.log.seek(0)
            out = self.log.read().decode(errors="replace")
            rep.failures.append(
                f"{rel(b.doc)}:{n}: {res['error']}: {src}\n{res.get('trace', '')}{tail(out)}"
            )

    def close(self) -> None:
        if self.p.poll() is None and self.p.stdin:
            self.p.stdin.close()
        try:
            self.p.wait(timeout=60)
        except subprocess.TimeoutExpired:
            self.p.kill()
        self.log.close()


def environment(bindir: Path) -> dict[str, str]:
    exe = Path(
        os.environ.get("NOISEFIELD_BIN")
        or Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target")) / "debug" / "noisefield"
    )
    if not exe.is_absolute():
        exe = REPO / exe
    if not exe.is_file():
        raise SystemExit(
            f"doc_commands.py: no noisefield binary at {exe}: run `cargo test --workspace` (or "
            "`cargo build -p noisefield-cli`) first, or set NOISEFIELD_BIN"
        )
    (bindir / "noisefield").symlink_to(exe)
    env = {k: v for k, v in os.environ.items() if not k.startswith("NOISEFIELD_")}
    env["PATH"] = f"{bindir}{os.pathsep}{env.get('PATH', '')}"
    env["NO_COLOR"] = "1"
    env.pop("DISPLAY", None)
    return env


def run_doc(doc: Path, env: dict[str, str], rep: Report) -> None:
    blocks = [b for b in parse(doc) if b.lang in (*SHELL_LANGS, "python", "py", "json")]
    if not blocks:
        return
    t0 = time.monotonic()
    before = (len(rep.failures), rep.commands)
    with tempfile.TemporaryDirectory(prefix=f"doc-test-{doc.stem}-") as tmp:
        cwd = Path(tmp)
        py: PyRunner | None = None
        try:
            for b in blocks:
                if b.skip is not None:
                    rep.skipped.append(f"{rel(b.doc)}:{b.line}: the {b.lang} block ({b.skip})")
                    continue
                if b.lang in SHELL_LANGS:
                    run_shell(b, cwd, env, rep)
                    continue
                kind = "python"
                if b.lang == "json":
                    try:
                        value = json.loads("\n".join(b.lines))
                    except ValueError:
                        continue
                    if not (isinstance(value, dict) and "kind" in value):
                        continue
                    kind = "recipe"
                if py is None:
                    py = PyRunner(cwd, env)
                py.run(b, kind, rep)
        finally:
            if py is not None:
                py.close()
    n_fail = len(rep.failures) - before[0]
    state = "ok" if n_fail == 0 else f"{n_fail} FAILED"
    took = time.monotonic() - t0
    print(f"  {rel(doc)}: {rep.commands - before[1]} commands, {took:.1f} s: {state}", flush=True)


def main(argv: list[str]) -> int:
    docs = [Path(a).resolve() for a in argv]
    docs = docs or [REPO / "README.md", *sorted(REPO.glob("docs/*.md"))]
    rep = Report()
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="doc-test-bin-") as bindir:
        env = environment(Path(bindir))
        for doc in docs:
            run_doc(doc, env, rep)
    for s in rep.skipped:
        print(f"  skipped: {s}")
    if rep.failures:
        print(f"\n{len(rep.failures)} documented command(s) failed:", file=sys.stderr)
        for f in rep.failures:
            print(f, file=sys.stderr)
        return 1
    print(f"  all {rep.commands} documented commands ran ({time.monotonic() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
