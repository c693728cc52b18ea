#!/usr/bin/env python3
"""Stand-in for the labels of io/cad_labels.h (`--annotations` / `--scannet-meta`) until they are
merged: a copy of a CAD library's index with each model's split from ScanNet's official scene
lists and the S2C-Completion per-scene files, by the rule of io/cad_labels.h:
  train  when the model appears in at least one train scene;
  val    otherwise, when it appears in at least one val scene;
  test   otherwise (no annotation names it, or only test / unlisted scenes).
Writes OUT/caoa_library.json and links OUT/<synset> -> LIBRARY/<synset> (the meshes stay where
they are). The index reader of this branch knows only train and test: val models are written as
test (both are held out by the training and evaluation jobs); the counts printed tell them apart.
Usage: scripts/pool_split_standin.py LIBRARY OUT [REAL_DATA]
(REAL_DATA default: ../shared/data/real beside the checkout)."""
import collections
import glob
import json
import os
import sys


def main():
    library, out = sys.argv[1], sys.argv[2]
    real = sys.argv[3] if len(sys.argv) > 3 else os.path.join(
        os.path.dirname(os.path.abspath(__file__)), '..', '..', 'shared', 'data', 'real')
    scene_split = {}
    for split in ('train', 'val', 'test'):
        path = os.path.join(real, 'scannet', 'meta', 'scannetv2_%s.txt' % split)
        if os.path.exists(path):
            for line in open(path):
                if line.strip():
                    scene_split[line.strip()] = split
    seen = collections.defaultdict(set)
    files = sorted(glob.glob(os.path.join(real, 's2c_completion', 'per_scene', '*.json')))
    for path in files:
        scene = os.path.basename(path)[len('s2c_v2_completion_'):-len('.json')]
        for model in json.load(open(path))['aligned_models']:
            seen[model['catid_cad'] + '_' + model['id_cad']].add(scene_split.get(scene, 'none'))
    index = json.load(open(os.path.join(library, 'caoa_library.json')))
    counts = collections.Counter()
    for entry in index:
        splits = seen.get(entry['synset'] + '_' + entry['model_id'], set())
        split = 'train' if 'train' in splits else 'val' if 'val' in splits else 'test'
        counts[split] += 1
        entry['split'] = 'train' if split == 'train' else 'test'
    os.makedirs(out, exist_ok=True)
    for synset in sorted({e['synset'] for e in index}):
        link = os.path.join(out, synset)
        if not os.path.lexists(link):
            os.symlink(os.path.abspath(os.path.join(library, synset)), link)
    tmp = os.path.join(out, 'caoa_library.json.tmp')
    json.dump(index, open(tmp, 'w'), indent=1)
    os.replace(tmp, os.path.join(out, 'caoa_library.json'))
    print('%d per-scene files, %d models: %s (val written as test)' % (len(files), len(index), dict(sorted(counts.items()))))


if __name__ == '__main__':
    main()
