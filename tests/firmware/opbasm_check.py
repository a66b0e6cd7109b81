"""Assemble the thesis listings with opbasm -3 and with pretouch_pb_dump; the
program words must be identical (opbasm is the reference assembler)."""
import argparse
import pathlib
import subprocess
import sys


def main() -> int:
    ap = argparse.ArgumentParser()
    for a in ("--opbasm", "--pbdir", "--pbdump", "--work"):
        ap.add_argument(a, required=True)
    a = ap.parse_args()
    pb = pathlib.Path(a.pbdir)
    work = pathlib.Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    sets = {
        "seashell": ["wg006.psm", "seashell_missing.psm", "seashell.psm"],
        "seashell_corrected": ["wg006.psm", "seashell_corrected.psm"],
        "optical": ["wg006.psm", "optical.psm"],
    }
    bad = 0
    for name, files in sets.items():
        src = work / f"{name}_all.psm"
        # opbasm -3 has no INCLUDE in KCPSM3 mode: concatenate, as our assembler does.
        src.write_text("".join((pb / f).read_text() + "\n" for f in files))
        subprocess.run([a.opbasm, "-3", "-q", "-o", str(work), str(src)], check=True)
        ref = (work / f"{name}_all.mem").read_text().split()
        ours = subprocess.run([a.pbdump, *[str(pb / f) for f in files]], check=True,
                              capture_output=True, text=True).stdout.split()
        if ref != ours:
            diff = [i for i, (x, y) in enumerate(zip(ref, ours)) if x != y][:5]
            print(f"{name}: opbasm and pretouch_pb_dump differ at lines {diff}")
            bad += 1
        else:
            print(f"{name}: {sum(w != '00000' for w in ref[1:])} words identical to opbasm")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
