"""The mutation score of the physics modules, per module, and the surviving mutants (``make mutation``).

Reads what ``mutmut run`` left in ``mutants/`` (its per-module ``.meta`` files). A mutant counts
as killed when a test failed (or timed out) with it; one that no test runs ("no tests") counts
as a survivor, since nothing would catch that bug either, unless mutmut's own record
(``mutants/mutmut-stats.json``) now names tests that reach its function: that mark is left from
an earlier run and the mutant counts as not checked (a sampled run leaves such marks on the
mutants it did not draw). Equivalent mutants (the same
behaviour, such as a tolerance changed within its slack) are listed in
``benchmarks/mutation_equivalent.txt`` with the reason, one ``name  # reason`` per line, and
left out of the score. A line whose reason starts with ``OPEN:`` is a survivor that is not
equivalent (a path no test reaches yet): it stays in the score as a survivor, with its reason. Prints Markdown.
"""

from __future__ import annotations

import json
import sys
from collections import Counter, defaultdict
from pathlib import Path

from mutmut.stats import status_by_exit_code

ROOT = Path(__file__).resolve().parents[1]
KILLED = {"killed", "timeout", "caught by type check", "segfault"}
TARGET = 0.85


def _equivalent() -> dict[str, str]:
    """The listed equivalent mutants and their reasons (``OPEN:`` ones included, see _tally)."""
    path = ROOT / "benchmarks" / "mutation_equivalent.txt"
    if not path.exists():
        return {}
    out = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        name, _, reason = line.partition("#")
        if name.strip():
            out[name.strip()] = reason.strip()
    return out


def _reached() -> set[str]:
    """The functions (mutmut's mangled names) that some test reaches, from mutmut's last stats run."""
    path = ROOT / "mutants" / "mutmut-stats.json"
    if not path.exists():
        return set()
    tests = json.loads(path.read_text(encoding="utf-8")).get("tests_by_mangled_function_name", {})
    return {name for name, names in tests.items() if names}


def _tally(metas: list[Path], equivalent: dict[str, str]):
    """(counts per module, survivors per module, listed equivalents that a test killed)."""
    reached = _reached()
    counts: dict[str, Counter] = defaultdict(Counter)
    survivors: dict[str, list[str]] = defaultdict(list)
    stale: list[str] = []
    for meta in metas:
        module = str(meta.relative_to(ROOT / "mutants")).removesuffix(".meta")
        for name, code in json.loads(meta.read_text(encoding="utf-8"))["exit_code_by_key"].items():
            status = status_by_exit_code[code]
            if status == "no tests" and name.partition("__mutmut_")[0] in reached:
                status = "not checked"
            if status in KILLED:
                counts[module]["killed"] += 1
                if name in equivalent:
                    stale.append(name)  # a test tells it apart after all: it is no equivalent
            elif name in equivalent and not equivalent[name].startswith("OPEN:"):
                counts[module]["equivalent"] += 1
            elif status == "not checked":
                counts[module]["not checked"] += 1
            else:
                counts[module]["survived"] += 1
                why = equivalent.get(name, "")
                survivors[module].append(f"{name} ({status}{'; ' + why if why else ''})")
    return counts, survivors, stale


def main() -> int:
    metas = sorted((ROOT / "mutants" / "aselin").rglob("*.py.meta"))
    if not metas:
        print("no mutmut results under mutants/: run `make mutation` first", file=sys.stderr)
        return 2
    counts, survivors, stale = _tally(metas, _equivalent())
    print("# Mutation score of the physics modules\n")
    print("| module | killed | survived | equivalent | not checked | score |")
    print("| --- | --- | --- | --- | --- | --- |")
    total = Counter()
    for module, c in sorted(counts.items()):
        if not sum(c.values()):
            continue
        total.update(c)
        decided = c["killed"] + c["survived"]
        score = f"{100 * c['killed'] / decided:.1f} %" if decided else "-"
        print(f"| {module} | {c['killed']} | {c['survived']} | {c['equivalent']} | {c['not checked']} | {score} |")
    decided = total["killed"] + total["survived"]
    overall = total["killed"] / decided if decided else 0.0
    print(
        f"| **all** | {total['killed']} | {total['survived']} | {total['equivalent']} | {total['not checked']} "
        f"| **{100 * overall:.1f} %** (target {100 * TARGET:.0f} %) |"
    )
    if stale:
        print("\nListed in benchmarks/mutation_equivalent.txt but killed (remove them): " + ", ".join(stale))
    print("\n## Survivors: each mutant's changed lines (`mutmut show NAME` shows the whole diff)\n")
    for module, names in sorted(survivors.items()):
        print(f"### {module}\n")
        for name in sorted(names):
            print(f"- `{name}`")
            for line in _changed_lines(name.split(" (")[0], module):
                print(f"    `{line}`")
        print()
    return 0


def _changed_lines(name: str, module: str) -> list[str]:
    """The lines a mutant removes (-) and adds (+), stripped."""
    from mutmut.mutation.diff_apply import get_diff_for_mutant

    try:
        diff = get_diff_for_mutant(name, path=module)
    except Exception:  # a mutant mutmut can no longer read: reported by name only
        return []
    changed = [line for line in diff.splitlines() if line[:1] in "+-" and line[:3] not in ("---", "+++")]
    return [f"{line[0]} {line[1:].strip()}" for line in changed]


if __name__ == "__main__":
    sys.exit(main())
