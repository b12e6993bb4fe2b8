"""Cold start of `matc build` and `matc check` as whole processes (a benchmark, not a test).

    .venv/bin/python bench/cold_start.py                  # basic.mat, 9 rounds, both bytecode modes
    .venv/bin/python bench/cold_start.py --rounds 15 --example examples/masks.mat
    .venv/bin/python bench/cold_start.py --bytecode cached  # only the installed-package case

Each round runs `python -c pass`, `matc build EXAMPLE -o DIR` and `matc check
EXAMPLE` once each, in a rotating order (interleaved, so a busy moment of the
machine falls on every command alike); the table gives each command's median
wall time and its ratio to `python -c pass`, and the same of its CPU time
(user + system), which a machine shared with other work disturbs less.
Target (issue 16): build and check within 3x of `python -c pass`, judged
with bytecode ("cached"), which is what an installed package has.

Two bytecode modes, because this checkout's environment may set
PYTHONDONTWRITEBYTECODE=1: "configured" runs with the environment as it is
(then every matc module is compiled from source at each start); "cached" drops
that variable and points PYTHONPYCACHEPREFIX at a temporary folder warmed by
one untimed run of each command. Last, the build command's `-X importtime`:
the modules with the largest cumulative and own import times, and whether a
module that a build should not need was loaded.

`--base TREE` also runs another checkout's build and check (a worktree of an
earlier commit: its compiler, grammar and lsp folders on PYTHONPATH, which
come before the virtual environment's own paths), interleaved in the same
rounds, so a busy machine weighs on both alike.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGET_RATIO = 3.0
# What `matc build`/`check` of a plain material should never load (issue 16).
HEAVY = ("numpy", "lark", "PIL", "graphviz", "moderngl", "pygls", "lsprotocol", "matc_lsp")


@dataclass(frozen=True)
class Command:
    label: str
    argv: tuple[str, ...]
    path: str | None = None  # PYTHONPATH to run with (another tree's folders)


def matc_argv(python: str) -> tuple[str, ...]:
    """The `matc` console script beside the interpreter (what a user runs),
    else `python -m matc`."""
    script = Path(python).parent / "matc"
    return (python, str(script)) if script.exists() else (python, "-m", "matc")


def tree_path(tree: str) -> str:
    """PYTHONPATH that runs another checkout's compiler, grammar and lsp."""
    return os.pathsep.join(str(Path(tree) / part) for part in ("compiler", "grammar", "lsp"))


def commands(python: str, example: str, out_dir: str, base: str | None) -> list[Command]:
    matc = matc_argv(python)
    trees = [("", None)] + ([(" (base)", tree_path(base))] if base else [])
    cmds = [Command("python -c pass", (python, "-c", "pass"))]
    for suffix, path in trees:
        build = (*matc, "build", example, "-o", out_dir)
        cmds.append(Command(f"matc build {example}{suffix}", build, path))
        cmds.append(Command(f"matc check {example}{suffix}", (*matc, "check", example), path))
    return cmds


@dataclass(frozen=True)
class Sample:
    wall: float  # seconds, start to exit
    cpu: float  # the process's user + system seconds: steadier on a busy machine


def run_once(command: Command, env: Mapping[str, str]) -> Sample:
    env = dict(env) if command.path is None else {**env, "PYTHONPATH": command.path}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(command.argv, env=env, capture_output=True, check=False)
    elapsed = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command.argv)} failed:\n{done.stderr.decode()}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return Sample(elapsed, cpu)


def interleaved(cmds: Sequence[Command], env: Mapping[str, str], rounds: int) -> list[list[Sample]]:
    times: list[list[Sample]] = [[] for _ in cmds]
    for r in range(rounds):
        for k in range(len(cmds)):
            i = (k + r) % len(cmds)  # rotate the order each round
            times[i].append(run_once(cmds[i], env))
    return times


