"""Run mutmut on a fixed sample of the mutants and tabulate the results per package.

    python tests/mutation/mutmut_sample.py run [--every N]      # mutmut run on 1 mutant in N
    python tests/mutation/mutmut_sample.py report [--every N] [--survivors]

The whole run (about 6,900 mutants) takes hours on one core; a sample of one mutant in N,
chosen by a hash of its name, gives the same score within a few percent (docs/mutation.md).
The choice depends only on the name, so every run and every machine tests the same mutants,
and `--every 1` is the whole run. Run from the repository root (mutmut reads pyproject.toml).
Not part of the test suite.

Each run's kills are kept in .mutants/kills.json with a hash of their source file: adding
tests cannot un-kill a mutant, but changing mutmut's test selection makes it forget every
verdict, so a later run tests only the mutants not yet killed, and the report counts the kept
kills. Delete .mutants/ after removing or weakening a test.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tomllib
from collections import Counter
from pathlib import Path

# mutmut's folder, as pyproject.toml names it ([tool.mutmut] mutants_dir).
MUTANTS = Path(tomllib.loads(Path("pyproject.toml").read_text(encoding="utf-8"))
               .get("tool", {}).get("mutmut", {}).get("mutants_dir", "mutants"))
KILLS = MUTANTS / "kills.json"
# The packages quoted in docs/mutation.md, by the prefix of their mutant names.
PACKAGES = (("model core", "tamwg_mj.model."), ("perception", "perception."),
            ("controllers", "controllers."))
COLUMNS = ("killed", "survived", "timeout", "suspicious", "no tests", "not checked")
# A cheap mutant whose run makes mutmut generate every mutant (and collect its stats).
SEED_MUTANT = "controllers.pd.x*__mutmut_1"


def _metas() -> dict[Path, dict[str, int | None]]:
    """Per source file (its path in the tree), its mutants' exit codes (None: not run yet)."""
    return {meta.relative_to(MUTANTS).with_suffix(""):
            json.loads(meta.read_text(encoding="utf-8"))["exit_code_by_key"]
            for meta in sorted(MUTANTS.rglob("*.py.meta"))}


def exit_codes() -> dict[str, int | None]:
    """Every generated mutant's name and mutmut's exit code for it."""
    return {n: c for codes in _metas().values() for n, c in codes.items()}


def sources() -> dict[str, str]:
    """Every mutant's name and a hash of the source file it was made from."""
    out: dict[str, str] = {}
    for path, codes in _metas().items():
        digest = hashlib.sha1(path.read_bytes()).hexdigest() if path.is_file() else ""
        out.update(dict.fromkeys(codes, digest))
    return out


def in_sample(name: str, every: int) -> bool:
    # A hash, not the mutant's number: every function is sampled, small ones too.
    return int(hashlib.sha1(name.encode()).hexdigest(), 16) % every == 0


def status(code: int | None) -> str:
    from mutmut.stats import status_by_exit_code   # mutmut's own reading of its exit codes

    name = status_by_exit_code[code]
    return {"segfault": "suspicious", "check was interrupted by user": "not checked"}.get(name, name)


def kept_kills() -> set[str]:
    """Mutants killed by an earlier run whose source file is unchanged since."""
    if not KILLS.is_file():
        return set()
    kills: dict[str, str] = json.loads(KILLS.read_text(encoding="utf-8"))
    now = sources()
    return {n for n, h in kills.items() if now.get(n) == h}


def keep_kills() -> None:
    now = sources()
    kills = {n: now[n] for n in kept_kills()}
    kills.update({n: now[n] for n, c in exit_codes().items() if status(c) == "killed"})
    tmp = KILLS.with_suffix(".tmp")
    tmp.write_text(json.dumps(kills, indent=0, sort_keys=True), encoding="utf-8")
    os.replace(tmp, KILLS)


def package(name: str) -> str:
    return next(label for label, prefix in PACKAGES if name.startswith(prefix))


def run(every: int) -> int:
    mutmut = [str(Path(sys.executable).with_name("mutmut")), "run", "--max-children", "1"]
    if not exit_codes():
        subprocess.run(mutmut + [SEED_MUTANT], check=True)
    done = kept_kills()
    sample = [n for n in exit_codes() if in_sample(n, every)]
    names = sorted(n for n in sample if n not in done)
    print(f"{len(sample)} mutants in the sample (1 in {every}), {len(sample) - len(names)} "
          "killed by an earlier run", flush=True)
    if not names:
        return 0
    rc = subprocess.run(mutmut + names).returncode
    keep_kills()
    return rc


def report(every: int, survivors: bool) -> None:
    codes = {n: c for n, c in exit_codes().items() if in_sample(n, every)}
    done = kept_kills()
    verdict = {n: "killed" if n in done else status(c) for n, c in codes.items()}
    counts: dict[str, Counter[str]] = {label: Counter() for label, _ in PACKAGES}
    for name, v in verdict.items():
        counts[package(name)][v] += 1
    print("| package | mutants | " + " | ".join(COLUMNS) + " | score |")
    print("|---" * (len(COLUMNS) + 3) + "|")
    for label, c in counts.items():
        total = sum(c.values())
        score = f"{100 * c['killed'] / total:.1f}%" if total else "-"
        print(f"| {label} | {total} | " + " | ".join(str(c[k]) for k in COLUMNS) + f" | {score} |")
    if survivors:
        for name, v in sorted(verdict.items()):
            if v not in ("killed", "not checked"):
                print(v, name)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("command", choices=("run", "report"))
    ap.add_argument("--every", type=int, default=20, help="sample 1 mutant in N (1: all)")
    ap.add_argument("--survivors", action="store_true", help="list the mutants not killed")
    args = ap.parse_args(argv)
    if args.command == "run":
        return run(args.every)
    report(args.every, args.survivors)
    return 0


if __name__ == "__main__":
    sys.exit(main())
