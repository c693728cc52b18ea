#!/bin/bash
# Usage: scripts/refactor_outputs.sh <caoa binary> <out folder> [world, default out/val]
# The outputs a refactor must keep byte-identical (issue #18): the demo, dataset builds (s2c,
# sn-indoor, pcn) and tiny training runs of every network. Run it with the binary before and
# after a change, then compare the two folders with scripts/compare_outputs.py (it ignores
# timing-only fields); compare weights with `caoa weights-info` fingerprints.
set -e
B=$1; O=$2; mkdir -p $O
W=${3:-out/val}
S="--scenes scene1000_00 scene1001_00 scene1002_00 scene1003_00"
$B demo --work $O/demo --threads 1 > $O/demo.txt 2>&1
$B dataset s2c --world $W --out $O/ds --name s2c $S > $O/ds_s2c.log 2>&1
$B dataset sn-indoor --cad $W/shapenet --out $O/ds --max-models 6 --views 2 > $O/ds_sn.log 2>&1
$B dataset pcn --cad $W/shapenet --out $O/ds --max-models 4 > $O/ds_pcn.log 2>&1 || echo "pcn failed" >> $O/ds_pcn.log
$B train capcm --data $O/ds --name s2c --val-name s2c --out $O/capcm --epochs 2 --batch-size 2 --max-batches 3 --max-val-samples 4 --threads 1 --object-points 256 --context-points 256 > $O/capcm.log 2>&1
$B train sem --library $W/shapenet --cad-points 256 --out $O/sem --epochs 2 --batch-size 4 --threads 1 > $O/sem.log 2>&1
$B train ocam --library $W/shapenet --dataset-dir $O/ds --dataset-name s2c --use-partial --cad-points 256 --max-samples 8 --out $O/ocam --epochs 2 --batch-size 4 --threads 1 --sem $O/sem/sem.ckpt > $O/ocam.log 2>&1
$B train retrieval --library $W/shapenet --dataset-dir $O/ds --dataset-name s2c --use-partial --cad-points 256 --max-samples 8 --out $O/retrieval --epochs 2 --batch-size 4 --threads 1 > $O/retrieval.log 2>&1
$B train segmenter --train-world $W --val-world $W --out $O/segmenter --max-train-scenes 2 --max-val-scenes 2 --trees 4 --max-depth 6 > $O/segmenter.log 2>&1
echo done > $O/DONE