def print_table(title: str, cmds: Sequence[Command], times: Sequence[list[Sample]]) -> None:
    wall0 = statistics.median(s.wall for s in times[0])
    cpu0 = statistics.median(s.cpu for s in times[0])
    print(f"\n{title} ({len(times[0])} interleaved rounds; ms; the target is on wall time)")
    print(f"  {'command':<40} {'wall':>8} {'min':>8} {'ratio':>7} {'cpu':>8} {'ratio':>7}")
    for command, samples in zip(cmds, times, strict=True):
        wall = statistics.median(s.wall for s in samples)
        cpu = statistics.median(s.cpu for s in samples)
        ratio = wall / wall0
        verdict = "" if command is cmds[0] else ("  PASS" if ratio <= TARGET_RATIO else "  FAIL")
        print(
            f"  {command.label:<40} {wall * 1e3:8.1f} {min(s.wall for s in samples) * 1e3:8.1f}"
            f" {ratio:6.2f}x {cpu * 1e3:8.1f} {cpu / cpu0:6.2f}x{verdict}"
        )


def environments(mode: str, cache_dir: str) -> dict[str, dict[str, str]]:
    configured = dict(os.environ)
    cached = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    cached["PYTHONPYCACHEPREFIX"] = cache_dir
    chosen = {"configured": configured, "cached": cached}
    return chosen if mode == "both" else {mode: chosen[mode]}


def importtime(command: Command, env: Mapping[str, str]) -> list[tuple[int, int, str]]:
    """(own µs, cumulative µs, module) of every import the command made."""
    argv = (command.argv[0], "-X", "importtime", *command.argv[1:])
    env = dict(env) if command.path is None else {**env, "PYTHONPATH": command.path}
    done = subprocess.run(argv, env=env, capture_output=True, text=True, check=False)
    rows = []
    for line in done.stderr.splitlines():
        if not line.startswith("import time:") or "self [us]" in line:
            continue
        own, cumulative, name = line.removeprefix("import time:").split("|")
        rows.append((int(own), int(cumulative), name.rstrip()))
    return rows


def print_importtime(command: Command, env: Mapping[str, str], top: int) -> None:
    rows = importtime(command, env)
    print(f"\n-X importtime of `{command.label}` ({len(rows)} modules; ms)")
    print("  largest cumulative:")
    for own, cumulative, name in sorted(rows, key=lambda r: -r[1])[:top]:
        print(f"    {cumulative / 1e3:7.1f} {own / 1e3:7.1f}  {name}")
    print("  largest own time:")
    for own, _, name in sorted(rows, key=lambda r: -r[0])[:top]:
        print(f"    {own / 1e3:7.1f}  {name.strip()}")
    loaded = sorted({n.strip().split(".")[0] for _, _, n in rows} & set(HEAVY))
    print(f"  loaded of {', '.join(HEAVY)}: {', '.join(loaded) or 'none'}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--example", default="examples/basic.mat")
    parser.add_argument("--rounds", type=int, default=9, help="at least 7")
    parser.add_argument("--bytecode", choices=("configured", "cached", "both"), default="both")
    parser.add_argument("--top", type=int, default=15, help="importtime rows to print")
    parser.add_argument("--python", default=sys.executable)
    parser.add_argument("--base", metavar="TREE", help="also time this checkout, interleaved")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="matc-cold-") as scratch:
        cmds = commands(args.python, args.example, str(Path(scratch) / "out"), args.base)
        envs = environments(args.bytecode, str(Path(scratch) / "pycache"))
        for mode, env in envs.items():
            for command in cmds:  # warm: the OS's file cache, and the bytecode if cached
                run_once(command, env)
            print_table(f"bytecode {mode}", cmds, interleaved(cmds, env, args.rounds))
        last = list(envs)[-1]
        for command in cmds[1::2]:  # each tree's build
            print_importtime(command, envs[last], args.top)
        print(f"  (bytecode {last})")


if __name__ == "__main__":
    os.chdir(ROOT)
    main()
