#!/usr/bin/env python3
"""Ctrl-C during a run: `impactwall run` gets SIGINT part way through a long DEM run and must
exit 130, say where it stopped, and leave a results.h5 that opens, whose last disc snapshot is
the time reached, and a summary.json with run.cancelled = true and that time; SIGTERM the same
with 143.

usage: check_interrupt.py IMPACTWALL SCENE OUT_DIR
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import h5py


def main():
    exe, scene, out = sys.argv[1], sys.argv[2], sys.argv[3]
    failures = []
    for sig, status in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
        d = f"{out}_{sig.name}"
        shutil.rmtree(d, ignore_errors=True)   # a stale results.h5 would look like progress
        # 60 s of the settling pile: about 15 s of wall time in Release, minutes under ASan.
        p = subprocess.Popen([exe, "run", scene, "-o", d, "-q", "--set",
                              "analysis.transient.duration=60", "--set",
                              "output.snapshots=[0.0, 0.5, 1.0, 1.5, 60.0]"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        # Wait until the run is past its 1.5 s snapshot (the file holds it), then signal.
        deadline = time.time() + 300
        summary = os.path.join(d, "summary.json")
        while time.time() < deadline and p.poll() is None:
            time.sleep(0.5)
            try:
                with h5py.File(os.path.join(d, "results.h5"), "r", locking=False) as f:
                    if f["disc_time"].shape[0] >= 4:
                        break
            except Exception:   # the file is being written: any read may fail, try again
                pass
        if p.poll() is not None:
            failures.append(f"{sig.name}: the run ended before the signal (exit {p.returncode})")
            continue
        p.send_signal(sig)
        _, err = p.communicate(timeout=300)
        if p.returncode != status:
            failures.append(f"{sig.name}: exit {p.returncode}, expected {status}; stderr: {err}")
            continue
        if "stopped by signal" not in err:
            failures.append(f"{sig.name}: no 'stopped by signal' message: {err}")
        with open(summary) as fh:
            j = json.load(fh)
        reached = j["run"]["time_reached_s"]
        if j["run"]["cancelled"] is not True:
            failures.append(f"{sig.name}: summary.json run.cancelled is not true")
        if not (1.5 <= reached < 60.0):
            failures.append(f"{sig.name}: time_reached_s = {reached}, expected in [1.5, 60)")
        with h5py.File(os.path.join(d, "results.h5"), "r") as f:
            t = list(f["disc_time"][:])
            last = f["disc_snapshots"][str(len(t) - 1)]
            if abs(t[-1] - reached) > 1e-9 * 60:
                failures.append(f"{sig.name}: last disc snapshot at {t[-1]} s, reached {reached} s")
            if any(b <= a for a, b in zip(t, t[1:])):
                failures.append(f"{sig.name}: disc snapshot times not increasing: {t}")
            if last["position"].shape[0] != 250:
                failures.append(f"{sig.name}: last snapshot has {last['position'].shape[0]} discs")
        print(f"{sig.name}: exit {p.returncode}, stopped at t = {reached:.4g} s, "
              f"{len(t)} disc snapshots")
    for f in failures:
        print("FAIL", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
