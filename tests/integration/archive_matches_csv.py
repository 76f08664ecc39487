#!/usr/bin/python3
"""run.mat against the CSV files beside it, read as a Python user reads it (Debian's h5py).

Usage: archive_matches_csv.py RESULTS_DIR [EXPECTED_TRIALS]

Every per-trial file (trial_NNN.csv, estimates_NNN.csv) column by column, every table
(trials.csv, timing.csv, ...), config.yaml, every JSON file, the learning guard's events
and the names and units of the columns. Exit 1 with the first difference found.
"""
import csv
import glob
import json
import math
import os
import re
import sys

import h5py

TOLERANCE = 1e-12  # relative; the archive holds the very doubles the CSV text rounds to
TABLES = ["trials", "timing", "convergence_condition", "ripple_spectrum"]


def fail(msg):
    print(f"FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def text(ds):
    """A MATLAB char array (UTF-16 code units) as str; each row of a char matrix, as a list."""
    if ds.attrs.get("MATLAB_empty", 0):
        return []
    a = ds[()]
    if a.shape[1] == 1:  # a 1 x n string: stored n x 1
        return a.astype("<u2").tobytes().decode("utf-16-le")
    return [a[:, i].astype("<u2").tobytes().decode("utf-16-le") for i in range(a.shape[1])]


def rows(ds):
    t = text(ds)
    return [t] if isinstance(t, str) else t


def close(a, b):
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= TOLERANCE * max(abs(a), abs(b))


def read_csv(path):
    with open(path, newline="") as f:
        r = list(csv.reader(f))
    return r[0], r[1:]


def check_per_trial(f, group, stem, run):
    files = sorted(glob.glob(os.path.join(run, f"{stem}_[0-9][0-9][0-9]*.csv")))
    if not files:
        if group in f:
            fail(f"{group} archived, but {run} has no {stem}_NNN.csv")
        return 0
    if group not in f or f[group].attrs["MATLAB_class"] != b"struct":
        fail(f"{group}: no struct in run.mat")
    headers, shape = None, None
    for path in files:
        trial = int(re.search(r"_(\d+)\.csv$", path).group(1))
        head, data = read_csv(path)
        headers = headers or head
        for c, name in enumerate(head):
            ds = f[group][name]  # the project's headers are MATLAB identifiers as they are
            if ds.attrs["MATLAB_class"] != b"double":
                fail(f"{group}.{name}: class {ds.attrs['MATLAB_class']}")
            shape = shape or ds.shape
            if ds.shape != shape:
                fail(f"{group}.{name}: shape {ds.shape}, other columns {shape}")
            archived = ds[trial - 1]  # h5py: trials x samples (MATLAB: samples x trials)
            for k, row in enumerate(data):
                if not close(float(row[c]), float(archived[k])):
                    fail(f"{group}.{name}(trial {trial}, sample {k + 1}): {archived[k]!r} != {row[c]}")
            if not all(math.isnan(x) for x in archived[len(data):]):
                fail(f"{group}.{name}(trial {trial}): beyond its {len(data)} samples, not NaN")
    if rows(f["columns"][group]) != [h.ljust(max(map(len, headers))) for h in headers]:
        fail(f"columns.{group}: {rows(f['columns'][group])} != {headers}")
    present = {int(re.search(r"_(\d+)\.csv$", p).group(1)) for p in files}
    for t in range(1, shape[0] + 1):  # a trial with no file: NaN throughout
        if t not in present and not all(math.isnan(x) for x in f[group][headers[0]][t - 1]):
            fail(f"{group}: trial {t} has no file, but numbers in run.mat")
    return len(files)


def check_table(f, name, run):
    path = os.path.join(run, f"{name}.csv")
    if not os.path.exists(path):
        if name in f:
            fail(f"{name} archived without {name}.csv")
        return
    head, data = read_csv(path)
    for c, col in enumerate(head):
        ds = f[name][col]
        if ds.attrs["MATLAB_class"] == b"char":
            got = [s.rstrip() for s in rows(ds)]
            if got != [r[c] for r in data]:
                fail(f"{name}.{col}: {got} != {[r[c] for r in data]}")
            continue
        got = ds[()].ravel() if not ds.attrs.get("MATLAB_empty", 0) else []
        if len(got) != len(data) or not all(close(float(r[c]), float(g)) for r, g in zip(data, got)):
            fail(f"{name}.{col}: {list(got)} != {[r[c] for r in data]}")


def main():
    run = sys.argv[1]
    expected_trials = int(sys.argv[2]) if len(sys.argv) > 2 else None
    path = os.path.join(run, "run.mat")
    with open(path, "rb") as raw:  # MATLAB's load needs its v7.3 header in the user block
        if not raw.read(128).startswith(b"MATLAB 7.3 MAT-file"):
            fail(f"{path}: no MATLAB 7.3 header")
    with h5py.File(path, "r") as f:
        if f["archive_version"][()].ravel()[0] != 1:
            fail("archive_version")
        with open(os.path.join(run, "config.yaml"), encoding="utf-8") as c:
            if text(f["config_yaml"]) != c.read():
                fail("config_yaml differs from config.yaml")
        for js in glob.glob(os.path.join(run, "*.json")):
            key = os.path.basename(js)[:-5] + "_json"
            with open(js, encoding="utf-8") as j:
                if text(f[key]) != j.read():
                    fail(f"{key} differs from {os.path.basename(js)}")
        summary = json.loads(text(f["summary_json"]))
        events = summary["learning_guard"]["events"]
        trials = f["learning_guard"]["trial"]
        got = [] if trials.attrs.get("MATLAB_empty", 0) else list(trials[()].ravel())
        if got != [e["trial"] for e in events]:
            fail(f"learning_guard.trial {got} != {events}")
        if [s.rstrip() for s in rows(f["learning_guard"]["reason"])] != [e["reason"] for e in events]:
            fail("learning_guard.reason differs from summary.json")
        n = check_per_trial(f, "signals", "trial", run)
        check_per_trial(f, "estimates", "estimates", run)
        for t in TABLES:
            check_table(f, t, run)
        units = dict(zip([s.rstrip() for s in rows(f["columns"]["signals"])],
                         [s.rstrip() for s in rows(f["units"]["signals"])]))
        unit = summary["unit"]
        if units["time_s"] != "s" or units[f"position_{unit}"] != unit or units["control_V"] != "V":
            fail(f"units.signals: {units}")
        if expected_trials is not None and n != expected_trials:
            fail(f"{n} trials' files, expected {expected_trials}")
        print(f"PASS: {run}/run.mat == its CSVs ({n} trials, {len(f['signals'])} signals, "
              f"status {summary['status']!r})")


if __name__ == "__main__":
    main()
