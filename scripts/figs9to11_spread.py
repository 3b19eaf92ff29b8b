#!/usr/bin/env python3
"""How much the Figs. 9-11 outcome moves when the beam moves by a hair.

The sit-to-stand under the low beam (data/scenes/chair_low_beam.json) is run with the beam's
height moved by k * STEP metres for each k, and the script prints, per run, where arc b ended
before the end stage ("continued toward Stand: A -> B rad"), where the motion ended (B: the
torso's angle from upright), the minimum clearance and the time. A filter whose outcome is
continuous in its input gives nearly equal rows; the spread is the measure of its sensitivity
(docs/avoidance.md, "Session 14: sensitivity" onward).

Run from anywhere, after building:
  scripts/figs9to11_spread.py [--posture build/apps/posture] [--step 1e-9] [--k -3,-2,-1,0,1,2,3]
                              [--limit 0.14] [--jobs 2] [--out DIR] [-- TRANSIT ARGS...]
Transit args default to `--avoid full --distance sensor --seed 3`. Writes DIR/spread.csv and
DIR/spread.md (DIR defaults to a new directory under /tmp) and the runs' scenes, frames (JSON) and
summaries beside them. Exits 1 if any run fails, 0 otherwise (angles over --limit are reported,
not failures: this is a measurement).
"""
import argparse
import concurrent.futures
import csv
import json
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, ".."))
SCENE = os.path.join(ROOT, "data", "scenes", "chair_low_beam.json")
DEFAULT_ARGS = ["--avoid", "full", "--distance", "sensor", "--seed", "3"]

CONTINUED = re.compile(r"continued toward Stand: .*?, ([-0-9.e+]+) -> ([-0-9.e+]+) rad from its orientation")
ARC_B = re.compile(r"arc b: ends .*?, ([-0-9.e+]+) rad from its orientation")
CLEARANCE = re.compile(r"min clearance ([-0-9.e+]+) cm \(([^,;)]*)")
COMPUTED = re.compile(r"(\d+) frames at .* computed in ([0-9.e+]+) s")


def fail(message):
    print(f"figs9to11_spread: {message}", file=sys.stderr)
    sys.exit(2)


def parse_k(text):
    try:
        ks = [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        fail(f"--k '{text}': expected integers separated by commas, for example -3,-2,-1,0,1,2,3")
    if not ks:
        fail("--k: give at least one integer")
    return ks


def write_scene(base, z, path):
    scene = json.loads(json.dumps(base))
    for obstacle in scene["obstacles"]:
        if obstacle.get("type") == "mesh":
            obstacle["file"] = os.path.normpath(os.path.join(os.path.dirname(SCENE), obstacle["file"]))
        if obstacle["name"] == "beam":
            obstacle["from"][2] = z
            obstacle["to"][2] = z
    with open(path, "w") as out:
        json.dump(scene, out)


def run_one(posture, out, k, z, base, transit_args):
    scene = os.path.join(out, f"scene_{k}.json")
    write_scene(base, z, scene)
    frames = os.path.join(out, f"run_{k}.json")
    cmd = [posture, "transit", "--from", "Sit on Chair", "--to", "Stand", "--scene", scene,
           *transit_args, "--out", frames]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    text = proc.stdout + proc.stderr
    with open(os.path.join(out, f"run_{k}.txt"), "w") as log:
        log.write(text)
    row = {"k": k, "beam_z": repr(z), "arc_b_end_rad": "", "end_rad": "", "min_clearance_cm": "",
           "closest_pair": "", "frames": "", "seconds": "", "error": ""}
    if not os.path.exists(frames):
        lines = [line for line in text.splitlines() if line.strip()]
        row["error"] = lines[-1] if lines else f"exit {proc.returncode}, no output"
        return row
    m = CONTINUED.search(text)
    if m:
        row["arc_b_end_rad"], row["end_rad"] = m.group(1), m.group(2)
    m = ARC_B.search(text)
    if m:
        row["end_rad"] = m.group(1)
        if not row["arc_b_end_rad"]:
            row["arc_b_end_rad"] = m.group(1)
    m = CLEARANCE.search(text)
    if m:
        row["min_clearance_cm"], row["closest_pair"] = m.group(1), m.group(2)
    m = COMPUTED.search(text)
    if m:
        row["frames"], row["seconds"] = m.group(1), m.group(2)
    if not row["end_rad"]:
        row["error"] = "no 'arc b: ends ... rad from its orientation' line in the summary"
    return row


def main():
    argv = sys.argv[1:]
    transit_args = DEFAULT_ARGS
    if "--" in argv:
        cut = argv.index("--")
        argv, transit_args = argv[:cut], argv[cut + 1:]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--posture", default=os.path.join(ROOT, "build", "apps", "posture"))
    parser.add_argument("--step", type=float, default=1e-9, help="metres per k (default 1e-9)")
    parser.add_argument("--k", default="-3,-2,-1,0,1,2,3")
    parser.add_argument("--limit", type=float, default=0.14, help="angle reported as over (rad)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out")
    args = parser.parse_args(argv)
    ks = parse_k(args.k)
    if not os.access(args.posture, os.X_OK):
        fail(f"--posture {args.posture}: not an executable; build first (cmake --build build) or pass the binary")
    if args.jobs < 1:
        fail(f"--jobs {args.jobs}: give 1 or more")
    if not args.step > 0:
        fail(f"--step {args.step}: give a positive number of metres, for example 1e-9")
    out = args.out or tempfile.mkdtemp(prefix="figs9to11_spread_")
    os.makedirs(out, exist_ok=True)
    with open(SCENE) as f:
        base = json.load(f)
    beams = [o for o in base["obstacles"] if o["name"] == "beam"]
    if len(beams) != 1:
        fail(f"{SCENE}: obstacles: expected one obstacle named 'beam'")
    z0 = beams[0]["from"][2]
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        rows = list(pool.map(lambda k: run_one(os.path.abspath(args.posture), out, k, z0 + k * args.step,
                                               base, transit_args), ks))
    fields = list(rows[0].keys())
    with open(os.path.join(out, "spread.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    ends = [float(r["end_rad"]) for r in rows if r["end_rad"]]
    over = sum(1 for e in ends if e > args.limit)
    lines = [f"Figs. 9-11, beam moved by k x {args.step:g} m; transit {' '.join(transit_args)}", "",
             "| k | arc b ends (rad) | end stage ends (rad) | min clearance (cm) | frames | s |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        if r["error"]:
            lines.append(f"| {r['k']} | error: {r['error']} | | | | |")
        else:
            lines.append(f"| {r['k']} | {r['arc_b_end_rad']} | {r['end_rad']} | {r['min_clearance_cm']} | "
                         f"{r['frames']} | {r['seconds']} |")
    if ends:
        lines += ["", f"{over} of {len(ends)} end over {args.limit} rad; ends {min(ends):.4g} to {max(ends):.4g} rad"]
    text = "\n".join(lines) + "\n"
    with open(os.path.join(out, "spread.md"), "w") as f:
        f.write(text)
    print(text, end="")
    print(f"wrote {out}/spread.csv, spread.md")
    return 1 if any(r["error"] for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
