#!/usr/bin/env python3
# usage: scripts/first-seen.py CLIPS_DIR RESULTS_DIR PARAM_SET   (a sweep: OUT/clips/SET OUT/results/SET NAME)
# Approaches of the 300: first frame the truth box is >= N px on its short side, against the
# first confirmed track (sweep results), split by what is behind the target then.
import csv, json, os, sys, statistics
clips, res, pset = sys.argv[1], sys.argv[2], sys.argv[3]
rows = []
for enc in sorted(os.listdir(clips)):
    d = os.path.join(clips, enc)
    rp = os.path.join(res, enc, pset + '.json')
    if not os.path.exists(rp):
        continue
    r = json.load(open(rp))
    objs = {o['id']: o for o in json.load(open(os.path.join(d, 'gt_objects.json')))['objects']}
    frames = {}
    with open(os.path.join(d, 'gt_frames.csv')) as f:
        for fr in csv.DictReader(f):
            frames[int(fr['frame'])] = fr
    first = {}
    with open(os.path.join(d, 'gt.csv')) as f:
        for row in csv.reader(f):
            fr, oid, w, h = int(row[0]), int(row[1]), float(row[4]), float(row[5])
            for n in (2, 3, 5):
                if min(w, h) >= n and (oid, n) not in first:
                    first[(oid, n)] = fr
    fps = r['fps']
    for a in r['approaches']:
        oid = a['id']
        cpa = a['cpa_time_s']
        out = {'enc': enc, 'track': a.get('first_track_s_before_cpa'), 'lead': a['lead_s'] if a['warned'] else None}
        for n in (2, 3, 5):
            fr = first.get((oid, n))
            out['vis%d' % n] = None if fr is None else cpa - (fr - 1) / fps
        fr = first.get((oid, 3))
        gs = frames.get(fr, {}).get('ground_share_%d' % oid, '') if fr else ''
        out['ground'] = gs != '' and float(gs) > 0.5
        rows.append(out)
def med(v):
    v = [x for x in v if x is not None]
    return (statistics.median(v), len(v)) if v else (float('nan'), 0)
for label, sel in (('all', rows), ('over sky at 3 px', [r for r in rows if not r['ground']]), ('over ground at 3 px', [r for r in rows if r['ground']])):
    print('%-20s n %3d  first 2 px %.2f s  3 px %.2f s  5 px %.2f s  first track %.2f s (%d tracked)  lead %.2f s (%d warned)' % (
        label, len(sel), med([r['vis2'] for r in sel])[0], med([r['vis3'] for r in sel])[0], med([r['vis5'] for r in sel])[0],
        med([r['track'] for r in sel])[0], med([r['track'] for r in sel])[1], med([r['lead'] for r in sel])[0], med([r['lead'] for r in sel])[1]))
gap = [r['vis3'] - r['track'] for r in rows if r['vis3'] is not None and r['track'] is not None]
print('first 3 px minus first track: median %.2f s, p75 %.2f s' % (statistics.median(gap), sorted(gap)[int(0.75 * len(gap))]))
for label, sel in (('over sky', [r for r in rows if not r['ground']]), ('over ground', [r for r in rows if r['ground']])):
    g = sorted(r['vis3'] - r['track'] for r in sel if r['vis3'] is not None and r['track'] is not None)
    w = sorted(r['track'] - r['lead'] for r in sel if r['lead'] is not None and r['track'] is not None)
    print('%-12s first 3 px -> first track: p25 %.2f median %.2f p75 %.2f s (n %d);  first track -> warning: median %.2f s (n %d)' % (
        label, g[len(g)//4], g[len(g)//2], g[3*len(g)//4], len(g), w[len(w)//2], len(w)))
