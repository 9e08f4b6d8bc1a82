"""One compact Markdown row per setting of a `reach sweep` folder, for docs/calibration.md (v2):
means over the seeds of the three times and the trained cup hits, the world check's counts, and
in how many seeds Fig. 8's leads are both within 0.03-0.15 s, the shoulder inverts at all, and
the trial from 90/90 deg passes south of the cup. The full judgement of objective v2 is the
folder's sweep.md (`reach sweep --collect DIR`).

Usage: python3 scripts/calibration/v2_table.py SWEEP_DIR [SWEEP_DIR ...]
"""

import csv
import sys
from collections import defaultdict
from pathlib import Path

GRID_SKIP = {"seed"}


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    print("| sweep | setting | seeds | before / after 3 / trained (s) | trained cup hits | forced / need a curve | Fig. 8 leads in range | shoulder inverts | south of the cup |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for d in sys.argv[1:]:
        d = Path(d)
        rows = list(csv.DictReader(open(d / "sweep.csv")))
        cols = list(rows[0].keys())
        grid = cols[: cols.index("seed")]
        by = defaultdict(list)
        for r in rows:
            if r["status"] == "ok":
                by[tuple(r[g] for g in grid)].append(r)
        for key, rs in by.items():
            f = lambda c: sum(float(r[c]) for r in rs) / len(rs)
            count = lambda p: sum(1 for r in rs if p(r))
            name = ", ".join(f"`{g}={v}`" for g, v in zip(grid, key)) or "(base)"
            label = d.name if d.parent.name == "sweeps" else f"{d.parent.name}/{d.name}"
            print(
                f"| {label} | {name} | {len(rs)} | {f('before_s'):.2f} / {f('after_3_contacts_s'):.2f} / {f('trained_s'):.2f} "
                f"| {f('trained_cup_hits'):.1f} of {f('valid_postures'):.0f} | {f('forced_starts'):.0f} / {f('need_curve_starts'):.0f} "
                f"| {count(lambda r: r['fig8_leads_in_range'] == '1')} | {count(lambda r: r['inversion_lead_shoulder_s'] != '')} "
                f"| {count(lambda r: r['fig8_south'] == '1')} |"
            )


if __name__ == "__main__":
    main()
