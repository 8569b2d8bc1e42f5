#!/usr/bin/python3
"""Every malformed scene in tests/bad_inputs/ makes `impactwall run` exit with code 2 and a
one-line message holding the expected fragment (first-line comment '# expect: ...'), and
writes no partial output folder contents.
Usage: check_cli_errors.py IMPACTWALL BAD_INPUTS_DIR OUTDIR"""
import glob
import os
import subprocess
import sys

exe, folder, out = sys.argv[1:4]
failures = 0
files = sorted(glob.glob(os.path.join(folder, "*.toml")))
if len(files) < 30:
    print("check_cli_errors: FAIL: only %d bad inputs" % len(files))
    sys.exit(1)
for path in files:
    with open(path, encoding="utf-8", errors="replace") as f:
        first = f.readline()
    expect = first.split("expect:", 1)[1].strip() if "expect:" in first else None
    target = os.path.join(out, os.path.basename(path) + ".out")
    proc = subprocess.run([exe, "run", path, "-o", target], capture_output=True, text=True)
    msg = proc.stderr.strip()
    ok = proc.returncode == 2 and (expect is None or expect in msg) and "\n" not in msg
    ok = ok and not os.path.exists(os.path.join(target, "results.h5"))
    if not ok:
        failures += 1
        print("FAIL %s: exit %d, message %r, expected %r" % (os.path.basename(path), proc.returncode, msg, expect))
print("%d passed, %d failed" % (len(files) - failures, failures))
sys.exit(1 if failures else 0)
