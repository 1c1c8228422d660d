#!/usr/bin/env python3
# usage: scripts/ground-slide.py CLIPS_DIR   (a sweep's rendered encounters, e.g. OUT/clips/mc300)
# For approaching objects of the sampled encounters: how fast the ground slides under the target
# (px/frame): |ground motion at the target's centre (true ground homography) - the target's own
# image motion|, on object-frames with ground behind the target (ground_share > 0.5), by time to
# closest approach.
import csv, json, os, sys, math, statistics
root = sys.argv[1]
buckets = {}  # (lo, hi) s -> list of slide px/frame
edges = [(0, 1), (1, 2), (2, 4), (4, 6), (6, 10), (10, 30)]
sizes = {}
per_enc_share = []
for enc in sorted(os.listdir(root)):
    d = os.path.join(root, enc)
    try:
        objs = json.load(open(os.path.join(d, 'gt_objects.json')))['objects']
    except Exception:
        continue
    appr = [o['id'] for o in objs if o.get('approaching')]
    if not appr:
        continue
    frames = {}
    with open(os.path.join(d, 'gt_frames.csv')) as f:
        for r in csv.DictReader(f):
            frames[int(r['frame'])] = r
    boxes = {}
    with open(os.path.join(d, 'gt.csv')) as f:
        for row in csv.reader(f):
            fr, oid = int(row[0]), int(row[1])
            x, y, w, h = map(float, row[2:6])
            boxes[(fr, oid)] = (x + w / 2, y + h / 2, w, h)
    for oid in appr:
        n_ground = n_all = 0
        for fr, r in frames.items():
            b, bp = boxes.get((fr, oid)), boxes.get((fr - 1, oid))
            if b is None or bp is None or fr - 1 not in frames:
                continue
            gs = r.get('ground_share_%d' % oid, '')
            tca = r.get('tca_s_%d' % oid, '')
            if gs == '' or tca == '':
                continue
            gs, tca = float(gs), float(tca)
            if tca <= 0 or min(b[2], b[3]) < 3:
                continue
            n_all += 1
            if gs <= 0.5:
                continue
            n_ground += 1
            H = [float(r['h%d%d' % (i, j)]) for i in range(3) for j in range(3)]
            px, py = bp[0], bp[1]
            wz = H[6] * px + H[7] * py + H[8]
            gx = (H[0] * px + H[1] * py + H[2]) / wz
            gy = (H[3] * px + H[4] * py + H[5]) / wz
            slide = math.hypot((gx - px) - (b[0] - bp[0]), (gy - py) - (b[1] - bp[1]))
            for lo, hi in edges:
                if lo <= tca < hi:
                    buckets.setdefault((lo, hi), []).append((slide, max(b[2], b[3])))
        if n_all:
            per_enc_share.append(n_ground / n_all)
print('approaching objects:', len(per_enc_share), ' share of their object-frames (>= 3 px) over ground: median %.2f' % statistics.median(per_enc_share))
print('tca s    n      slide px/frame p25 / median / p75    frames with slide < 1 px   slide x 20 frames < target size')
for k in edges:
    v = buckets.get(k, [])
    if not v:
        continue
    s = sorted(x for x, _ in v)
    q = lambda p: s[min(len(s) - 1, int(p * len(s)))]
    below1 = sum(1 for x in s if x < 1) / len(s)
    slow = sum(1 for x, size in v if 20 * x < size) / len(v)
    print('%2d-%-2d  %6d      %.2f / %.2f / %.2f                  %.2f                    %.2f' % (k[0], k[1], len(v), q(0.25), q(0.5), q(0.75), below1, slow))
