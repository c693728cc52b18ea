#!/usr/bin/env python3
"""Markdown tables of `caoa eval-retrieval --output-json` files (docs/real-cad-pool.md):
   scripts/retrieval_table.py NAME=FILE.json ...
One row per file (same-category and whole-library pools), then top-1 / top-5 per category of the
first file beside chance."""
import json
import sys

runs = [(a.split('=', 1)[0], json.load(open(a.split('=', 1)[1]))) for a in sys.argv[1:]]
pct = lambda v: '%.1f%%' % (100 * v)
print('| run | queries (models) | same category top-1 | top-5 | whole library top-1 | top-5 | '
      'whole library, right category at top-1 |')
print('|---|---|---|---|---|---|---|')
for name, r in runs:
    s, w = r['pools']['same category'], r['pools']['whole library']
    print('| %s | %d (%d) | %s | %s | %s | %s | %s |' % (
        name, s['queries'], r['query_models'], pct(s['top1_exact']), pct(s['top5_exact']),
        pct(w['top1_exact']), pct(w['top5_exact']), pct(w['top1_category'])))
r = runs[0][1]
print('| chance (same category) | | %s | %s | | | |' % (
    pct(r['same_category_chance_top1']), pct(r['same_category_chance_top5'])))
print()
names = [n for n, _ in runs]
print('| category | queries | models | ' + ' | '.join('%s top-1 / top-5' % n for n in names) +
      ' | chance top-1 / top-5 |')
print('|---|---|---|' + '---|' * len(names) + '---|')
for cat, c in sorted(r['categories'].items()):
    cells = ['%s / %s' % (pct(x['categories'][cat]['top1_exact']),
                          pct(x['categories'][cat]['top5_exact'])) for _, x in runs]
    print('| %s | %d | %d | %s | %s / %s |' % (cat, c['queries'], c['library_models'],
                                              ' | '.join(cells), pct(c['chance_top1']),
                                              pct(c['chance_top5'])))
