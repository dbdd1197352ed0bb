"""Summary of a fuzz campaign's findings folder (FUZZ_FINDINGS=DIR, see docs/testing.md).

    python tests/fuzz/summarise.py robot_file DIR     # or: cli DIR

Prints, for each broken property: how many inputs broke it during the campaign
(DIR/findings.jsonl), and its smallest kept input replayed through the current checks (so a
fixed bug shows as "passes now"), decoded: the robot file's text, or the CLI's argv.
"""

from __future__ import annotations

import collections
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))


def main(argv: list[str]) -> int:
    if len(argv) != 2 or argv[0] not in ("robot_file", "cli"):
        print(__doc__, file=sys.stderr)
        return 2
    kind, folder = argv[0], Path(argv[1])
    import fuzz_checks

    if kind == "robot_file":
        import fuzz_robot_file as target
    else:
        import atheris

        import fuzz_cli as target
    counts = collections.Counter()
    log = folder / "findings.jsonl"
    if log.exists():
        for line in log.read_text().splitlines():
            counts[json.loads(line)["signature"]] += 1
    print(f"{sum(counts.values())} inputs broke a property, {len(counts)} signatures (as recorded)\n")
    for sig, n in counts.most_common():
        print(f"{n:7d}  {sig}")
    print("\nThe smallest input of each signature, replayed now:")
    for path in sorted(folder.glob("*.input")):
        data = path.read_bytes()
        recorded = (path.with_suffix(".txt").read_text().splitlines() or ["?"])[0]
        try:
            target.one_input(data)
            now = "passes now"
        except fuzz_checks.Violation as v:
            now = v.signature
        shown = repr(data[:160]) if kind == "robot_file" else \
            repr(target.build_argv(atheris.FuzzedDataProvider(data)))[:300]
        print(f"\n{path.name} ({len(data)} bytes)\n  recorded: {recorded}\n  now:      {now}\n  input:    {shown}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
