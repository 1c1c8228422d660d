#!/usr/bin/env python3
# usage: scripts/encounter-truth.py slide CLIPS_DIR
#        scripts/encounter-truth.py first-seen CLIPS_DIR RESULTS_DIR PARAM_SET
# (a sweep's folders: CLIPS_DIR = OUT/clips/SET, RESULTS_DIR = OUT/results/SET)
# Truth-only measurements of a sweep's rendered encounters (gt.csv, gt_frames.csv,
# gt_objects.json), for the approaching objects:
#   slide       how fast the ground slides under the target (px/frame): |the true ground
#               homography's motion at the box centre - the box centre's own motion| on
#               object-frames with ground behind the target (ground_share > 0.5), by time to
#               closest approach
#   first-seen  the first frame the truth box is >= 2, 3, 5 px on its short side, against the
#               first confirmed track and the warning of PARAM_SET's results, by what is behind
#               the target when it is first 3 px
import csv, json, math, os, statistics, sys


def read_truth(d):
    """(approaching object ids, frames: index -> gt_frames row, boxes: (frame, id) -> x, y, w, h)."""
    objs = json.load(open(os.path.join(d, 'gt_objects.json')))['objects']
    frames = {}
    with open(os.path.join(d, 'gt_frames.csv')) as f:
        for r in csv.DictReader(f):
            frames[int(r['frame'])] = r
    boxes = {}
    with open(os.path.join(d, 'gt.csv')) as f:
        for row in csv.reader(f):
            boxes[(int(row[0]), int(row[1]))] = tuple(map(float, row[2:6]))
    return [o['id'] for o in objs if o.get('approaching')], frames, boxes


def encounters(root):
    for enc in sorted(os.listdir(root)):
        d = os.path.join(root, enc)
        if os.path.exists(os.path.join(d, 'gt_objects.json')):
            yield enc, d


def slide(root):
    edges = [(0, 1), (1, 2), (2, 4), (4, 6), (6, 10), (10, 30)]
    buckets, shares = {}, []
    for _, d in encounters(root):
        appr, frames, boxes = read_truth(d)
        for oid in appr:
            n_ground = n_all = 0
            for fr, r in frames.items():
                b, bp = boxes.get((fr, oid)), boxes.get((fr - 1, oid))
                gs, tca = r.get('ground_share_%d' % oid, ''), r.get('tca_s_%d' % oid, '')
                if b is None or bp is None or gs == '' or tca == '':
                    continue
                gs, tca = float(gs), float(tca)
                if tca <= 0 or min(b[2], b[3]) < 3:
                    continue
                n_all += 1
                if gs <= 0.5:
                    continue
                n_ground += 1
                h = [float(r['h%d%d' % (i, j)]) for i in range(3) for j in range(3)]
                cx, cy = b[0] + b[2] / 2, b[1] + b[3] / 2
                px, py = bp[0] + bp[2] / 2, bp[1] + bp[3] / 2
                wz = h[6] * px + h[7] * py + h[8]
                gx, gy = (h[0] * px + h[1] * py + h[2]) / wz, (h[3] * px + h[4] * py + h[5]) / wz
                s = math.hypot((gx - px) - (cx - px), (gy - py) - (cy - py))
                for lo, hi in edges:
                    if lo <= tca < hi:
                        buckets.setdefault((lo, hi), []).append((s, max(b[2], b[3])))
            if n_all:
                shares.append(n_ground / n_all)
    print('approaching objects: %d; share of their object-frames (>= 3 px) over ground: median %.2f'
          % (len(shares), statistics.median(shares)))
    print('tca s    n      slide px/frame p25 / median / p75    slide < 1 px   slide x 20 frames < size')
    for k in edges:
        v = buckets.get(k, [])
        if not v:
            continue
        s = sorted(x for x, _ in v)
        q = lambda p: s[min(len(s) - 1, int(p * len(s)))]
        print('%2d-%-2d  %6d      %.2f / %.2f / %.2f                  %.2f           %.2f' % (
            k[0], k[1], len(v), q(0.25), q(0.5), q(0.75), sum(x < 1 for x in s) / len(s),
            sum(20 * x < size for x, size in v) / len(v)))


def first_seen(root, results, param_set):
    rows = []
    for enc, d in encounters(root):
        rp = os.path.join(results, enc, param_set + '.json')
        if not os.path.exists(rp):
            continue
        r = json.load(open(rp))
        _, frames, boxes = read_truth(d)
        first = {}
        for (fr, oid), (_, _, w, h) in sorted(boxes.items()):
            for n in (2, 3, 5):
                if min(w, h) >= n and (oid, n) not in first:
                    first[(oid, n)] = fr
        for a in r['approaches']:
            oid, cpa = a['id'], a['cpa_time_s']
            row = {'track': a.get('first_track_s_before_cpa'), 'lead': a['lead_s'] if a['warned'] else None}
            for n in (2, 3, 5):
                fr = first.get((oid, n))
                row['vis%d' % n] = None if fr is None else cpa - (fr - 1) / r['fps']
            fr = first.get((oid, 3))
            gs = frames.get(fr, {}).get('ground_share_%d' % oid, '') if fr else ''
            row['ground'] = gs != '' and float(gs) > 0.5
            rows.append(row)

    def med(v):
        v = [x for x in v if x is not None]
        return (statistics.median(v) if v else float('nan')), len(v)

    groups = (('all', rows), ('over sky at 3 px', [r for r in rows if not r['ground']]),
              ('over ground at 3 px', [r for r in rows if r['ground']]))
    for label, sel in groups:
        print('%-20s n %3d  first 2 px %.2f s  3 px %.2f s  5 px %.2f s  first track %.2f s (%d tracked)'
              '  lead %.2f s (%d warned)' % (
                  label, len(sel), med([r['vis2'] for r in sel])[0], med([r['vis3'] for r in sel])[0],
                  med([r['vis5'] for r in sel])[0], *med([r['track'] for r in sel]),
                  *med([r['lead'] for r in sel])))
    for label, sel in groups[1:]:
        g = sorted(r['vis3'] - r['track'] for r in sel if r['vis3'] is not None and r['track'] is not None)
        w = sorted(r['track'] - r['lead'] for r in sel if r['lead'] is not None and r['track'] is not None)
        print('%-20s first 3 px -> first track: p25 %.2f median %.2f p75 %.2f s (n %d); '
              'first track -> warning: median %.2f s (n %d)' % (
                  label, g[len(g) // 4], statistics.median(g), g[3 * len(g) // 4], len(g),
                  statistics.median(w), len(w)))


if __name__ == '__main__':
    if len(sys.argv) == 3 and sys.argv[1] == 'slide':
        slide(sys.argv[2])
    elif len(sys.argv) == 5 and sys.argv[1] == 'first-seen':
        first_seen(*sys.argv[2:])
    else:
        sys.exit('usage: encounter-truth.py slide CLIPS_DIR | first-seen CLIPS_DIR RESULTS_DIR PARAM_SET')
