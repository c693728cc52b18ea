#!/usr/bin/env python3
"""compare_outputs.py A B (scripts/refactor_outputs.sh): files under A that differ in B, ignoring timing-only content.
JSON: keys naming times/commands dropped; CSV: a 'seconds' column dropped; LibTorch archives
(.pt/.ckpt): the kind, options, epoch, tensor count and parameter fingerprint that
`caoa weights-info` prints (their bytes differ between two runs of one binary: the epoch history
holds seconds and the optimizer's state keys are pointer addresses; legacy and current layouts
of one network compare equal). Logs and demo.txt are skipped.
Usage: compare_outputs.py --caoa BIN A B"""
import json, os, re, subprocess, sys
args = sys.argv[1:]
if len(args) != 4 or args[0] != '--caoa': sys.exit('usage: compare_outputs.py --caoa BIN A B')
CAOA, args = args[1], args[2:]
A, B = args[0].rstrip('/'), args[1].rstrip('/')
SKIP_DIRS = {'bench_work'}
TIME_KEY = re.compile(r'(seconds|_s$|time|command|elapsed|rate|peak_rss|rss|date|created|host|_ms$)', re.I)
def strip(v):
    if isinstance(v, dict): return {k: strip(x) for k, x in v.items() if not TIME_KEY.search(k)}
    if isinstance(v, list): return [strip(x) for x in v]
    if isinstance(v, str): return v.replace(B, A)
    return v
def network(p):
    out = subprocess.run([CAOA, 'weights-info', p], capture_output=True, text=True, check=True).stdout
    keep = ('kind:', 'options:', 'epoch:', 'fingerprint:', 'tensors:')
    return [l.strip() for l in out.splitlines() if l.strip().startswith(keep)]
def markdown(p):
    # Timing tables (a heading naming runtime) and the command line (folder names) are left out.
    kept, timing = [], False
    for line in open(p).read().splitlines():
        if line.startswith('#'): timing = 'runtime' in line.lower()
        if (timing and line.startswith('|')) or line.startswith('./build/caoa'): continue
        kept.append(line)
    return kept
def csv_rows(p):
    lines = open(p).read().splitlines()
    head = lines[0].split(','); keep = [i for i, h in enumerate(head) if h != 'seconds']
    return [[r.split(',')[i] for i in keep if i < len(r.split(','))] for r in lines]
bad = 0; n = 0
for root, dirs, files in os.walk(A):
    dirs[:] = [d for d in dirs if d not in SKIP_DIRS]
    for f in files:
        pa = os.path.join(root, f); rel = os.path.relpath(pa, A); pb = os.path.join(B, rel)
        if f.endswith('.log') or f in ('demo.txt', 'DONE', 'BENCH_DONE'): continue
        n += 1
        if not os.path.exists(pb): print('MISSING', rel); bad += 1; continue
        try:
            if f.endswith('.json'): same = strip(json.load(open(pa))) == strip(json.load(open(pb)))
            elif f.endswith(('.pt', '.ckpt')): same = network(pa) == network(pb)
            elif f.endswith('.md'): same = markdown(pa) == markdown(pb)
            elif f.endswith('.csv') and 'log' in f: same = csv_rows(pa) == csv_rows(pb)
            else: same = open(pa, 'rb').read() == open(pb, 'rb').read()
        except Exception as e: same = False; print('ERROR', rel, e)
        if not same: print('DIFFERS', rel); bad += 1
for root, dirs, files in os.walk(B):
    dirs[:] = [d for d in dirs if d not in SKIP_DIRS]
    for f in files:
        rel = os.path.relpath(os.path.join(root, f), B)
        if not f.endswith('.log') and not os.path.exists(os.path.join(A, rel)): print('EXTRA', rel)
print(f'{n} files compared, {bad} differ')
sys.exit(1 if bad else 0)
