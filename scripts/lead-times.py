#!/usr/bin/env python3
# usage: scripts/lead-times.py SCENE_DIR DETECT_DIR   (e.g. build/blN/scenes/X build/blN/detect/X)
# Lead-time limits from a detect run: for each approaching object, the time to closest approach
# at the first frame it is >= 3x3 px, at the first matched detection (extended IoU >= 0.2), and
# at the first sustained detection (matched in >= 8 of the next 15 frames), as
# tests/track_scenario_test.cpp FirstSustainedDetectionLead.
import csv, json, math, sys
def grow(b, m=100.0):
    x, y, w, h = b
    a = w * h
    if a >= m: return b
    cx, cy = x + w / 2, y + h / 2
    if w <= 0 or h <= 0: w = h = math.sqrt(m)
    else:
        s = math.sqrt(m / a); w *= s; h *= s
    return (cx - w / 2, cy - h / 2, w, h)
def eiou(a, b):
    a, b = grow(a), grow(b)
    ix = max(0, min(a[0]+a[2], b[0]+b[2]) - max(a[0], b[0]))
    iy = max(0, min(a[1]+a[3], b[1]+b[3]) - max(a[1], b[1]))
    i = ix * iy; u = a[2]*a[3] + b[2]*b[3] - i
    return i / u if u > 0 else 0
scenes, det = sys.argv[1], sys.argv[2]
objs = json.load(open(f"{scenes}/gt_objects.json"))
fps = objs.get("fps", 30.0)
dets = {}
for r in csv.DictReader(open(f"{det}/detections.csv")):
    dets.setdefault(int(r["frame"]), []).append(tuple(float(r[k]) for k in "xywh"))
gt = {}
for row in csv.reader(open(f"{scenes}/gt.csv")):
    f, i = int(row[0]), int(row[1])
    gt.setdefault(i, {})[f] = tuple(float(v) for v in row[2:6])
out = []
for o in objs["objects"]:
    if not o.get("approaching"): continue
    tca = o["closest_approach"]["time_s"]
    truth = gt.get(o["id"], {})
    hit = {f: any(eiou(b, d) >= 0.2 for d in dets.get(f, [])) for f, b in truth.items()}
    lead = lambda f: tca - (f - 1) / fps
    big = [f for f, b in sorted(truth.items()) if b[2] >= 3 and b[3] >= 3]
    first = [f for f in sorted(hit) if hit[f]]
    sust = None
    for f in sorted(hit):
        if hit[f] and sum(1 for k in range(f, f + 15) if hit.get(k)) >= 8: sust = f; break
    fmt = lambda f: f"{lead(f):.2f}" if f else "never"
    out.append(f"{fmt(big[0] if big else None)} | {fmt(first[0] if first else None)} | {fmt(sust)}")
print(" ; ".join(out))
