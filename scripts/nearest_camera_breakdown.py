#!/usr/bin/env python3
"""Where a model's pose errors lie relative to the training cameras, from `sppnet eval` per-frame CSVs.

    python3 scripts/nearest_camera_breakdown.py TRAIN_CSV EVAL_CSV [EVAL_CSV ...]

TRAIN_CSV is any model's `eval --views train` CSV of the workspace (only its true poses are read: the training
cameras). For each view of each EVAL_CSV (any --views), the nearest training camera c by position gives:

  - the view's distance from c and its turn from c's heading (the angle between the two orientations);
  - the share of the offset o = t - c that the prediction p recovers along o, ((p - c) . o) / |o|^2 (0: the
    model answers the training camera, 1: the offset exactly), and the error across o.

It prints the medians of those, then the median errors binned by the turn (10 degree bins) and by the distance
(a tenth of the largest distance per bin). For synthetic training views (`eval --views synthetic`, named
synthetic/SOURCE-CANDIDATE, SOURCE indexing the training views in TRAIN_CSV's order) it also prints how far the
prediction lies from the source camera against the truth, and the rotation error binned by the view's roll about
the source camera's optical axis (the twist of the relative rotation q_view q_source^-1, world-to-camera
quaternions) against the rest of its turn. Standard library only.
"""
import csv
import math
import statistics
import sys


def read(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"{path}: cannot read ({e.strerror})")
    need = ["true_x", "true_y", "true_z", "pred_x", "pred_y", "pred_z", "true_qw", "true_qx", "true_qy", "true_qz",
            "position_error_m", "rotation_error_deg"]
    if not rows or any(k not in rows[0] for k in need):
        sys.exit(f"{path}: expected an `sppnet eval` per-frame CSV with a row per view (columns {', '.join(need)})")
    return rows


def vec(row, prefix):
    return [float(row[prefix + k]) for k in "xyz"]


def quat(row):
    return [float(row["true_q" + k]) for k in "wxyz"]


def turn_deg(a, b):
    return 2 * math.degrees(math.acos(min(1.0, abs(sum(x * y for x, y in zip(a, b))))))


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return [w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2]


def roll_and_rest_deg(q_view, q_source):
    """The relative rotation's twist about the camera's z axis (roll) and the angle of what is left (swing)."""
    w, x, y, z = qmul(q_view, [q_source[0], -q_source[1], -q_source[2], -q_source[3]])
    twist = math.hypot(w, z)
    if twist == 0:
        return 180.0, 180.0
    return 2 * math.degrees(math.atan2(abs(z), abs(w))), turn_deg([w, x, y, z], [w / twist, 0, 0, z / twist])


def against_source(train, rows):
    med = statistics.median
    to_true, to_source, rot_true, rot_source, bins = [], [], [], [], {}
    for r in rows:
        source = int(r["name"].split("/")[1].split("-")[0])
        if source >= len(train):
            sys.exit(f"{r['name']}: its source view {source} is not in TRAIN_CSV ({len(train)} views)")
        c, cq = train[source]
        pq = [float(r["pred_q" + k]) for k in "wxyz"]
        to_true.append(float(r["position_error_m"]))
        to_source.append(math.dist(vec(r, "pred_"), c))
        rot_true.append(float(r["rotation_error_deg"]))
        rot_source.append(turn_deg(pq, cq))
        roll, rest = roll_and_rest_deg(quat(r), cq)
        bins.setdefault((min(int(roll // 10), 2), min(int(rest // 10), 2)), []).append(float(r["rotation_error_deg"]))
    print(f"  prediction from the truth {med(to_true):.2f} m, {med(rot_true):.1f} deg; from the source camera "
          f"{med(to_source):.2f} m, {med(rot_source):.1f} deg")
    for (roll, rest), errors in sorted(bins.items()):
        print(f"  rolled {roll * 10}{'+' if roll == 2 else '-' + str(roll * 10 + 10)} deg, turned otherwise "
              f"{rest * 10}{'+' if rest == 2 else '-' + str(rest * 10 + 10)} deg: {len(errors):5d} views, median "
              f"rotation error {med(errors):.1f} deg")


def breakdown(train, path):
    rows = read(path)
    views = []
    for r in rows:
        t, p, q = vec(r, "true_"), vec(r, "pred_"), quat(r)
        c, cq = min(train, key=lambda cam: math.dist(t, cam[0]))
        o = [a - b for a, b in zip(t, c)]
        oo = sum(x * x for x in o)
        pc = [a - b for a, b in zip(p, c)]
        along = sum(a * b for a, b in zip(pc, o)) / oo if oo > 0 else float("nan")
        across = math.dist(pc, [along * x for x in o]) if oo > 0 else float("nan")
        views.append({"distance": math.sqrt(oo), "turn": turn_deg(q, cq), "recovered": along, "across": across,
                      "m": float(r["position_error_m"]), "deg": float(r["rotation_error_deg"])})
    med = statistics.median
    finite = [v for v in views if math.isfinite(v["recovered"])]
    print(f"{path}: {len(views)} views; median error {med(v['m'] for v in views):.2f} m, "
          f"{med(v['deg'] for v in views):.1f} deg; nearest training camera {med(v['distance'] for v in views):.2f} m "
          f"away, turned {med(v['turn'] for v in views):.1f} deg")
    if finite:
        print(f"  offset recovered along it: median {med(v['recovered'] for v in finite):.2f}; error across it: "
              f"median {med(v['across'] for v in finite):.2f} m")
    for key, width, unit in [("turn", 10.0, "deg"), ("distance", max(v["distance"] for v in views) / 10 or 1, "m")]:
        bins = {}
        for v in views:
            bins.setdefault(int(v[key] // width), []).append(v)
        for b in sorted(bins):
            vs = bins[b]
            print(f"  {key} {b * width:5.2f}-{(b + 1) * width:5.2f} {unit}: {len(vs):5d} views, median "
                  f"{med(v['m'] for v in vs):.2f} m, {med(v['deg'] for v in vs):.1f} deg")
    if all(r["name"].startswith("synthetic/") for r in rows):
        against_source(train, rows)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    train = [(vec(r, "true_"), quat(r)) for r in read(sys.argv[1])]
    for path in sys.argv[2:]:
        breakdown(train, path)


if __name__ == "__main__":
    main()
